"""Compiled dense linear algebra for the 6 x 7 tool Jacobians of the 1 kHz loop.

NumPy's ``linalg`` spends most of its 10-30 us on a 6 x 6 problem in Python-level checks, which
the loop pays at 100 Hz for the wrench map and the leader's null-space projector. These numba
kernels do the same algebra in about a microsecond: a Cholesky solve for the damped
least-squares map (the matrix is symmetric positive definite) and a Jacobi eigen-decomposition
of J J^T for the pseudo-inverse projector, with ``np.linalg.pinv``'s singular-value cutoff.
They agree with NumPy to rounding (tested). ``cache=True`` compiles once per machine.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_JACOBI_SWEEPS = 60


@njit(cache=True)
def damped_wrench_map(jacobian: np.ndarray, reg: float) -> np.ndarray:
    """W = (J J^T + reg I)^-1 J for J (m, n) (m = 6 for a tool Jacobian); returns (m, n)."""
    m, n = jacobian.shape
    a = np.empty((m, m))
    for i in range(m):
        for j in range(i + 1):
            s = 0.0
            for k in range(n):
                s += jacobian[i, k] * jacobian[j, k]
            a[i, j] = s
    for i in range(m):
        a[i, i] += reg
    # Cholesky, lower triangle in place: A = L L^T.
    for j in range(m):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        d = math.sqrt(d)
        a[j, j] = d
        for i in range(j + 1, m):
            s = a[i, j]
            for k in range(j):
                s -= a[i, k] * a[j, k]
            a[i, j] = s / d
    out = np.empty((m, n))
    for c in range(n):  # forward then back substitution, one column of J at a time
        for i in range(m):
            s = jacobian[i, c]
            for k in range(i):
                s -= a[i, k] * out[k, c]
            out[i, c] = s / a[i, i]
        for i in range(m - 1, -1, -1):
            s = out[i, c]
            for k in range(i + 1, m):
                s -= a[k, i] * out[k, c]
            out[i, c] = s / a[i, i]
    return out


@njit(cache=True)
def symmetric_eigen(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (m,) and eigenvectors (columns, (m, m)) of a symmetric (m, m) matrix, by
    cyclic Jacobi rotations (accurate to rounding for the small matrices used here)."""
    m = matrix.shape[0]
    a = matrix.copy()
    v = np.eye(m)
    scale = 0.0
    for i in range(m):
        for j in range(m):
            scale += a[i, j] * a[i, j]
    for _ in range(_JACOBI_SWEEPS):
        off = 0.0
        for p in range(m - 1):
            for q in range(p + 1, m):
                off += a[p, q] * a[p, q]
        if off <= 1e-30 * scale:  # off-diagonal norm 1e-15 of the whole: rounding level
            break
        for p in range(m - 1):
            for q in range(p + 1, m):
                apq = a[p, q]
                if apq == 0.0:
                    continue
                theta = (a[q, q] - a[p, p]) / (2.0 * apq)
                t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                if theta < 0.0:
                    t = -t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(m):  # A <- A G (columns p, q)
                    akp, akq = a[k, p], a[k, q]
                    a[k, p] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(m):  # A <- G^T A (rows p, q)
                    apk, aqk = a[p, k], a[q, k]
                    a[p, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk
                for k in range(m):
                    vkp, vkq = v[k, p], v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq
    values = np.empty(m)
    for i in range(m):
        values[i] = a[i, i]
    return values, v


@njit(cache=True)
def nullspace_projector(jacobian: np.ndarray, rcond: float) -> np.ndarray:
    """N = I - J^+ J (n, n) for J (m, n), with ``np.linalg.pinv(J, rcond)``'s cutoff: singular
    values at most ``rcond`` times the largest count as zero."""
    m, n = jacobian.shape
    jjt = np.empty((m, m))
    for i in range(m):
        for j in range(m):
            s = 0.0
            for k in range(n):
                s += jacobian[i, k] * jacobian[j, k]
            jjt[i, j] = s
    values, vectors = symmetric_eigen(jjt)
    top = 0.0
    for i in range(m):
        top = max(top, values[i])
    cutoff = rcond * rcond * top  # on sigma^2: sigma_i > rcond * sigma_max
    out = np.eye(n)
    w = np.empty(n)
    for i in range(m):
        lam = values[i]
        if not lam > cutoff:
            continue
        for k in range(n):  # w = J^T u_i = sigma_i v_i
            s = 0.0
            for r in range(m):
                s += jacobian[r, k] * vectors[r, i]
            w[k] = s
        for k in range(n):
            for c in range(n):
                out[k, c] -= w[k] * w[c] / lam
    return out
