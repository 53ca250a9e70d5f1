"""The backbone policies by name: explicit entries, each module loaded at its first ``create``
(the names alone, for ``--help`` and refusing an unknown name, import nothing)."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import TYPE_CHECKING

from teleop.registry import Registry

if TYPE_CHECKING:
    from study.training.backbones.policy import BackbonePolicy

_ENTRIES = (
    ("act", "act", "ActPolicy"),
    ("diffusion", "diffusion", "DiffusionPolicy"),
    ("smolvla", "smolvla", "SmolVLAPolicy"),
)
"""(``--policy`` name, module under ``study.training.backbones``, class)."""

DEFAULT_POLICY = "act"


def _loader(module: str, class_name: str) -> Callable[[], BackbonePolicy]:
    def create() -> BackbonePolicy:
        mod = importlib.import_module(f"study.training.backbones.{module}")
        return getattr(mod, class_name)()

    return create


def _build() -> Registry[BackbonePolicy]:
    registry: Registry[BackbonePolicy] = Registry("backbone policy")
    for name, module, class_name in _ENTRIES:
        registry.register(name, _loader(module, class_name))
    return registry


BACKBONE_POLICIES: Registry[BackbonePolicy] = _build()
