"""The LeRobot features of an exported dataset, with names, and how a recording fills them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from dataset.operator_column import OPERATOR
from recorder.recorded_episode import RecordedEpisode
from teleop.robot.panda_model import ARM_JOINTS

FPS = 30
ROBOT_TYPE = "franka_panda_sim"
STATE_NAMES = [*ARM_JOINTS, "gripper"]
WRENCH_NAMES = ["fx", "fy", "fz", "tx", "ty", "tz"]
POSE_NAMES = ["x", "y", "z", "qx", "qy", "qz", "qw"]
ENV_NAMES = ["object_x", "object_y"]
PERCEPTION_NOISE = 0.002
"""m, standard deviation of the simulated perception noise on the object position."""
CAMERAS = ("left", "wrist")

STATE = "observation.state"
ENV_STATE = "observation.environment_state"
WRENCH = "observation.wrench"
EFFORT = "observation.effort"
EE_POSE = "observation.ee_pose"
ACTION = "action"
EE_POSE_DESIRED = "ee_pose_desired"
CAPTURE_TIME = "capture_time"
POLICY_COMMAND = "policy_command"
"""Shared-control exports only: the policy's own command (8,), before the operator's
correction (``action`` holds what the follower tracked)."""
INTERVENING = "intervening"
"""Shared-control exports only: (1,) float32, 1 while the operator corrected."""
SHARED_KEYS = (POLICY_COMMAND, INTERVENING)
DISTURBANCE = "disturbance"
"""Exports holding disturbed demonstrations only: (3,) m, the tool offset injected between the
operator's command (``action``, the label) and the follower; zero in undisturbed episodes."""
DISTURBANCE_NAMES = ["dx", "dy", "dz"]
RECORDING_ID = "recording_id"
"""Per-frame string: the source recording's episode id (``task_seed``). A data column survives
lerobot's edit tools (delete, split, merge), which drop extra files in ``meta/``."""


def joint_state(q: np.ndarray) -> np.ndarray:
    """observation.state from measured joints (..., 9): 7 arm joints, rad, and the mean finger
    position, m -> (..., 8)."""
    return np.concatenate([q[..., :7], q[..., 7:9].mean(axis=-1, keepdims=True)], axis=-1)


def image_key(camera: str) -> str:
    return f"observation.images.{camera}"


def lerobot_features(
    height: int,
    width: int,
    state_names: Sequence[str] = STATE_NAMES,
    *,
    shared: bool = False,
    disturbed: bool = False,
) -> dict[str, dict]:
    """The feature dict given to ``LeRobotDataset.create``; every numeric feature has names.
    ``state_names`` lays out ``observation.state`` (``dataset.force_state``); ``shared`` adds
    the shared-control columns ``policy_command`` and ``intervening``; ``disturbed`` the
    ``disturbance`` column."""

    def vec(names: list[str]) -> dict:
        return {"dtype": "float32", "shape": (len(names),), "names": names}

    features = {
        image_key(c): {
            "dtype": "video",
            "shape": (height, width, 3),
            "names": ["height", "width", "channels"],
        }
        for c in CAMERAS
    }
    features.update(
        {
            STATE: vec(list(state_names)),
            ENV_STATE: vec(ENV_NAMES),
            WRENCH: vec(WRENCH_NAMES),
            EFFORT: vec(list(ARM_JOINTS)),
            EE_POSE: vec(POSE_NAMES),
            ACTION: vec(STATE_NAMES),
            EE_POSE_DESIRED: vec(POSE_NAMES),
            CAPTURE_TIME: {"dtype": "float32", "shape": (1,), "names": ["seconds"]},
            RECORDING_ID: {"dtype": "string", "shape": (1,), "names": None},
            OPERATOR: {"dtype": "string", "shape": (1,), "names": None},
        }
    )
    if shared:
        features[POLICY_COMMAND] = vec(STATE_NAMES)
        features[INTERVENING] = vec(["intervening"])
    if disturbed:
        features[DISTURBANCE] = vec(DISTURBANCE_NAMES)
    return features


@dataclass(frozen=True)
class EpisodeFrames:
    """All non-image features of one episode as (N, dim) float32 arrays, keyed like LeRobot."""

    values: dict[str, np.ndarray]
    task: str
    """The instruction, LeRobot's ``task``."""

    def frame(self, i: int) -> dict[str, np.ndarray]:
        return {k: v[i] for k, v in self.values.items()}


def episode_frames(episode: RecordedEpisode) -> EpisodeFrames:
    """Map a recording onto the features. State = measured arm joints + gripper opening (the
    mean finger position); action = desired joints + commanded gripper opening (in a rollout
    labelled in shadow, the operator's label); the environment state is the visible object
    position plus seeded perception noise."""
    n = len(episode)
    header = episode.header
    if header is None:
        raise ValueError(f"{episode.path}: no episode metadata")
    visible = list(header.visible.values())
    rng = np.random.default_rng([header.seed, 0x5EE])
    env = np.tile(np.asarray(visible[:2], dtype=float), (n, 1)) + rng.normal(
        0.0, PERCEPTION_NOISE, (n, 2)
    )
    f32 = np.float32
    values = {
        STATE: joint_state(episode.q).astype(f32),
        ENV_STATE: env.astype(f32),
        WRENCH: episode.wrench_ext.astype(f32),
        EFFORT: episode.tau_ext.astype(f32),
        EE_POSE: episode.pose_executed.astype(f32),
        ACTION: np.column_stack([episode.q_des, episode.gripper_command]).astype(f32),
        EE_POSE_DESIRED: episode.pose_desired.astype(f32),
        CAPTURE_TIME: episode.time.reshape(-1, 1).astype(f32),
    }
    if episode.policy_command is not None and episode.intervening is not None:
        values[POLICY_COMMAND] = episode.policy_command.astype(f32)
        values[INTERVENING] = episode.intervening.reshape(-1, 1).astype(f32)
    if episode.label is not None:
        # Labelled in shadow: the action is the operator's command; the policy's, which the
        # follower tracked, is kept beside it.
        values[POLICY_COMMAND] = values[ACTION]
        values[ACTION] = episode.label.astype(f32)
        values[INTERVENING] = np.zeros((n, 1), f32)
    if episode.disturbance is not None:
        values[DISTURBANCE] = episode.disturbance.astype(f32)
    return EpisodeFrames(values, header.instruction)


def decode_jpeg(data: bytes) -> np.ndarray:
    """RGB (H, W, 3) uint8."""
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)
    if image is None:
        raise ValueError("undecodable JPEG frame")
    return image[:, :, ::-1]
