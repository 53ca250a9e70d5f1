"""Two runs of the same cells on the same seeds, paired: each method's strict count on each
side, and the seeds only one side won (exact McNemar).

Run: ``uv run python scripts/paired_sides.py results/performance/validation before after``.
FOLDER holds ``TASK/SIDE/val_METHOD.json`` (``vtb eval`` output) for both sides; it prints a
Markdown table, one row per task and method found on both sides.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from core.errors import InputFileError
from study.analysis.stats import mcnemar_exact


def _strict(path: Path) -> dict[int, bool]:
    try:
        (entry,) = json.loads(path.read_text())
        return {int(o["seed"]): bool(o["strict"]) for o in entry["outcomes"]}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputFileError(path, f"not one evaluation entry with outcomes ({exc})") from None


def rows(folder: Path, first: str, second: str) -> list[str]:
    out = []
    for task in sorted(p.name for p in folder.iterdir() if p.is_dir()):
        for a_file in sorted((folder / task / first).glob("val_*.json")):
            b_file = folder / task / second / a_file.name
            if not b_file.exists():
                continue
            a, b = _strict(a_file), _strict(b_file)
            shared = sorted(set(a) & set(b))
            won = sum(b[s] and not a[s] for s in shared)
            lost = sum(a[s] and not b[s] for s in shared)
            method = a_file.stem.removeprefix("val_")
            out.append(
                f"| {task} | {method} | {sum(a.values())}/{len(a)} | {sum(b.values())}/{len(b)} "
                f"| {won} / {lost} | {mcnemar_exact(won, lost):.2g} |"
            )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("first", help="the first side's folder name (e.g. before)")
    parser.add_argument("second", help="the second side's folder name (e.g. after)")
    args = parser.parse_args(argv)
    found = rows(args.folder, args.first, args.second) if args.folder.is_dir() else []
    if not found:
        print(f"{args.folder}: no TASK/{args.first} and TASK/{args.second} pairs", file=sys.stderr)
        return 2
    print(f"| task | method | {args.first} | {args.second} | {args.second} won / lost | p |")
    print("| --- | --- | --- | --- | --- | --- |")
    print("\n".join(found))
    return 0


if __name__ == "__main__":
    sys.exit(main())
