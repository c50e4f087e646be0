"""Measured specific force in the runway's axes, and n_x along a direction.

The convention is the project's `dynamics/air_data.py` `body_to_runway`: body axes forward,
right, down; runway axes along (towards the runway's end), across to the right, up; the
attitude the Euler angles roll φ, pitch θ and heading from the runway ψ (yaw, then pitch, then
roll), here as the quaternion of `attitude.py`. Either function can stand for the other.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

import sensors.quaternion as quat
from sensors.unit_errors import G0_MPS2

Array = NDArray[np.float64]

DOWN_TO_UP = np.array([1.0, 1.0, -1.0])


def body_to_runway_matrix(
    roll_rad: Array | float, pitch_rad: Array | float, heading_rad: Array | float
) -> Array:
    """The matrices (…×3×3) from body axes to runway axes (along, across, up) of these Euler
    angles, rad."""
    return DOWN_TO_UP[:, None] * quat.to_matrix(quat.from_euler(roll_rad, pitch_rad, heading_rad))


def specific_force_runway(f_body_mps2: Array, q: Array) -> Array:
    """The specific force (N × 3, along, across, up) in runway axes from the measured one in
    body axes (N × 3) and the attitude (N × 4 or 4), same units as given."""
    r = quat.to_matrix(np.asarray(q, dtype=np.float64))
    f = np.matmul(r, np.asarray(f_body_mps2, dtype=np.float64)[..., None])[..., 0]
    return np.asarray(f * DOWN_TO_UP)


def load_factor_along(f_runway_mps2: Array, direction_runway: Array) -> Array:
    """n_x (g, N): the specific force in runway axes (N × 3, m/s²) along a direction in runway
    axes (N × 3 or 3, any length; along, across, up)."""
    d = np.asarray(direction_runway, dtype=np.float64)
    unit = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return np.asarray(np.sum(f_runway_mps2 * unit, axis=-1) / G0_MPS2)
