"""Clean whiteboard: wipe a marked area with the held eraser; ink comes off only under force."""

from __future__ import annotations

import mujoco
import numpy as np

from teleop.operator.plan import OperatorPlan
from teleop.robot.geoms import RobotGeoms, touching
from teleop.robot.panda_model import HAND_TO_FINGERTIP, ToolSpec
from teleop.tasks.base import Task, TaskMonitor, TaskProgress, TaskVariation

ERASER_HALF = (0.03, 0.05, 0.02)
"""m, half extents of the eraser; its pad sticks 2 cm out of the fingertips."""
ERASER_PAD = HAND_TO_FINGERTIP + 0.02
BOARD_TOP = 0.012
"""m, nominal height of the board surface above the table."""
INK_CELLS = (6, 3)
"""Marked cells along x and y."""
CELL = 0.03
"""m, side of one marked cell."""
WIPE_TIME = 0.12
"""s of contact above the ink force a cell needs to come clean."""
LOOSE_FRACTION = 0.8


class BoardMonitor(TaskMonitor):
    def __init__(self, model: mujoco.MjModel, ink_force: float, period: float) -> None:
        self._model = model
        self._ink_force = ink_force
        self._period = period
        self._board = model.geom("whiteboard").id
        self._eraser = model.geom("tool_eraser").id
        self._robot = RobotGeoms.of(model)
        self._boardset = frozenset({self._board})
        self._cells = [model.geom(f"ink_{i}").id for i in range(INK_CELLS[0] * INK_CELLS[1])]
        self._centres = (
            np.array([model.geom_pos[g][:2] for g in self._cells])
            + model.body("whiteboard").pos[:2]
        )
        self._wiped = np.zeros(len(self._cells))
        self._shown_clean = np.zeros(len(self._cells), dtype=bool)
        self._fraction, self._all_clean = 0.0, False
        """Share of cells clean, and all clean: recounted when a wipe changes them."""
        self._loose = False
        self._force = np.zeros(6)

    def _normal_force(self, data: mujoco.MjData) -> float:
        total = 0.0
        pair = {self._eraser, self._board}
        for i, (g1, g2) in enumerate(data.contact.geom.tolist()):
            if {g1, g2} == pair:
                mujoco.mj_contactForce(self._model, data, i, self._force)
                total += self._force[0]
        return total

    def update(self, data: mujoco.MjData) -> TaskProgress:
        normal = self._normal_force(data)
        if normal >= self._ink_force:
            pad = data.geom_xpos[self._eraser][:2]
            rot = data.geom_xmat[self._eraser].reshape(3, 3)[:2, :2]
            local = (self._centres - pad) @ rot  # cell centres in the pad's axes
            under = (np.abs(local[:, 0]) < ERASER_HALF[0]) & (np.abs(local[:, 1]) < ERASER_HALF[1])
            self._wiped[under] += self._period
            # Cells change only while wiping: recount them then (100 Hz, NumPy costs us).
            clean = self._wiped >= WIPE_TIME
            for i in np.nonzero(clean & ~self._shown_clean)[0]:
                self._model.geom_rgba[self._cells[i]][3] = 0.0  # the cameras see it cleaned
            self._shown_clean = clean
            self._fraction, self._all_clean = float(clean.mean()), bool(clean.all())
        fraction = self._fraction
        self._loose |= fraction > LOOSE_FRACTION
        return TaskProgress(
            phase_cue=fraction,
            contact=touching(data, self._robot, self._boardset),
            loose=self._loose,
            strict=self._all_clean,
        )


class CleanWhiteboard(Task):
    name = "clean_whiteboard"
    instruction = "wipe the marker off the whiteboard with the eraser"
    required_force = "ink_force"
    cue_monotone = True  # cleaned cells stay clean
    hidden_defeats_replay = False  # a replay wipes 10/10 (docs/teleoperation.md)
    tool = ToolSpec(
        name="eraser",
        length=ERASER_PAD,
        mass=0.1,
        half_size=ERASER_HALF,
        rgba=(0.15, 0.15, 0.5, 1.0),
        friction=0.2,
    )

    def sample(self, rng: np.random.Generator) -> TaskVariation:
        return TaskVariation(
            visible={"board_x": rng.uniform(0.45, 0.53), "board_y": rng.uniform(-0.06, 0.06)},
            hidden={
                "ink_force": rng.uniform(8.0, 16.0),
                "height_offset": rng.uniform(-0.005, 0.005),
                "friction": rng.uniform(0.2, 0.45),
            },
        )

    def build(self, spec: mujoco.MjSpec, variation: TaskVariation) -> None:
        v, h = variation.visible, variation.hidden
        top = BOARD_TOP + h["height_offset"]
        board = spec.worldbody.add_body(name="whiteboard", pos=[v["board_x"], v["board_y"], 0.0])
        board.add_geom(
            name="whiteboard",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.16, 0.12, top / 2],
            pos=[0, 0, top / 2],
            rgba=[0.97, 0.97, 0.97, 1.0],
            contype=1,
            conaffinity=1,
            friction=[h["friction"], 0.005, 0.0001],
        )
        nx, ny = INK_CELLS
        for i in range(nx * ny):
            ix, iy = divmod(i, ny)
            board.add_geom(
                name=f"ink_{i}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[CELL / 2 - 0.001, CELL / 2 - 0.001, 0.0004],
                pos=[(ix - (nx - 1) / 2) * CELL, (iy - (ny - 1) / 2) * CELL, top + 0.0004],
                rgba=[0.1, 0.2, 0.8, 1.0],
                contype=0,
                conaffinity=0,
            )

    def monitor(self, model: mujoco.MjModel, variation: TaskVariation) -> TaskMonitor:
        period = 10 * model.opt.timestep  # the session updates detectors every 10 steps
        return BoardMonitor(model, variation.hidden["ink_force"], period)

    def plan(self, visible: dict[str, float]) -> OperatorPlan:
        x, y = visible["board_x"], visible["board_y"]
        half_x = INK_CELLS[0] * CELL / 2
        path = ((x - half_x - 0.01, y), (x + half_x + 0.01, y))
        return OperatorPlan(
            above=(x - half_x - 0.01, y, BOARD_TOP + 0.05),
            contact_height=BOARD_TOP,
            path=path,
            force_start=14.0,
            force_rate=0.0,
            force_max=32.0,
            done_cue=1.0,
            speed=0.05,
            gripper=0.03,
            passes=4,
            force_step=6.0,
        )
