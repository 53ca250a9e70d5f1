"""Start-up with the installed packages' bytecode (uv's ``compile-bytecode``, pyproject.toml)
against compiling them from source, as every process does when ``PYTHONDONTWRITEBYTECODE`` is
set and no bytecode was written at install. The baseline runs in the same loop: an empty
``PYTHONPYCACHEPREFIX`` hides the written bytecode, so Python compiles from source.

Run: ``uv run python benchmarks/import_bytecode.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

IMPORTS = "import lerobot.datasets, torch, mujoco, rerun"


def _wall(env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", IMPORTS], env=env, check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=2, help="runs of each, alternating")
    args = parser.parse_args()
    if args.repeat < 1:
        parser.error(f"--repeat must be at least 1, got {args.repeat}")
    base = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1"}
    cached, source = [], []
    with tempfile.TemporaryDirectory() as empty:
        for _ in range(args.repeat):
            cached.append(_wall(base))
            source.append(_wall({**base, "PYTHONPYCACHEPREFIX": empty}))
    best_cached, best_source = min(cached), min(source)
    print(f"`{IMPORTS}`, best of {args.repeat} (wall s)")
    print(f"  bytecode written at install: {best_cached:.1f} s")
    print(f"  compiled from source:        {best_source:.1f} s")
    print(f"  ratio: {best_source / best_cached:.2f}x faster with the bytecode")


if __name__ == "__main__":
    main()
