"""The precompiled per-sample CDR layouts give the dynamic serialiser's bytes, topic by topic."""

from dataclasses import replace

import numpy as np
import pytest
from mcap_ros2._dynamic import serialize_dynamic

from recorder.messages import sample_messages
from recorder.ros2_types import MSGDEFS, SPEC_BY_TOPIC, Ros2Type
from recorder.sample_encoder import SampleEncoder
from teleop.command_source import SharedControlState
from teleop.config import CameraConfig, TeleopConfig
from teleop.disturbance.state import DisturbanceState
from teleop.sample import Sample
from teleop.session import Episode

LOG_TIME = 1_750_000_123_456_789_012


def _reference(sample: Sample) -> list[tuple[str, bytes]]:
    """sample_messages through mcap_ros2's dynamic serialiser (JSON payloads as they are)."""
    out = []
    for topic, payload in sample_messages(sample, LOG_TIME, 90):
        if not isinstance(payload, bytes):
            kind = Ros2Type(SPEC_BY_TOPIC[topic.value].schema)
            payload = serialize_dynamic(kind.value, MSGDEFS[kind])[kind.value](payload)
        out.append((topic.value, payload))
    return out


@pytest.fixture(scope="module")
def samples() -> list[Sample]:
    config = TeleopConfig(max_duration=0.3, camera=CameraConfig(width=64, height=48))
    with Episode("insert_plug", 5, config) as episode:
        return list(episode.samples())


def test_teleop_samples_encode_as_the_dynamic_serialiser(samples: list[Sample]) -> None:
    encoder = SampleEncoder()
    for sample in samples[::3]:
        fast = [(t.value, b) for t, b in encoder.encode(sample, LOG_TIME, 90)]
        assert fast == _reference(sample)
    assert len(fast) == 13  # two images, seven follower topics, three leader topics, progress


def test_policy_and_shared_control_samples_encode_as_the_dynamic_serialiser(
    samples: list[Sample],
) -> None:
    rng = np.random.default_rng(1)
    shared = SharedControlState(rng.normal(size=8), rng.normal(size=8), True)
    cases = [
        replace(samples[-1], leader=None, images=None),  # a policy drives, no cameras
        replace(samples[-1], shared=shared, q_des=list(samples[-1].q_des)),  # list: any sequence
        replace(samples[-1], tau=np.full(9, np.nan)),  # NaN packs as the serialiser packs it
        replace(  # a disturbed demonstration
            samples[-1], disturbance=DisturbanceState(rng.normal(size=3), rng.normal(size=7))
        ),
        replace(samples[-1], leader=None, label=rng.normal(size=8)),  # labelled in shadow
    ]
    encoder = SampleEncoder()
    for sample in cases:
        fast = [(t.value, b) for t, b in encoder.encode(sample, LOG_TIME, 90)]
        assert fast == _reference(sample)
