"""The pinocchio model's dynamics terms that the 1 kHz loop needs, in one compiled pass.

The observer needs the generalised momentum p = M qd, C^T qd and g; the impedance C qd + g.
pinocchio gives them through three Python calls (``crba``, ``computeCoriolisMatrix``,
``computeGeneralizedGravity``, about 6 us together here, most of it in the bindings). For a tree
of one-degree-of-freedom joints (revolute about the joint's z axis, prismatic along any axis:
the Panda's), one forward and one backward pass in the world frame give them all, from the same
model parameters (joint placements, inertias, gravity), with S_j joint j's motion axis and v_j
its body's spatial velocity:

- p_j = S_j^T H_j, H_j the spatial momentum of the bodies at and after joint j;
- C^T qd_j = (v_j x S_j)^T H_j: d/dt S_j = v_j x S_j, and Mdot = C + C^T for pinocchio's C, so
  this is Mdot qd - C qd;
- C qd and g: the recursive Newton-Euler algorithm at zero joint acceleration, without and
  with gravity.

Spatial vectors are [linear; angular] at the world origin, as in pinocchio. The terms agree
with pinocchio's to rounding (tested); the model is read from pinocchio, not re-derived.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numba import njit

from core.errors import VtbError

# Columns of TreeModel.floats, one row per joint.
_ROT, _POS, _AXIS, _MASS, _LEVER, _INERTIA = 0, 9, 12, 15, 16, 19
_NFLOAT = 28
REVOLUTE_Z, PRISMATIC = 0, 1


@dataclass(frozen=True)
class TreeModel:
    """A pinocchio model of n one-degree-of-freedom joints, packed for the compiled pass."""

    floats: np.ndarray
    """(n, 28) per joint: placement in the parent joint's frame (rotation row-major, 9;
    translation, 3), prismatic axis in the joint frame (3), body mass (1), centre of mass in the
    joint frame (3), rotational inertia about it, joint frame (9, row-major). m, kg, kg m^2."""
    ints: np.ndarray
    """(n, 2) per joint: parent joint index (-1: the fixed base) and kind (REVOLUTE_Z,
    PRISMATIC)."""
    gravity: np.ndarray
    """(3,) m/s^2, world frame."""

    @staticmethod
    def of(model: pin.Model) -> TreeModel:
        """Pack ``model``; raises :class:`VtbError` for a joint the pass does not handle."""
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        n = model.njoints - 1
        if model.nq != n or model.nv != n:
            raise VtbError(f"rigid_body: every joint must have one degree of freedom ({n})")
        floats = np.zeros((n, _NFLOAT))
        ints = np.zeros((n, 2), dtype=np.int64)
        for j in range(n):
            i = j + 1  # pinocchio's joint 0 is the universe
            if model.joints[i].idx_v != j:
                raise VtbError("rigid_body: joints must be in velocity order")
            motion = np.asarray(data.joints[i].S).reshape(6)  # [linear; angular], joint frame
            if np.allclose(motion, [0, 0, 0, 0, 0, 1]):
                kind = REVOLUTE_Z
            elif np.allclose(motion[3:], 0.0):
                kind = PRISMATIC
            else:
                raise VtbError(f"rigid_body: joint {model.names[i]} is neither RZ nor prismatic")
            placement, inertia = model.jointPlacements[i], model.inertias[i]
            floats[j, _ROT : _ROT + 9] = placement.rotation.reshape(9)
            floats[j, _POS : _POS + 3] = placement.translation
            floats[j, _AXIS : _AXIS + 3] = motion[:3]
            floats[j, _MASS] = inertia.mass
            floats[j, _LEVER : _LEVER + 3] = inertia.lever
            floats[j, _INERTIA : _INERTIA + 9] = np.asarray(inertia.inertia).reshape(9)
            ints[j] = (model.parents[i] - 1, kind)
        return TreeModel(floats, ints, np.array(model.gravity.linear, dtype=float))


@njit(cache=True)
def _cross(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def _apply_inertia(
    mass: float,
    com: np.ndarray,
    inertia: np.ndarray,
    motion: np.ndarray,
    out: np.ndarray,
    t: np.ndarray,
) -> None:
    """out (6,) = the spatial inertia (``mass``, world ``com`` (3,), world rotational
    ``inertia`` (3, 3) about it) times ``motion`` (6,), at the world origin; ``t`` (3,) is
    scratch."""
    w = motion[3:]
    _cross(w, com, t)  # velocity (acceleration) of the centre of mass: v + w x c
    for k in range(3):
        out[k] = mass * (motion[k] + t[k])
    _cross(com, out[:3], t)
    for k in range(3):
        out[3 + k] = inertia[k, 0] * w[0] + inertia[k, 1] * w[1] + inertia[k, 2] * w[2] + t[k]


@njit(cache=True)
def dynamics_terms(
    floats: np.ndarray, ints: np.ndarray, gravity: np.ndarray, q: np.ndarray, qd: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(M qd, C^T qd, C qd + g, g), each (n,), at joints ``q`` (n,) and velocities ``qd`` (n,);
    units of the joints (Nm, N; momentum in Nm s, N s)."""
    n = q.shape[0]
    # One allocation for all the scratch (each costs about 50 ns; this runs at 1 kHz).
    work = np.zeros(n * 48 + 45)
    rot = work[: 9 * n].reshape((n, 3, 3))
    pos = work[9 * n : 12 * n].reshape((n, 3))
    axes = work[12 * n : 18 * n].reshape((n, 6))  # S_j, world
    vel = work[18 * n : 24 * n].reshape((n, 6))
    acc = work[24 * n : 30 * n].reshape((n, 6))  # velocity-product acceleration, zero qdd
    momentum = work[30 * n : 36 * n].reshape((n, 6))  # H: own, then with the subtree's
    force = work[36 * n : 42 * n].reshape((n, 6))  # RNEA force without gravity, then subtree
    weight = work[42 * n : 48 * n].reshape((n, 6))  # the same for gravity alone
    rest = work[48 * n :]
    local_rot = rest[:9].reshape((3, 3))
    local_pos = rest[9:12]
    com = rest[12:15]
    inertia = rest[15:24].reshape((3, 3))
    tmp = rest[24:27]
    h = rest[27:33]
    fall = rest[33:39]  # the base's acceleration that stands for gravity: -g
    ds = rest[39:45]
    for k in range(3):
        fall[k] = -gravity[k]
    for j in range(n):
        f = floats[j]
        parent, kind = ints[j, 0], ints[j, 1]
        # Joint motion, then placement in the parent: liMi = placement * joint(q).
        if kind == REVOLUTE_Z:
            c, s = math.cos(q[j]), math.sin(q[j])
            for r in range(3):
                p0, p1, p2 = f[_ROT + 3 * r], f[_ROT + 3 * r + 1], f[_ROT + 3 * r + 2]
                local_rot[r, 0] = p0 * c + p1 * s
                local_rot[r, 1] = -p0 * s + p1 * c
                local_rot[r, 2] = p2
                local_pos[r] = f[_POS + r]
        else:
            for r in range(3):
                for col in range(3):
                    local_rot[r, col] = f[_ROT + 3 * r + col]
                shift = 0.0
                for col in range(3):
                    shift += f[_ROT + 3 * r + col] * f[_AXIS + col] * q[j]
                local_pos[r] = f[_POS + r] + shift
        # oMi = oMi[parent] * liMi.
        if parent < 0:
            # Element by element: an array assignment would compile numba's shape-mismatch
            # error message (string formatting), about half of this kernel's compile time.
            for r in range(3):
                for col in range(3):
                    rot[j, r, col] = local_rot[r, col]
                pos[j, r] = local_pos[r]
        else:
            for r in range(3):
                for col in range(3):
                    rot[j, r, col] = (
                        rot[parent, r, 0] * local_rot[0, col]
                        + rot[parent, r, 1] * local_rot[1, col]
                        + rot[parent, r, 2] * local_rot[2, col]
                    )
                pos[j, r] = pos[parent, r] + (
                    rot[parent, r, 0] * local_pos[0]
                    + rot[parent, r, 1] * local_pos[1]
                    + rot[parent, r, 2] * local_pos[2]
                )
        s_ = axes[j]
        if kind == REVOLUTE_Z:
            for r in range(3):
                s_[3 + r] = rot[j, r, 2]
            _cross(pos[j], s_[3:], tmp)  # linear part at the origin: p x w
            for r in range(3):
                s_[r] = tmp[r]
        else:
            for r in range(3):
                s_[r] = rot[j, r, 0] * f[_AXIS] + rot[j, r, 1] * f[_AXIS + 1]
                s_[r] += rot[j, r, 2] * f[_AXIS + 2]
                s_[3 + r] = 0.0
        for k in range(6):
            vel[j, k] = (vel[parent, k] if parent >= 0 else 0.0) + s_[k] * qd[j]
        # a_j = a_parent + v_j x (S_j qd_j), motion cross product.
        v = vel[j]
        for k in range(6):
            h[k] = s_[k] * qd[j]
        _cross(v[3:], h[:3], tmp)
        for k in range(3):
            acc[j, k] = tmp[k]
        _cross(v[:3], h[3:], tmp)
        for k in range(3):
            acc[j, k] += tmp[k]
        _cross(v[3:], h[3:], tmp)
        for k in range(3):
            acc[j, 3 + k] = tmp[k]
        if parent >= 0:
            for k in range(6):
                acc[j, k] += acc[parent, k]
        # The body's inertia in the world frame.
        for r in range(3):
            com[r] = pos[j, r] + (
                rot[j, r, 0] * f[_LEVER]
                + rot[j, r, 1] * f[_LEVER + 1]
                + rot[j, r, 2] * f[_LEVER + 2]
            )
        for r in range(3):
            for col in range(3):
                tmp[col] = (
                    f[_INERTIA + 3 * 0 + col] * rot[j, r, 0]
                    + f[_INERTIA + 3 * 1 + col] * rot[j, r, 1]
                    + f[_INERTIA + 3 * 2 + col] * rot[j, r, 2]
                )  # (R I)[r, col]
            for col in range(3):
                inertia[r, col] = tmp[0] * rot[j, col, 0] + tmp[1] * rot[j, col, 1]
                inertia[r, col] += tmp[2] * rot[j, col, 2]
        mass = f[_MASS]
        _apply_inertia(mass, com, inertia, v, momentum[j], tmp)
        _apply_inertia(mass, com, inertia, acc[j], force[j], tmp)
        _apply_inertia(mass, com, inertia, fall, weight[j], tmp)
        hj = momentum[j]  # force[j] += v x* H: [w x h_lin; w x h_ang + v x h_lin]
        _cross(v[3:], hj[:3], tmp)
        for k in range(3):
            force[j, k] += tmp[k]
        _cross(v[3:], hj[3:], tmp)
        for k in range(3):
            force[j, 3 + k] += tmp[k]
        _cross(v[:3], hj[:3], tmp)
        for k in range(3):
            force[j, 3 + k] += tmp[k]
    for j in range(n - 1, -1, -1):  # subtree sums
        parent = ints[j, 0]
        if parent >= 0:
            for k in range(6):
                momentum[parent, k] += momentum[j, k]
                force[parent, k] += force[j, k]
                weight[parent, k] += weight[j, k]
    out = np.empty((4, n))
    p, ctq, nle, g = out[0], out[1], out[2], out[3]
    for j in range(n):
        s_, v, hj = axes[j], vel[j], momentum[j]
        # v_j x S_j, motion cross product: [w x s_lin + v x s_ang; w x s_ang].
        _cross(v[3:], s_[:3], tmp)
        for k in range(3):
            ds[k] = tmp[k]
        _cross(v[:3], s_[3:], tmp)
        for k in range(3):
            ds[k] += tmp[k]
        _cross(v[3:], s_[3:], tmp)
        for k in range(3):
            ds[3 + k] = tmp[k]
        pj = cj = qj = gj = 0.0
        for k in range(6):
            pj += s_[k] * hj[k]
            cj += ds[k] * hj[k]
            qj += s_[k] * force[j, k]
            gj += s_[k] * weight[j, k]
        p[j], ctq[j], g[j] = pj, cj, gj
        nle[j] = qj + gj
    return p, ctq, nle, g
