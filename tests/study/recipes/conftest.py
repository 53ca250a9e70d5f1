"""Round 0 of the DAgger tests: one toy demonstration recipe, shared by the package."""

from pathlib import Path

import pytest

from study.recipes.demo_recipe import run_demo_recipe
from study.recipes.recipe import DemoRecipe
from tests.study.recipes.test_demo_recipe import TASK, _study


@pytest.fixture(scope="package")
def start(tmp_path_factory) -> Path:
    """A toy demonstration recipe's task folder (2 demonstrations, trained, evaluated)."""
    root = tmp_path_factory.mktemp("recipes")
    run_demo_recipe(DemoRecipe(2), TASK, root, _study(2), log=lambda s: None)
    return root / "demos-2" / TASK
