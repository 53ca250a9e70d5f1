"""Small-sample statistics for success counts: Wilson intervals and the exact McNemar test.

Closed formulas only, no SciPy: the Wilson score interval (Wilson 1927) for k successes in n
Bernoulli trials, and the two-sided exact McNemar test, a binomial test of the discordant pairs
of two methods run on the same seeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Z95 = 1.959963984540054
"""The standard normal quantile for a two-sided 95% interval."""


@dataclass(frozen=True)
class Interval:
    """A proportion's confidence interval, both bounds in [0, 1]."""

    low: float
    high: float


def wilson_interval(k: int, n: int, z: float = Z95) -> Interval:
    """Wilson score interval of k successes in n trials (95% by default).

    Unlike the normal approximation it stays inside [0, 1] and is not empty at k = 0 or k = n:
    0/10 gives 0.000-0.278, 8/20 gives 0.219-0.613.
    """
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n and n >= 1, got k={k}, n={n}")
    p = k / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # At k = 0 (k = n) the low (high) bound is exactly 0 (1); the formula leaves rounding.
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == n else min(1.0, centre + half)
    return Interval(low, high)


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value from the discordant pair counts.

    ``only_a``: seeds on which A succeeded and B failed; ``only_b`` the reverse. Under the null
    hypothesis each discordant pair goes either way with probability 1/2, so the p-value is
    twice the binomial tail of the smaller count, capped at 1; with no discordant pairs it is 1.
    """
    if only_a < 0 or only_b < 0:
        raise ValueError(f"discordant counts must be >= 0, got {only_a}, {only_b}")
    n = only_a + only_b
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(only_a, only_b) + 1)) / 2**n
    return min(1.0, 2.0 * tail)
