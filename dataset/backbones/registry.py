"""Backbone specs: ``KIND:ARGUMENT``, one registry of kinds with explicit entries."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from core.errors import ConfigError
from teleop.registry import Registry

if TYPE_CHECKING:
    from dataset.backbone import Backbone

# The implementations (torch, lerobot, the robot model) load when a factory is called, so the
# kinds' names (help texts, refusing an unknown kind) cost no import.
BackboneFactory = Callable[[str], "Backbone"]


def _lerobot(argument: str) -> Backbone:
    from dataset.backbones.lerobot_policy import LeRobotBackbone

    return LeRobotBackbone(argument)


def _hold(argument: str) -> Backbone:
    from dataset.backbones.hold import HoldBackbone

    try:
        horizon = int(argument) if argument else 50
    except ValueError:
        raise ConfigError(f"hold:H needs an integer horizon, got {argument!r}") from None
    return HoldBackbone(horizon)


def _build() -> Registry[BackboneFactory]:
    kinds: Registry[BackboneFactory] = Registry("backbone kind")
    kinds.register("lerobot", lambda: _lerobot)
    kinds.register("hold", lambda: _hold)
    return kinds


BACKBONE_KINDS: Registry[BackboneFactory] = _build()


def backbone_factory(spec: str) -> tuple[BackboneFactory, str]:
    """(the factory of the spec's kind, its argument), loading nothing: an unknown kind is
    refused (UnknownNameError listing the kinds) before any slow check or load."""
    kind, _, argument = spec.partition(":")
    return BACKBONE_KINDS.create(kind), argument


def make_backbone(spec: str) -> Backbone:
    """``lerobot:PATH`` (any lerobot policy checkpoint directory) or ``hold[:H]``."""
    factory, argument = backbone_factory(spec)
    return factory(argument)
