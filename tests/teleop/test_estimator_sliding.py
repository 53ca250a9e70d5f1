"""The estimated contact force against the simulator's truth, sliding and pressing."""

import pytest

from teleop.validation import estimation_error


@pytest.mark.parametrize(
    ("task", "least_force"), [("clean_whiteboard", 5.0), ("pump_bottle", 10.0)]
)
def test_the_estimate_tracks_the_truth_in_contact(task: str, least_force: float) -> None:
    err = estimation_error(task, seed=100003)
    assert err.steps > 2000  # seconds of contact: sliding on the board, pressing the pump
    assert err.mean_z_true < -least_force  # pressing down (Franka sign)
    assert err.rms_force <= 3.0, err  # against the truth at the observer's bandwidth
    assert abs(err.z_bias) <= 0.10, err
