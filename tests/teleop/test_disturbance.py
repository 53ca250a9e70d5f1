"""Disturbed demonstrations: the SPEC, the signals' bounds and seeds, and the episode's labels."""

from __future__ import annotations

import numpy as np
import pytest

from core.errors import ConfigError
from teleop.config import TeleopConfig
from teleop.disturbance.signals import PEAK, BandLimitedNoise, EaseBackWindows, PulseTrain
from teleop.disturbance.spec import (
    BOUNDS,
    PRESS_CAP,
    DisturbanceSpec,
    Family,
    parse_disturb,
    spec_text,
)
from teleop.session import Episode
from teleop.tasks.registry import TASKS

LARGEST = tuple(DisturbanceSpec(family, BOUNDS[family].largest) for family in Family)


def test_a_spec_parses_and_prints_back() -> None:
    specs = parse_disturb("approach:0.0075, press:0.5")
    assert specs == (
        DisturbanceSpec(Family.APPROACH, 0.0075),
        DisturbanceSpec(Family.PRESS, 0.5),
    )
    assert parse_disturb(spec_text(specs)) == specs


@pytest.mark.parametrize(
    "text, words",
    [
        ("wobble:0.01", ["unknown family 'wobble'", "approach:", "contact:", "press:", "<="]),
        ("approach", ["not FAMILY:AMPLITUDE", "press:AMPLITUDE"]),
        ("approach:abc", ["not a number"]),
        ("approach:0.5", ["out of range", "0 < amplitude <= 0.015 m"]),
        ("press:0", ["out of range"]),
        ("contact:-0.001", ["out of range"]),
        ("contact:nan", ["out of range"]),
        ("press:0.2,press:0.3", ["given twice"]),
    ],
)
def test_a_refused_spec_names_the_families_and_ranges(text: str, words: list[str]) -> None:
    with pytest.raises(ConfigError) as err:
        parse_disturb(text)
    for word in words:
        assert word in str(err.value)


def test_signals_are_bounded_and_fixed_by_their_seed() -> None:
    t = np.arange(0.0, 30.0, 0.001)
    sigma = 0.01
    noise = BandLimitedNoise(sigma, np.random.default_rng(3))
    values = np.array([noise(x) for x in t[::10]])
    assert np.abs(values).max() <= PEAK * sigma + 1e-12
    assert 0.6 * sigma < values[:, 0].std() < 1.4 * sigma  # scaled to its standard deviation
    assert not values[:, 2].any()  # lateral only
    again = BandLimitedNoise(sigma, np.random.default_rng(3))
    assert np.array_equal(values, np.array([again(x) for x in t[::10]]))
    # Band-limited: little power above 2 Hz (its highest tone) or below 0.5 Hz.
    spectrum = np.abs(np.fft.rfft(values[:, 0])) ** 2
    freqs = np.fft.rfftfreq(len(values), 0.01)
    inside = spectrum[(freqs >= 0.4) & (freqs <= 2.1)].sum()
    assert inside > 0.9 * spectrum.sum()
    pulses = PulseTrain(sigma, np.random.default_rng(4))
    p = np.array([pulses(x) for x in t[::10]])
    assert np.linalg.norm(p, axis=1).max() <= PEAK * sigma + 1e-12
    assert (np.linalg.norm(p, axis=1) > 0).mean() > 0.1  # pulses happen
    windows = EaseBackWindows(np.random.default_rng(5))
    w = np.array([windows(x) for x in t[::10]])
    assert w.min() >= 0.0 and w.max() <= 1.0 and (w > 0).mean() > 0.05


def _run(task: str, seed: int, disturb=(), duration: float | None = None):
    config = TeleopConfig() if duration is None else TeleopConfig(max_duration=duration)
    tracked = []
    with Episode(task, seed, config, render=False, disturb=disturb) as episode:
        samples = []
        for sample in episode.samples():
            samples.append(sample)
            tracked.append(episode.follower.q_des.copy())
        return episode, samples, np.array(tracked)


def test_the_label_is_the_operators_command_and_the_follower_tracks_it_disturbed() -> None:
    episode, samples, tracked = _run("insert_plug", 11, LARGEST, duration=6.0)
    labels = np.array([s.q_des for s in samples])
    leader = np.array([s.leader.q for s in samples])
    offsets = np.array([s.disturbance.joints for s in samples])
    assert np.array_equal(labels, leader)  # the label is the operator's own command
    np.testing.assert_allclose(tracked, labels + offsets, atol=1e-15)
    assert np.abs(offsets).max() > 1e-3  # and it was disturbed
    # The desired pose is the label's, not the tracked command's.
    f = episode.follower
    for sample in samples[::40]:
        np.testing.assert_allclose(sample.pose_desired.position, f.tool_pose(sample.q_des)[0])


def test_a_disturbance_is_fixed_by_the_episode_seed() -> None:
    spec = (DisturbanceSpec(Family.APPROACH, 0.01),)
    _, a, _ = _run("pump_bottle", 5, spec, duration=2.0)
    _, b, _ = _run("pump_bottle", 5, spec, duration=2.0)
    _, c, _ = _run("pump_bottle", 6, spec, duration=2.0)
    da = np.array([s.disturbance.offset for s in a])
    assert np.array_equal(da, np.array([s.disturbance.offset for s in b]))
    assert not np.array_equal(da, np.array([s.disturbance.offset for s in c]))
    assert np.abs(da).max() <= PEAK * 0.01 + 1e-12


def test_off_changes_nothing() -> None:
    _, plain, tracked_plain = _run("flip_rocker_switch", 2, duration=3.0)
    _, off, tracked_off = _run("flip_rocker_switch", 2, (), duration=3.0)
    assert np.array_equal(tracked_plain, tracked_off)
    assert all(s.disturbance is None for s in off)
    assert np.array_equal(np.array([s.q for s in plain]), np.array([s.q for s in off]))


@pytest.mark.parametrize("task", TASKS.names())
def test_the_largest_disturbances_never_trip_the_reflex(task: str) -> None:
    episode, samples, _ = _run(task, 100, LARGEST)
    assert episode.result is not None and episode.result.reflex is None
    offsets = np.array([s.disturbance.offset for s in samples])
    lateral = BOUNDS[Family.APPROACH].largest + BOUNDS[Family.CONTACT].largest
    assert np.abs(offsets[:, :2]).max() <= PEAK * lateral + 1e-12
    assert offsets[:, 2].max() <= PRESS_CAP + 1e-12
