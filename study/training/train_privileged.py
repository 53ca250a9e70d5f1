"""Train the PRIVILEGED residual adapter: adapter/train.py's loop, with each sample's episode
hidden parameters (``RES/hidden.json``) as one more input. Its ``config.json`` says so."""

from __future__ import annotations

import json
from collections.abc import Collection
from pathlib import Path

import numpy as np

from adapter.config import AdapterConfig
from adapter.train import TrainConfig, train_adapter
from core.errors import ConfigError, InputFileError
from core.run.run_folder import CONFIG
from study.training.hidden_params import HIDDEN_FILE, HiddenTable, hidden_table
from study.training.privileged_adapter import (
    HIDDEN_EMBED,
    PRIVILEGED_KEY,
    PrivilegedResidualAdapter,
)

METHOD = "privileged-residual"
LABEL = "PRIVILEGED bound: reads the episode's hidden simulation parameters; never deployable"


def train_privileged_adapter(
    residuals: str | Path,
    run: str | Path,
    cfg: TrainConfig,
    adapter: AdapterConfig | None = None,
    *,
    hidden: str | Path | None = None,
    embed_dim: int = HIDDEN_EMBED,
    resume: bool = False,
    progress: bool = True,
    given: Collection[str] | None = None,
) -> dict:
    """Train into ``run``; ``hidden`` is the table (default ``RES/hidden.json``, built from the
    recordings when missing); ``given`` as ``train_adapter``'s. Returns the last metrics."""
    residuals, run = Path(residuals), Path(run)
    table = HiddenTable.load(Path(hidden)) if hidden is not None else hidden_table(residuals)
    if resume:
        try:
            saved = json.loads((run / CONFIG).read_text()).get(PRIVILEGED_KEY) or {}
        except (OSError, ValueError):
            raise InputFileError(run, "nothing to resume (no readable config.json)") from None
        if not saved:
            raise InputFileError(run, "not a privileged-residual run (no 'privileged' section)")
        if tuple(saved.get("hidden_names", ())) != table.names:
            raise ConfigError(f"{run} was trained on other hidden parameters, not {table.names}")
        embed_dim = int(saved["embed_dim"])
    values = np.stack([table.episodes[i] for i in sorted(table.episodes)])

    def factory(config: AdapterConfig) -> PrivilegedResidualAdapter:
        model = PrivilegedResidualAdapter(config, table.names, embed_dim)
        model.set_hidden_statistics(values)
        return model

    info = {
        "method": METHOD,
        PRIVILEGED_KEY: {
            "label": LABEL,
            "task": table.task,
            "hidden_names": list(table.names),
            "embed_dim": embed_dim,
            "hidden_table": str(Path(hidden) if hidden is not None else residuals / HIDDEN_FILE),
        },
    }
    return train_adapter(
        residuals,
        run,
        cfg,
        adapter,
        resume=resume,
        progress=progress,
        model_factory=factory,
        conditioning=table.episodes,
        run_info=info,
        given=given,
    )
