"""Backbone specs: ``KIND:ARGUMENT``, one registry of kinds with explicit entries."""

from __future__ import annotations

from collections.abc import Callable

from dataset.backbone import Backbone
from dataset.backbones.hold import HoldBackbone
from dataset.backbones.lerobot_policy import LeRobotBackbone
from teleop.errors import ConfigError
from teleop.registry import Registry

BackboneFactory = Callable[[str], Backbone]


def _hold(argument: str) -> Backbone:
    try:
        return HoldBackbone(int(argument) if argument else 50)
    except ValueError:
        raise ConfigError(f"hold:H needs an integer horizon, got {argument!r}") from None


def _build() -> Registry[BackboneFactory]:
    kinds: Registry[BackboneFactory] = Registry("backbone kind")
    kinds.register("lerobot", lambda: LeRobotBackbone)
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
