"""The context a training's loss is computed in, shared by the loop and its helper processes
(``core.run.train_loop``, ``core.run.data_parallel``)."""

from __future__ import annotations

import contextlib

import torch

from core.run.precision import Precision


def autocast(precision: Precision | str, device: str = "cpu") -> contextlib.AbstractContextManager:
    """The context a loss is computed in: bfloat16 autocast, or nothing for float32."""
    if Precision.parse(str(precision)) is Precision.FLOAT32:
        return contextlib.nullcontext()
    return torch.autocast(torch.device(device).type, dtype=torch.bfloat16)
