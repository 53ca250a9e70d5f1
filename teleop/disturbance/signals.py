"""Seeded disturbance signals of time: band-limited noise, pulse trains and ease-back windows.

Each is drawn once from its generator at construction, so a seed fixes the whole signal, and
evaluated at any time without further draws (the 1 kHz loop calls them every step).
"""

from __future__ import annotations

import math

import numpy as np

NOISE_BAND = (0.5, 2.0)
"""Hz, the band of the approach noise."""
NOISE_TONES = 6
"""Sinusoids per axis: enough for a noise-like signal, few enough to cost nothing."""
PEAK = 3.0
"""Every signal is clipped at this many amplitudes (standard deviations)."""


class BandLimitedNoise:
    """(3,) lateral offset, m: per horizontal axis a sum of ``NOISE_TONES`` sinusoids with
    frequencies uniform in ``NOISE_BAND`` and random phases, scaled to standard deviation
    ``sigma`` and clipped at ``PEAK * sigma``; z is 0."""

    def __init__(self, sigma: float, rng: np.random.Generator) -> None:
        self.sigma = sigma
        self._omega = 2 * math.pi * rng.uniform(*NOISE_BAND, (2, NOISE_TONES))
        self._phase = rng.uniform(0.0, 2 * math.pi, (2, NOISE_TONES))
        self._amp = sigma * math.sqrt(2.0 / NOISE_TONES)

    def __call__(self, t: float) -> np.ndarray:
        xy = self._amp * np.sin(self._omega * t + self._phase).sum(axis=1)
        bound = PEAK * self.sigma
        return np.array([min(max(xy[0], -bound), bound), min(max(xy[1], -bound), bound), 0.0])


class PulseTrain:
    """(3,) lateral pulses, m, starting ``start`` s after the train is armed: raised-cosine
    bumps of 0.2-0.5 s, one every 0.6-1.6 s, each in a random horizontal direction with a
    size drawn from N(0, sigma) clipped at ``PEAK * sigma``."""

    def __init__(self, sigma: float, rng: np.random.Generator, horizon: float = 120.0) -> None:
        starts, durations, vectors = [], [], []
        t = rng.uniform(0.3, 0.8)
        while t < horizon:
            duration = rng.uniform(0.2, 0.5)
            size = min(abs(rng.normal(0.0, sigma)), PEAK * sigma)
            angle = rng.uniform(0.0, 2 * math.pi)
            starts.append(t)
            durations.append(duration)
            vectors.append((size * math.cos(angle), size * math.sin(angle), 0.0))
            t += duration + rng.uniform(0.6, 1.6)
        self._starts = np.array(starts)
        self._durations = np.array(durations)
        self._vectors = np.array(vectors)

    def __call__(self, t: float) -> np.ndarray:
        """The offset ``t`` s after arming."""
        i = int(np.searchsorted(self._starts, t, side="right")) - 1
        if i < 0:
            return np.zeros(3)
        s = (t - self._starts[i]) / self._durations[i]
        if s >= 1.0:
            return np.zeros(3)
        return self._vectors[i] * (0.5 - 0.5 * math.cos(2 * math.pi * s))


class EaseBackWindows:
    """A 0..1 envelope ``start`` s after arming: sine-squared windows of 0.2-0.6 s, the first
    after 0.3-1.0 s of pressing, then one every 0.8-2.0 s."""

    def __init__(self, rng: np.random.Generator, horizon: float = 120.0) -> None:
        starts, durations = [], []
        t = rng.uniform(0.3, 1.0)
        while t < horizon:
            duration = rng.uniform(0.2, 0.6)
            starts.append(t)
            durations.append(duration)
            t += duration + rng.uniform(0.8, 2.0)
        self._starts = np.array(starts)
        self._durations = np.array(durations)

    def __call__(self, t: float) -> float:
        i = int(np.searchsorted(self._starts, t, side="right")) - 1
        if i < 0:
            return 0.0
        s = (t - self._starts[i]) / self._durations[i]
        return math.sin(math.pi * s) ** 2 if s < 1.0 else 0.0


def min_jerk(s: float) -> float:
    """0 -> 1 smoothly for s in [0, 1] (clipped outside)."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
