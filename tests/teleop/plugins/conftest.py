"""Each test starts with no task references in the environment, and leaves none behind."""

import pytest

from teleop.tasks.registry import REFERENCES_ENV


@pytest.fixture(autouse=True)
def _no_task_references(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(REFERENCES_ENV, "")
