"""The URDF written to ``/robot_description``: the Panda as shipped, plus the held tool.

The tool is a ``tool`` link on a fixed ``tool_joint`` from ``panda_hand`` at the tool point
(``ToolSpec.length`` along the hand's z axis), carrying the tool's box, mass and inertia when it
has a body; the same tool that MuJoCo and pinocchio get from the same :class:`ToolSpec`. Mesh
paths stay ``package://example-robot-data/...`` as shipped.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from teleop.robot.panda_model import HAND_BODY, TOOL_FRAME, ToolSpec, panda_urdf_text

TOOL_JOINT = "tool_joint"


def _f(x: float) -> str:
    return repr(float(x))


def _tool_xml(tool: ToolSpec) -> str:
    body = ""
    if tool.mass > 0.0:
        sx, sy, sz = (_f(2.0 * h) for h in tool.half_size)
        origin = f'<origin xyz="0 0 {_f(-tool.half_size[2])}" rpy="0 0 0"/>'
        box = f'<geometry><box size="{sx} {sy} {sz}"/></geometry>'
        rgba = " ".join(_f(c) for c in tool.rgba)
        ixx, iyy, izz = (_f(i) for i in tool.inertia())
        body = (
            f'<visual>{origin}{box}<material name="tool_{tool.name}"><color rgba="{rgba}"/>'
            f"</material></visual><collision>{origin}{box}</collision>"
            f'<inertial>{origin}<mass value="{_f(tool.mass)}"/><inertia ixx="{ixx}" ixy="0" '
            f'ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>'
        )
    return (
        f'  <!-- held tool "{tool.name}": its frame is the tool point -->\n'
        f'  <link name="{TOOL_FRAME}">{body}</link>\n'
        f'  <joint name="{TOOL_JOINT}" type="fixed"><origin xyz="0 0 {_f(tool.length)}" '
        f'rpy="0 0 0"/><parent link="{HAND_BODY}"/><child link="{TOOL_FRAME}"/></joint>\n'
    )


def robot_description(tool: ToolSpec) -> str:
    """The Panda URDF text with ``tool`` added (a valid URDF)."""
    text = panda_urdf_text()
    end = text.rindex("</robot>")
    return text[:end] + _tool_xml(tool) + text[end:]


class JointKind(StrEnum):
    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"
    FIXED = "fixed"


@dataclass(frozen=True)
class UrdfJoint:
    """One URDF joint: the child link's frame is ``origin`` in the parent's, then the motion."""

    name: str
    kind: JointKind
    parent: str
    child: str
    xyz: tuple[float, float, float]
    """m, the origin's translation in the parent link frame."""
    quat: tuple[float, float, float, float]
    """x y z w, the origin's rotation (from its roll-pitch-yaw)."""
    axis: tuple[float, float, float]
    """Unit axis in the child frame (revolute: rad about it, prismatic: m along it)."""


def rpy_quat(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """URDF roll-pitch-yaw (fixed axes x, y, z) as a quaternion x y z w."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def _floats(text: str | None, default: str) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in (text or default).split())
    return x, y, z


def urdf_joints(text: str) -> list[UrdfJoint]:
    """The joints of a URDF, in file order (mimic tags ignored: every joint has its own q)."""
    out = []
    for joint in ET.fromstring(text).findall("joint"):
        origin = joint.find("origin")
        axis = joint.find("axis")
        rpy = _floats(origin.get("rpy") if origin is not None else None, "0 0 0")
        direction = np.array(_floats(axis.get("xyz") if axis is not None else None, "1 0 0"))
        out.append(
            UrdfJoint(
                name=joint.get("name", ""),
                kind=JointKind(joint.get("type", "fixed")),
                parent=joint.find("parent").get("link"),
                child=joint.find("child").get("link"),
                xyz=_floats(origin.get("xyz") if origin is not None else None, "0 0 0"),
                quat=rpy_quat(*rpy),
                axis=tuple(float(v) for v in direction / np.linalg.norm(direction)),
            )
        )
    return out
