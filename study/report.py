"""The paper's two tables from evaluation JSON files: strict success and conditional completion."""

from __future__ import annotations

import json
from pathlib import Path

from teleop.errors import InputFileError, OutputExistsError
from teleop.tasks.registry import TASKS

TASK_ORDER = ["pump_bottle", "clean_whiteboard", "insert_plug", "flip_rocker_switch"]


def load_results(paths: list[str | Path]) -> list[dict]:
    entries: list[dict] = []
    for p in map(Path, paths):
        try:
            data = json.loads(p.read_text())
        except FileNotFoundError:
            raise InputFileError(p, "no such file") from None
        except ValueError as exc:
            raise InputFileError(p, f"not evaluation JSON ({exc})") from None
        items = data if isinstance(data, list) else [data]
        for item in items:
            if not isinstance(item, dict) or not {
                "task",
                "method",
                "trials",
                "n_strict",
                "n_loose",
            } <= set(item):
                raise InputFileError(p, "entries need task, method, trials, n_strict, n_loose")
            if item["task"] not in TASKS:
                raise InputFileError(p, f"unknown task {item['task']!r}")
            entries.append(item)
    return entries


def _table(entries: list[dict], value, title: str) -> list[str]:
    tasks = [t for t in TASK_ORDER if any(e["task"] == t for e in entries)]
    methods = list(dict.fromkeys(e["method"] for e in entries))
    cells = {(e["method"], e["task"]): e for e in entries}
    lines = [
        f"### {title}",
        "",
        "| Method | " + " | ".join(tasks) + " | Average |",
        "| --- |" + " --- |" * (len(tasks) + 1),
    ]
    for m in methods:
        row, numbers = [], []
        for t in tasks:
            v = value(cells[(m, t)]) if (m, t) in cells else None
            row.append("-" if v is None else f"{100 * v:.1f}")
            if v is not None:
                numbers.append(v)
        avg = f"{100 * sum(numbers) / len(numbers):.1f}" if numbers else "-"
        lines.append(f"| {m} | " + " | ".join(row) + f" | {avg} |")
    return lines + [""]


def render_report(entries: list[dict]) -> str:
    strict = _table(
        entries,
        lambda e: e["n_strict"] / e["trials"] if e["trials"] else None,
        "Strict success rate SR_strict (%)",
    )
    rho = _table(
        entries,
        lambda e: e["n_strict"] / e["n_loose"] if e["n_loose"] else None,
        "Conditional completion rate rho_sl = N_strict / N_loose (%)",
    )
    trials = ", ".join(f"{e['method']}/{e['task']}: {e['trials']}" for e in entries)
    return "\n".join([*strict, *rho, f"Trials per cell: {trials}.", ""])


def write_report(paths: list[str | Path], out: str | Path) -> Path:
    out = Path(out)
    if out.exists():
        raise OutputExistsError(out)
    out.write_text(render_report(load_results(paths)))
    return out
