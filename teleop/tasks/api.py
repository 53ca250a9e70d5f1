"""The public task API: everything a task outside this package needs, from one module.

A task written elsewhere (``vtb tasks new``, ``examples/``) imports only from here, so the
names below are the contract that stays; the guide is ``docs/your-own-task.md``.
"""

from teleop.operator.plan import OperatorPlan
from teleop.robot.geoms import RobotGeoms, touching
from teleop.robot.panda_model import ToolSpec
from teleop.scene import TABLE_TOP
from teleop.tasks.base import Task, TaskMonitor, TaskProgress, TaskVariation
from teleop.tasks.spring_slide import SlideClick, SpringSlide

__all__ = [
    "TABLE_TOP",
    "OperatorPlan",
    "RobotGeoms",
    "SlideClick",
    "SpringSlide",
    "Task",
    "TaskMonitor",
    "TaskProgress",
    "TaskVariation",
    "ToolSpec",
    "touching",
]
