"""The slow-fast policy: a frozen backbone predicts a chunk, the adapter refines every step.

1. At the start of a chunk the backbone predicts H actions from the observation (optionally
   arriving ``latency_ticks`` control ticks late, while the last command is held).
2. The adapter encodes the chunk once (z_a is cached).
3. At each 30 Hz tick k it predicts a_res from z_a and the latest force window;
   a_exe = a_k + a_res, bounded by the adapter and clipped to the joint limits. With
   ``ForceUpdate.CHUNK`` (a diagnostic) the window is the one read at the chunk's start.
4. After H ticks the backbone runs again; inline (the default), backbone and adapter never
   run at the same time.

A backbone call is one long step of the control loop. With ``prefetch_ticks`` P > 0 the next
chunk is asked for P ticks before the current one ends, from that tick's observation, in a
thread of its own, and taken at the chunk's end: the loop goes on commanding the current chunk
meanwhile and waits only when the backbone needs more than P ticks (P / 30 s). The chunk is
taken at a fixed tick whatever the wall clock says, so a seed still fixes an episode; the
price is a chunk planned from an observation P ticks old (the first chunk is still asked for
at once).

It drives the follower through teleop's ``CommandSource`` interface and sees only what a real
policy would: measured joints, estimated external torques or wrench, the visible scene
(with perception noise) and, if the backbone asks, the cameras. A backbone whose state
layout has force (``dataset.force_state``) gets the estimated wrench and external torques
in its ``observation.state``; any other gets the joints alone.
"""

from __future__ import annotations

import functools
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

import numpy as np
import torch

from adapter.force_update import ForceUpdate
from adapter.model import ResidualAdapter
from core.errors import ConfigError
from dataset.backbone import Backbone
from dataset.features import ENV_STATE, PERCEPTION_NOISE, STATE, image_key, joint_state
from dataset.force_state import reads_force, state_with_force
from dataset.residuals.choices import Space
from dataset.residuals.spaces import ChunkKinematics
from teleop.command_source import CommandSource, FollowerReadout, JointCommand
from teleop.robot.panda_model import ToolSpec

CONTROL_RATE = 30.0
"""Hz, the execution rate of the paper (and of the recorded demonstrations)."""


@functools.cache
def _prefetcher() -> ThreadPoolExecutor:
    """The process's one thread for prefetched chunks (policies of successive trials share
    it; one chunk is under way at a time)."""
    return ThreadPoolExecutor(1, thread_name_prefix="vtb-backbone")


class SlowFastPolicy(CommandSource):
    def __init__(
        self,
        backbone: Backbone,
        adapter: ResidualAdapter | None,
        *,
        tool: ToolSpec,
        visible: dict[str, float],
        instruction: str,
        seed: int,
        space: Space = Space.JOINT,
        latency_ticks: int = 0,
        cameras: Callable[[], dict[str, np.ndarray]] | None = None,
        name: str = "vt-bridge",
        force_update: ForceUpdate = ForceUpdate.TICK,
        prefetch_ticks: int = 0,
    ) -> None:
        self.backbone, self.adapter = backbone, adapter
        self.force_update = ForceUpdate(force_update)
        self.space = space
        self.kinematics = ChunkKinematics(tool)
        model = self.kinematics.dynamics.model
        self.lower = np.asarray(model.lowerPositionLimit[:7])
        self.upper = np.asarray(model.upperPositionLimit[:7])
        self.visible = np.asarray(list(visible.values())[:2], dtype=float)
        self.instruction = instruction
        self.rng = np.random.default_rng([seed, 0x5EE])
        self.latency_ticks = latency_ticks
        self.cameras = cameras
        self.name = name
        self.horizon = backbone.horizon if adapter is None else adapter.cfg.horizon
        if backbone.horizon < self.horizon:
            raise ConfigError(
                f"backbone {backbone.id} predicts {backbone.horizon} steps; the "
                f"adapter refines chunks of {self.horizon}"
            )
        if not 0 <= prefetch_ticks < self.horizon:
            raise ConfigError(
                f"--prefetch must be 0 .. {self.horizon - 1} ticks (the chunk has "
                f"{self.horizon}), got {prefetch_ticks}"
            )
        if prefetch_ticks and latency_ticks:
            raise ConfigError("give --latency or --prefetch, not both")
        self.prefetch_ticks = prefetch_ticks
        window = adapter.cfg.window if adapter is not None else 1
        self.forces: deque[np.ndarray] = deque(maxlen=window)
        self.encodes = 0
        """How many chunks the adapter encoded (one per chunk)."""
        self.backbone_calls = 0
        self.backbone_seconds = 0.0
        """Wall seconds spent in the backbone's ``predict_chunk`` (all chunks)."""
        self.added_seconds = 0.0
        """Wall seconds the policy adds on top: the chunk's preparation, its encoding and
        every tick's residual (the refiner's or the adapter's added time)."""
        self._reset_state()

    def _reset_state(self) -> None:
        self._next_tick = 0.0
        self._chunk: np.ndarray | None = None
        self._nominal: np.ndarray | None = None
        self._z_a: torch.Tensor | None = None
        self._held_window: torch.Tensor | None = None
        self._k = 0
        self._wait = 0
        self._command: JointCommand | None = None
        self._pending: Future | None = None
        self.forces.clear()

    def reset(self, follower: FollowerReadout) -> None:
        self._reset_state()
        q = np.asarray(follower.q)
        self._command = JointCommand(q[:7].copy(), float(q[7:9].mean()))

    @property
    def phase(self) -> str:
        return self.name

    def _observation(self, follower: FollowerReadout) -> dict:
        q = np.asarray(follower.q)
        state = joint_state(q)
        if reads_force(self.backbone.state_names):
            wrench = np.asarray(follower.wrench_ext, dtype=float)
            state = state_with_force(state, wrench, np.asarray(follower.tau_ext, dtype=float))
        obs: dict = {
            STATE: state,
            ENV_STATE: self.visible + self.rng.normal(0.0, PERCEPTION_NOISE, 2),
            "task": self.instruction,
        }
        keys = self.backbone.input_keys
        if any(k.startswith("observation.images.") for k in keys):
            if self.cameras is None:
                raise RuntimeError("this backbone reads cameras; give the policy a camera source")
            for name, image in self.cameras().items():
                obs[image_key(name)] = image.transpose(2, 0, 1).astype(np.float32) / 255.0
        return obs

    def _reading(self, follower: FollowerReadout) -> np.ndarray:
        if self.space is Space.JOINT:
            return np.asarray(follower.tau_ext, dtype=float).copy()
        return np.asarray(follower.wrench_ext, dtype=float).copy()

    @torch.inference_mode()
    def _tick(self, follower: FollowerReadout) -> None:
        self.forces.append(self._reading(follower))
        if self._chunk is None or self._k >= self.horizon:
            if self._wait < self.latency_ticks:  # the backbone is still thinking: hold
                self._wait += 1
                return
            self._wait = 0
            if self._pending is not None:
                chunk, seconds = self._pending.result()
                self._pending = None
            else:
                chunk, seconds = self._predict(self._observation(follower))
            called = time.perf_counter()
            self.backbone_seconds += seconds
            self.backbone_calls += 1
            self._chunk = chunk[: self.horizon].astype(float)
            self._k = 0
            self._chunk = self.prepare_chunk(self._chunk)
            if self.adapter is not None:
                self._nominal = self._nominal_chunk()  # once per chunk (FK in Cartesian space)
                self._z_a = self.adapter.encode_chunk(
                    torch.as_tensor(self._nominal[None], dtype=torch.float32)
                )
                self.encodes += 1
                if self.force_update is ForceUpdate.CHUNK:
                    self._held_window = self._force_window()
            self.added_seconds += time.perf_counter() - called
        if self.prefetch_ticks and self._k == self.horizon - self.prefetch_ticks:
            # The observation (cameras included) is read here, in the loop's thread.
            self._pending = _prefetcher().submit(self._predict, self._observation(follower))
        action = self._chunk[self._k].copy()
        if self.adapter is not None:
            start = time.perf_counter()
            action = self._refine(action)
            self.added_seconds += time.perf_counter() - start
        q_des = np.clip(action[:7], self.lower, self.upper)
        self._command = JointCommand(q_des, float(np.clip(action[7], 0.0, 0.04)))
        self._k += 1

    @torch.inference_mode()  # per thread: the prefetching thread needs its own
    def _predict(self, observation: dict) -> tuple[np.ndarray, float]:
        """The backbone's chunk for ``observation`` and the wall seconds it took."""
        start = time.perf_counter()
        chunk = np.asarray(self.backbone.predict_chunk(observation))
        return chunk, time.perf_counter() - start

    def prepare_chunk(self, chunk: np.ndarray) -> np.ndarray:
        """Hook for a chunk-level baseline: (H, dim) in, (H, dim) out; the identity here.
        ``self.forces[-1]`` is the reading at the chunk's start."""
        return chunk

    def _nominal_chunk(self) -> np.ndarray:
        if self.space is Space.JOINT:
            return self._chunk
        return self.kinematics.joint_to_cartesian(self._chunk)

    def _force_window(self) -> torch.Tensor:
        """(1, n, force_dim): the latest readings, the first repeated to fill the window."""
        window = list(self.forces)
        n = self.adapter.cfg.window
        padded = [window[0]] * (n - len(window)) + window  # as in the residual dataset
        return torch.as_tensor(np.stack(padded)[None], dtype=torch.float32)

    def _refine(self, action: np.ndarray) -> np.ndarray:
        if self.force_update is ForceUpdate.CHUNK:
            forces = self._held_window
        else:
            forces = self._force_window()
        step = torch.tensor([self._k])
        nominal = self._nominal[self._k]
        a_k = torch.as_tensor(nominal[None], dtype=torch.float32)
        residual = self.adapter.residual(self._z_a, forces, step, a_k)[0].numpy().astype(float)
        if self.space is Space.JOINT:
            return action + residual
        return self.kinematics.cartesian_to_joint(nominal + residual, action)

    def step(self, follower: FollowerReadout, visible_cue: float) -> JointCommand:
        if follower.time + 1e-9 >= self._next_tick:
            self._next_tick += 1.0 / CONTROL_RATE
            self._tick(follower)
        assert self._command is not None
        return self._command
