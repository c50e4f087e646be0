"""Quaternions as numpy arrays (…×4, scalar first, Hamilton product), for rotations from body
axes to a frame: v_frame = q ⊗ v_body ⊗ q*."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def _product_tensor() -> Array:
    """C with (p ⊗ q)_i = Σ_jk C_ijk p_j q_k, as a 16 × 4 matrix over the pairs (j, k)."""
    c = np.zeros((4, 4, 4))
    table = {
        (0, 0): (0, 1.0), (1, 1): (0, -1.0), (2, 2): (0, -1.0), (3, 3): (0, -1.0),
        (0, 1): (1, 1.0), (1, 0): (1, 1.0), (2, 3): (1, 1.0), (3, 2): (1, -1.0),
        (0, 2): (2, 1.0), (2, 0): (2, 1.0), (3, 1): (2, 1.0), (1, 3): (2, -1.0),
        (0, 3): (3, 1.0), (3, 0): (3, 1.0), (1, 2): (3, 1.0), (2, 1): (3, -1.0),
    }  # fmt: skip
    for (j, k), (i, sign) in table.items():
        c[i, j, k] = sign
    return c.transpose(1, 2, 0).reshape(16, 4)


PRODUCT = _product_tensor()


def multiply(p: Array, q: Array) -> Array:
    """The Hamilton products p ⊗ q of two stacks of quaternions (N × 4 each, or one 4 and N × 4)."""
    p2, q2 = np.atleast_2d(p), np.atleast_2d(q)
    pairs = (p2[:, :, None] * q2[:, None, :]).reshape(-1, 16)
    out = pairs @ PRODUCT
    return out if (np.ndim(p) == 2 or np.ndim(q) == 2) else out[0]


def conjugate(q: Array) -> Array:
    """The conjugates (inverses of unit quaternions) of q (…×4)."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def normalised(q: Array) -> Array:
    """q scaled to unit length (…×4)."""
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def from_rotation_vector(v_rad: Array) -> Array:
    """The quaternions of rotation vectors (…×3, rad): angle |v| about v/|v|, exact."""
    angle = np.linalg.norm(v_rad, axis=-1, keepdims=True)
    half_sinc = 0.5 * np.sinc(angle / (2.0 * np.pi))  # sin(|v|/2)/|v|, 1/2 at 0
    return np.concatenate([np.cos(0.5 * angle), half_sinc * v_rad], axis=-1)


def from_euler(roll_rad: Array | float, pitch_rad: Array | float, yaw_rad: Array | float) -> Array:
    """The quaternions of Euler angles in the aerospace order (yaw, then pitch, then roll): body
    to frame, rad."""
    r, p, y = (0.5 * np.asarray(a, dtype=np.float64) for a in (roll_rad, pitch_rad, yaw_rad))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )


def to_euler(q: Array) -> tuple[Array, Array, Array]:
    """Roll, pitch and yaw (rad) of quaternions (…×4), the aerospace order."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def to_matrix(q: Array) -> Array:
    """The rotation matrices (…×3×3) of unit quaternions (…×4): v_frame = R @ v_body."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=-2,
    )


def rotation_angle(q: Array) -> Array:
    """The rotation angles of unit quaternions (…×4), rad, in [0, π]."""
    return 2.0 * np.arctan2(np.linalg.norm(q[..., 1:], axis=-1), np.abs(q[..., 0]))


def to_rotation_vector(q: Array) -> Array:
    """The rotation vectors (…×3, rad) of unit quaternions (…×4), angle in [0, π]: the inverse of
    `from_rotation_vector`."""
    q = np.where(q[..., :1] < 0.0, -q, q)  # the same rotation, the shorter way round
    s = np.linalg.norm(q[..., 1:], axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(s, q[..., :1])
    half_sinc = 0.5 * np.sinc(angle / (2.0 * np.pi))  # sin(angle/2)/angle, 1/2 at 0
    return np.asarray(q[..., 1:] / half_sinc)
