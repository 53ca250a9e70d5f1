"""Leader-follower coupling: position forward, force back."""

import numpy as np
import pytest

from teleop.session import Episode


def test_leader_feels_the_follower_contact() -> None:
    with Episode("pump_bottle", seed=3, render=False) as episode:
        gain = episode.config.leader.feedback_gain
        in_contact = 0
        fed_back: list[np.ndarray] = []
        estimated: list[np.ndarray] = []
        for sample in episode.samples():
            assert sample.leader is not None
            # Position forward: the follower tracks the leader's joints.
            assert np.allclose(sample.q_des, sample.leader.q, atol=1e-3)
            if sample.progress.contact and abs(sample.wrench_ext[2]) > 10.0:
                in_contact += 1
                fed_back.append(sample.leader.feedback_torque)
                estimated.append(sample.tau_ext)
        assert in_contact > 10
        fed, est = np.concatenate(fed_back), np.concatenate(estimated)
        # Force back: the reflected torque is -gain times the estimated external torque (the
        # leader acts on the estimate of one 1 ms step earlier, hence a fit, not equality).
        slope = float(fed @ -est / (est @ est))
        assert slope == pytest.approx(gain, rel=0.02)
        assert np.corrcoef(fed, -est)[0, 1] > 0.99
