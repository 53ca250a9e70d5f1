"""The study's method names, as the tables and the trial recordings spell them.

Light on purpose: the command line reads them without loading torch or the simulation.
"""

from __future__ import annotations

from enum import StrEnum


class MethodName(StrEnum):
    """One per entry of :data:`study.methods.registry.METHODS`, in the study's order."""

    BACKBONE = "backbone"
    VT_BRIDGE = "vt-bridge"
    VT_BRIDGE_EXECUTED = "vt-bridge-executed"
    REFINER = "vla-touch-refiner"
    PRIVILEGED = "privileged-residual"
    EXPERT_AT_CONTACT = "expert-at-contact"
    FORCE_BACKBONE = "force-backbone"
    CORRECTIONS = "vt-bridge+corrections"
    CHUNK_FORCE = "vt-bridge-chunk-force"


def correction_method(round_: int) -> str:
    """The tables' name for the adapter after ``round_`` rounds of corrections."""
    return f"{MethodName.CORRECTIONS}-r{round_}"
