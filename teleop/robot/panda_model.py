"""The one Panda description, loaded into both MuJoCo and pinocchio.

The example-robot-data wheel ships the Franka URDF. MuJoCo gets the same file with the DAE
visuals removed (it cannot read DAE; the STL collision meshes are drawn instead) and the
``package://`` paths made absolute. pinocchio reads the file as it is. A tool held rigidly in
the hand is added to both from one :class:`ToolSpec`, so the two models stay equal.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin

from core.errors import VtbError
from teleop.config import ARM_DOF

ARM_JOINTS: tuple[str, ...] = tuple(f"panda_joint{i}" for i in range(1, ARM_DOF + 1))
FINGER_JOINTS: tuple[str, ...] = ("panda_finger_joint1", "panda_finger_joint2")
HAND_BODY = "panda_hand"
HAND_TO_FINGERTIP = 0.1034
"""m, from the hand frame to the point between the fingertips (URDF panda_hand_tcp)."""
TOOL_FRAME = "tool"
_PACKAGE_PREFIX = "package://example-robot-data/robots/panda_description/"


@dataclass(frozen=True)
class ToolSpec:
    """A tool held rigidly in the closed hand; ``length`` sets the tool frame."""

    name: str = "fingertips"
    length: float = HAND_TO_FINGERTIP
    """m, along the hand's z axis from the hand frame to the tool point (the contact point)."""
    mass: float = 0.0
    """kg; 0 means no extra body (the fingertips themselves are the tool)."""
    half_size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """m, half extents of the tool's box, centred ``half_size[2]`` above the tool point."""
    rgba: tuple[float, float, float, float] = (0.2, 0.2, 0.8, 1.0)
    friction: float = 0.6
    """Sliding friction coefficient of the tool's surface (MuJoCo takes the larger of a pair)."""

    @property
    def centre(self) -> np.ndarray:
        """Centre of the tool box in the hand frame, m (3,)."""
        return np.array([0.0, 0.0, self.length - self.half_size[2]])

    def inertia(self) -> np.ndarray:
        """Diagonal rotational inertia about the centre, kg m^2 (3,)."""
        a, b, c = (2.0 * h for h in self.half_size)
        return self.mass / 12.0 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


def panda_description_dir() -> Path:
    """Folder of the Panda description inside the installed example-robot-data wheel."""
    import cmeel  # example-robot-data is a cmeel package; its prefix holds the data

    base = Path(cmeel.__file__).resolve().parents[1] / "cmeel.prefix"
    candidates = [
        base / "share/example-robot-data/robots/panda_description",
        *Path(pin.__file__)
        .resolve()
        .parents[3]
        .glob("cmeel.prefix/share/example-robot-data/robots/panda_description"),
    ]
    for path in candidates:
        if (path / "urdf/panda.urdf").is_file():
            return path
    raise VtbError("example-robot-data's panda_description was not found; reinstall the project")


@cache
def panda_urdf_text() -> str:
    """The URDF text as example-robot-data ships it."""
    return (panda_description_dir() / "urdf/panda.urdf").read_text()


def mujoco_urdf_text() -> str:
    """The same URDF prepared for MuJoCo: no DAE visuals, absolute mesh paths."""
    text = re.sub(r"<visual>.*?</visual>", "", panda_urdf_text(), flags=re.S)
    text = text.replace(_PACKAGE_PREFIX, str(panda_description_dir()) + "/")
    compiler = (
        '<mujoco><compiler fusestatic="false" discardvisual="false" strippath="false"/></mujoco>'
    )
    return re.sub(r"(<robot[^>]*>)", r"\1" + compiler, text, count=1)


def panda_spec(tool: ToolSpec, *, collide: bool, joint_damping: np.ndarray | None = None):
    """A MuJoCo spec of the Panda on the world origin, with torque motors on all 9 joints.

    ``collide=False`` gives a leader that touches nothing. ``joint_damping`` (7,) overrides the
    arm's URDF damping, Nm s/rad (the leader's operator damping).
    """
    spec = mujoco.MjSpec.from_string(mujoco_urdf_text())
    spec.option.timestep = 0.001
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.compiler.degree = False
    for eq in list(spec.equalities):  # the URDF mimic: each finger gets its own PD instead
        spec.delete(eq)
    for geom in spec.geoms:
        geom.contype, geom.conaffinity = (1, 0) if collide else (0, 0)
        geom.rgba = [0.92, 0.92, 0.95, 1.0]
        geom.condim = 3
    hand = spec.body(HAND_BODY)
    hand.add_site(name=TOOL_FRAME, pos=[0.0, 0.0, tool.length], size=[0.005, 0, 0])
    if tool.mass > 0.0:
        body = hand.add_body(name=f"tool_{tool.name}", pos=tool.centre.tolist())
        body.mass = tool.mass
        body.ipos = [0.0, 0.0, 0.0]
        body.iquat = [1.0, 0.0, 0.0, 0.0]
        body.inertia = tool.inertia().tolist()
        body.explicitinertial = True
        body.add_geom(
            name=f"tool_{tool.name}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(tool.half_size),
            rgba=list(tool.rgba),
            contype=1 if collide else 0,
            conaffinity=0,
            friction=[tool.friction, 0.005, 0.0001],
        )
    limits = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
    for i, name in enumerate(ARM_JOINTS):
        if joint_damping is not None:
            spec.joint(name).damping = [float(joint_damping[i]), 0.0, 0.0]
        spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrlrange=[-limits[i], limits[i]],
            ctrllimited=True,
        )
    for name in FINGER_JOINTS:
        spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            ctrlrange=[-100.0, 100.0],
            ctrllimited=True,
        )
    return spec


class PandaDynamics:
    """pinocchio model of the same URDF plus the held tool: M, C, g and the tool Jacobian.

    All quantities are for the 9 joints (7 arm, 2 fingers) in MuJoCo's joint order.
    """

    def __init__(self, tool: ToolSpec) -> None:
        model = pin.buildModelFromXML(panda_urdf_text())
        hand_frame = model.frames[model.getFrameId(HAND_BODY)]
        joint7 = hand_frame.parentJoint
        if tool.mass > 0.0:
            com = hand_frame.placement.act(tool.centre)
            rot = hand_frame.placement.rotation
            inertia = rot @ np.diag(tool.inertia()) @ rot.T
            model.appendBodyToJoint(
                joint7, pin.Inertia(tool.mass, com, inertia), pin.SE3.Identity()
            )
        placement = hand_frame.placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, tool.length]))
        self.tool_frame = model.addFrame(
            pin.Frame(TOOL_FRAME, joint7, hand_frame.parentFrame, placement, pin.FrameType.OP_FRAME)
        )
        self.model = model
        self.data = model.createData()
        self.nv = model.nv
        self.damping = np.array(model.damping)
        """Nm s/rad (or N s/m), the URDF joint damping MuJoCo applies too."""

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), (9, 9), kg m^2."""
        m = pin.crba(self.model, self.data, q)
        return np.triu(m) + np.triu(m, 1).T

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """g(q), (9,), Nm."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def nonlinear_effects(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, v) v + g(q), (9,), Nm."""
        return pin.nonLinearEffects(self.model, self.data, q, v).copy()

    def tool_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Tool-point Jacobian, (6, 9): rows vx vy vz wx wy wz in the base frame."""
        return pin.computeFrameJacobian(
            self.model, self.data, q, self.tool_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )

    def tool_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool position (3,), m, and rotation matrix (3, 3) in the base frame."""
        pin.framesForwardKinematics(self.model, self.data, q)
        placement = self.data.oMf[self.tool_frame]
        return placement.translation.copy(), placement.rotation.copy()
