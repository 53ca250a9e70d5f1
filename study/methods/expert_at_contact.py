"""A bound: the backbone until first contact, then the scripted operator through a leader."""

from __future__ import annotations

from typing import TYPE_CHECKING

from study.methods.backbone import build_backbone_alone
from study.methods.entry import Method, TrialContext
from study.methods.names import MethodName

if TYPE_CHECKING:
    from teleop.command_source import CommandSource


def _build(ctx: TrialContext) -> CommandSource:
    from study.methods.expert_policy import ExpertAtContact
    from teleop.session import episode_rngs

    return ExpertAtContact(
        build_backbone_alone(ctx),
        ctx.task.plan(ctx.visible),
        episode_rngs(ctx.seed)[1],  # the operator's stream of this seed
        tool=ctx.task.tool,
        config=ctx.config,
        name=ctx.name,
    )


EXPERT_AT_CONTACT = Method(MethodName.EXPERT_AT_CONTACT, _build)
