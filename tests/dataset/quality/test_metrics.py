"""Metrics on synthetic episodes with known answers."""

import math

import numpy as np
import pytest

from dataset.quality.compute import episode_metrics
from dataset.quality.motion_metrics import HESITATION
from dataset.quality.signals import CONTACT
from teleop.tasks.pump_bottle import PumpBottle
from tests.dataset.quality.synthetic import DT, press


def test_a_planted_overshoot_is_measured_against_the_tasks_required_force() -> None:
    m = episode_metrics(press(peak=45.0, required=30.0))
    assert m.peak_force == pytest.approx(45.0, abs=0.5)
    assert m.required_force == 30.0 and m.required_note == ""
    assert m.overshoot == pytest.approx(15.0, abs=0.5)
    below = episode_metrics(press(peak=25.0, required=30.0))
    assert below.overshoot == 0.0


def test_contact_timing_follows_the_force_threshold() -> None:
    m = episode_metrics(press(contact=(4.0, 8.0), peak=40.0))
    # The triangle passes 3 N (on) 0.15 s after 4 s and falls below 1.5 N (off) 0.075 s
    # before 8 s.
    assert m.first_contact == pytest.approx(4.0 + 3.0 / 40.0 * 2.0, abs=2 * DT)
    assert m.contact_time == pytest.approx(4.0 - 0.15 - 0.075, abs=2 * DT)


def test_a_planted_hesitation_is_found_and_the_final_rest_is_not() -> None:
    plain = episode_metrics(press())
    assert plain.hesitations == 0 and plain.hesitation_time == 0.0
    m = episode_metrics(press(stop=(2.0, 4.0)))
    assert m.hesitations == 1
    assert m.hesitation_time == pytest.approx(2.0, abs=2 * DT)
    short = episode_metrics(press(stop=(2.0, 2.0 + HESITATION / 2)))
    assert short.hesitations == 0
    resting = episode_metrics(press(stop=(8.0, 10.0)))  # still until the end: the rest after
    assert resting.hesitations == 0


def test_chatter_is_the_ripple_rms_and_jerk_is_zero_for_steady_motion() -> None:
    calm = episode_metrics(press())
    shaky = episode_metrics(press(ripple=2.0))
    assert calm.chatter < 0.3
    assert shaky.chatter == pytest.approx(2.0 / math.sqrt(2), rel=0.25)
    assert calm.jerk == pytest.approx(0.0, abs=1e-6)
    assert episode_metrics(press(stop=(2.0, 4.0))).jerk > 1.0  # the stop and the restart


def test_hold_time_uses_the_tasks_done_cue() -> None:
    done = PumpBottle().plan({"bottle_x": 0.5, "bottle_y": 0.0}).done_cue
    m = episode_metrics(press(contact=(4.0, 8.0)))
    # The cue rises linearly over 4-8 s and stays at 1: at or above done_cue from
    # 4 + 4 * done_cue s to the end (10 s).
    assert m.hold_time == pytest.approx(10.0 - (4.0 + 4.0 * done), abs=2 * DT)


def test_recoveries_count_the_planted_pushes() -> None:
    m = episode_metrics(press(pushes=(1.0, 2.5, 5.0)))
    assert m.disturbance_peaks == 3
    # A push 2.5 mm * (1 - cos(2 pi s / 0.5 s)) peaks at 0.25 s and is back below 2 mm once
    # cos >= 0.2 again: at 0.5 s * (1 - acos(0.2) / (2 pi)).
    back = 0.5 * (1 - np.arccos(0.2) / (2 * np.pi)) - 0.25
    assert m.recovery_max == pytest.approx(back, abs=2 * DT)
    assert episode_metrics(press()).disturbance_peaks is None


def test_a_task_without_required_force_says_so(monkeypatch) -> None:
    monkeypatch.setattr(PumpBottle, "required_force", None)
    m = episode_metrics(press())
    assert m.required_force is None and m.overshoot is None
    assert m.required_note == "task pump_bottle defines no required force"
    unknown = episode_metrics(press(task="stack_cups"))
    assert unknown.required_note == "task 'stack_cups' is not registered"


def test_contact_detection_is_the_estimated_force_hysteresis() -> None:
    wrench = np.zeros((6, 6))
    wrench[:, 2] = [0.0, -3.5, -2.0, -1.4, -2.0, 0.0]
    assert CONTACT(wrench).tolist() == [False, True, True, False, False, False]
