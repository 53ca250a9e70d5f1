"""``vtb inspect``'s outputs: a terminal table, JSON and CSV."""

from __future__ import annotations

import csv
import io
import json

from dataset.quality.inspection import Inspection
from dataset.quality.metrics import FIELDS, SPEC_BY_NAME

TABLE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("episode_id", "episode"),
    ("strict", "strict"),
    ("loose", "loose"),
    ("duration", "dur s"),
    ("operator", "operator"),
    ("disturbance", "disturb"),
    ("first_contact", "contact@ s"),
    ("contact_time", "in contact s"),
    ("peak_force", "peak N"),
    ("required_force", "needs N"),
    ("overshoot", "over N"),
    ("hold_time", "held s"),
    ("chatter", "chatter N"),
    ("jerk", "jerk m/s3"),
    ("hesitations", "hesit"),
    ("reflex_events", "reflex"),
    ("disturbance_peaks", "dist pk"),
    ("recovery_max", "recov s"),
)
"""(metric, header) shown on the terminal; JSON and CSV hold every metric."""


def _cell(value: object) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g}" if abs(value) < 1 else f"{value:.1f}"
    return str(value) if value != "" else "none"


def table(inspection: Inspection) -> str:
    """Aligned columns, a flagged value marked ``!``; then each flag and unknown requirement
    in words."""
    header = [h for _, h in TABLE_COLUMNS]
    body = []
    notes = []
    for e in inspection.episodes:
        flagged = set(e.flag_names)
        row = e.row()
        cells = []
        for name, _ in TABLE_COLUMNS:
            cell = _cell(row[name])
            if name == "required_force" and row[name] is None:
                cell = "n/a"
            cells.append(cell + ("!" if name in flagged else ""))
        body.append(cells)
        notes += [f"{e.metrics.episode_id}: {f.text}" for f in e.flags]
    widths = [max(len(r[i]) for r in [header, *body]) for i in range(len(header))]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in [header, *body]
    ]
    unknown = sorted(
        {e.metrics.required_note for e in inspection.episodes if e.metrics.required_note}
    )
    n = len(inspection.episodes)
    flagged_count = sum(bool(e.flags) for e in inspection.episodes)
    lines.append("")
    lines.append(f"{n} episodes, {flagged_count} flagged (IQR rule, k = {inspection.iqr:g})")
    lines += [f"  {line}" for line in notes]
    lines += [f"needs N n/a: {note}" for note in unknown]
    return "\n".join(lines)


def as_json(inspection: Inspection) -> str:
    data = {
        "iqr": inspection.iqr,
        "units": {name: spec.unit for name, spec in SPEC_BY_NAME.items()},
        "episodes": [
            {
                **e.metrics.as_dict(),
                "flags": [
                    {"metric": f.metric, "side": f.side.value, "text": f.text} for f in e.flags
                ],
            }
            for e in inspection.episodes
        ],
    }
    return json.dumps(data, indent=1)


def as_csv(inspection: Inspection) -> str:
    """One row per episode, every metric, ``flags`` as metric names joined by ``;``."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([*FIELDS, "flags"])
    for e in inspection.episodes:
        row = e.metrics.as_dict()
        writer.writerow(
            ["" if row[k] is None else row[k] for k in FIELDS] + [";".join(e.flag_names)]
        )
    return buffer.getvalue()
