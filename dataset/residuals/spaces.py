"""The two residual spaces: joint actions with joint torques, tool poses with the wrench."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.config import HOME_Q
from teleop.robot.panda_model import PandaDynamics, ToolSpec

JOINT_NAMES = [f"panda_joint{i}" for i in range(1, 8)] + ["gripper"]
CARTESIAN_NAMES = ["x", "y", "z", "rx", "ry", "rz", "gripper"]
"""Tool position (m, base frame) and the rotation vector (rad) of R_home^T R, where R_home is
the tool orientation at the home posture (pointing down): small, and continuous near home,
unlike the rotation vector of R itself (close to pi there). Then the gripper opening."""


def _rotation_vector(rot: np.ndarray, home: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, (home.T @ rot).flatten())
    vel = np.zeros(3)
    mujoco.mju_quat2Vel(vel, quat, 1.0)
    return vel


def home_rotation(tool: ToolSpec) -> np.ndarray:
    return PandaDynamics(tool).tool_pose(np.concatenate([HOME_Q, [0.0, 0.0]]))[1]


def pose_to_vector(poses: np.ndarray, home: np.ndarray) -> np.ndarray:
    """(N, 7) x y z qx qy qz qw -> (N, 6) position and rotation vector relative to ``home``."""
    out = np.zeros((len(poses), 6))
    out[:, :3] = poses[:, :3]
    for i, (qx, qy, qz, qw) in enumerate(poses[:, 3:]):
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, np.array([qw, qx, qy, qz]))
        out[i, 3:] = _rotation_vector(rot.reshape(3, 3), home)
    return out


class ChunkKinematics:
    """Joint chunks to tool-pose chunks with the robot model (pinocchio)."""

    def __init__(self, tool: ToolSpec) -> None:
        self.dynamics = PandaDynamics(tool)
        self.home = home_rotation(tool)

    def joint_to_cartesian(self, joints: np.ndarray) -> np.ndarray:
        """(H, 8) arm joints + gripper -> (H, 7) tool position, rotation vector, gripper."""
        out = np.zeros((len(joints), 7))
        for i, row in enumerate(joints):
            q = np.concatenate([row[:7], [row[7], row[7]]])
            pos, rot = self.dynamics.tool_pose(q)
            out[i, :3], out[i, 3:6], out[i, 6] = pos, _rotation_vector(rot, self.home), row[7]
        return out

    def cartesian_to_joint(self, target: np.ndarray, seed_joints: np.ndarray) -> np.ndarray:
        """(7,) tool position, rotation vector, gripper -> (8,) joints + gripper, by damped
        least squares from ``seed_joints`` (8,) (the nominal joint action)."""
        q = np.concatenate([seed_joints[:7], [seed_joints[7], seed_joints[7]]])
        goal_rot = np.zeros(9)
        quat = np.zeros(4)
        mujoco.mju_axisAngle2Quat(
            quat,
            target[3:6] / max(np.linalg.norm(target[3:6]), 1e-12),
            float(np.linalg.norm(target[3:6])),
        )
        mujoco.mju_quat2Mat(goal_rot, quat)
        goal = self.home @ goal_rot.reshape(3, 3)
        for _ in range(5):
            pos, rot = self.dynamics.tool_pose(q)
            r = goal @ rot.T
            err = np.concatenate(
                [
                    target[:3] - pos,
                    0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]),
                ]
            )
            jac = self.dynamics.tool_jacobian(q)[:, :7]
            q[:7] += jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(6), err)
        return np.concatenate([q[:7], [target[6]]])
