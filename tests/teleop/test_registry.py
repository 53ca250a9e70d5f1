import pytest

from core.errors import DuplicateNameError, UnknownNameError
from teleop.registry import Registry
from teleop.tasks.registry import TASKS


def test_unknown_task_lists_the_known_ones() -> None:
    with pytest.raises(UnknownNameError) as info:
        TASKS.create("pump_botle")
    message = str(info.value)
    for name in ("pump_bottle", "clean_whiteboard", "insert_plug", "flip_rocker_switch"):
        assert name in message


def test_duplicate_registration_raises() -> None:
    registry: Registry[int] = Registry("thing")
    registry.register("a", lambda: 1)
    with pytest.raises(DuplicateNameError):
        registry.register("a", lambda: 2)
    assert registry.create("a") == 1


def test_each_task_is_registered_under_its_own_name() -> None:
    # the registry names each task's module and class without importing it: they must agree
    for name in TASKS.names():
        assert TASKS.create(name).name == name


def test_require_names_a_registered_entry_and_lists_the_options_on_a_miss() -> None:
    registry: Registry[int] = Registry("gadget")
    built = []
    registry.register("a", lambda: built.append(1) or 1)
    assert registry.require("a") == "a" and not built  # nothing is built
    with pytest.raises(UnknownNameError, match="'b'.*a"):
        registry.require("b")
