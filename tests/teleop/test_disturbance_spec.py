"""One canonical form for a disturbance SPEC: another order or spelling of the same
disturbance is the same spec, text and recipe; odd numbers are refused; a refusal shows the
value as given."""

from __future__ import annotations

import pytest

from core.errors import ConfigError
from study.recipes.recipe import DemoRecipe
from teleop.disturbance.spec import parse_disturb, spec_text

SAME = [
    "approach:0.0075,press:0.3",
    "press:0.3,approach:0.0075",
    " press:0.30 , approach:7.5e-3",
    "approach:7.50E-03,press:.3",
]


def test_the_same_disturbance_is_one_spec_one_text_one_recipe() -> None:
    specs = {parse_disturb(text) for text in SAME}
    assert len(specs) == 1
    (spec,) = specs
    assert spec_text(spec) == "approach:0.0075,press:0.3"
    assert parse_disturb(spec_text(spec)) == spec  # the text reads back as itself
    names = {DemoRecipe.parse(50, text).name for text in SAME}
    assert names == {"disturb-approach0.0075+press0.3-50"}


def test_specs_that_differ_print_differently() -> None:
    a, b = parse_disturb("approach:0.0075"), parse_disturb("approach:0.00750001")
    assert a != b and spec_text(a) != spec_text(b)


@pytest.mark.parametrize("value", ["1_0e-3", "0x1p-7", "1e-3e", "0..1", "½"])
def test_a_number_a_person_would_not_write_is_refused(value) -> None:
    with pytest.raises(ConfigError, match=f"amplitude '{value}' is not a number"):
        parse_disturb(f"approach:{value}")


def test_out_of_range_shows_the_value_as_given() -> None:
    with pytest.raises(ConfigError, match=r"--disturb approach:7\.5e-2: out of range"):
        parse_disturb("approach:7.5e-2")


def test_an_empty_spec_is_refused_by_the_recipe_as_by_the_recording() -> None:
    with pytest.raises(ConfigError, match="is not FAMILY:AMPLITUDE"):
        DemoRecipe.parse(50, "")
    assert DemoRecipe.parse(50, None).name == "demos-50"
