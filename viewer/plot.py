"""The z-axis interaction profiles as a static matplotlib figure, for papers and READMEs."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: never needs a display
import matplotlib.pyplot as plt  # noqa: E402

from core.errors import OutputExistsError  # noqa: E402
from core.partial import partial_path  # noqa: E402
from viewer.profiles import ZProfile  # noqa: E402


def plot_profiles(profiles: list[ZProfile], out: Path, title: str = "") -> Path:
    """Force, desired and executed height, and their offset, one column of three plots."""
    if out.exists():
        raise OutputExistsError(out)
    fig, axes = plt.subplots(3, 1, figsize=(7.0, 7.5), sharex=True)
    for i, p in enumerate(profiles):
        color = f"C{i}"
        axes[0].plot(p.time, -p.force_est, color=color, label=f"{p.label} estimated")
        axes[0].plot(p.time, -p.force_true, color=color, ls=":", lw=1, label=f"{p.label} true")
        axes[1].plot(p.time, 100 * p.z_desired, color=color, ls="--", label=f"{p.label} desired")
        axes[1].plot(p.time, 100 * p.z_executed, color=color, label=f"{p.label} executed")
        axes[2].plot(p.time, 100 * p.offset, color=color, label=p.label)
    axes[0].set_ylabel("pushing force -fz (N)")
    axes[1].set_ylabel("tool z (cm)")
    axes[2].set_ylabel("desired - executed z (cm)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle(title or "Interaction profiles along the z-axis")
    fig.tight_layout()
    tmp = partial_path(out)
    fig.savefig(tmp, dpi=120, format=out.suffix.lstrip(".") or None)
    plt.close(fig)
    tmp.rename(out)
    return out
