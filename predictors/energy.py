"""The paper's prediction formulas as pure functions (METHOD.md section 2). SI throughout.

Notation: E = h + V^2/(2g) (energy height, m; `dynamics.energy_height`); V true airspeed; X ground coordinate from
brake release; L_obs the distance from the runway end to the obstacle; w the headwind
component (constant). Functions take floats or numpy arrays alike.
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dynamics.units import G0_MPS2

NX_EPS = 1e-3
"""n_x at or below this is 'no energy gain': the energy is unreachable at this rate."""

Num = float | NDArray[np.float64]
F = TypeVar("F", float, NDArray[np.float64])


def air_path_to_energy_m(
    h_m: ArrayLike, v_tas_mps: ArrayLike, nx: ArrayLike, h_obs_m: float, v2_tas_mps: float
) -> Num:
    """Raw S: air path still needed to reach E_req at the present n_x, m (inf if n_x <= eps).

    S = (g (H_obs - h) + 0.5 (V2^2 - V^2)) / (g n_x); negative when the energy is already there.
    """
    h = np.asarray(h_m, dtype=float)
    v = np.asarray(v_tas_mps, dtype=float)
    n = np.asarray(nx, dtype=float)
    num = G0_MPS2 * (h_obs_m - h) + 0.5 * (v2_tas_mps**2 - v * v)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(
            n > NX_EPS, num / (G0_MPS2 * np.maximum(n, NX_EPS)), np.where(num > 0, np.inf, num)
        )
    return s if s.ndim else float(s)


def ground_path_to_energy_m(
    h_m: ArrayLike,
    v_tas_mps: ArrayLike,
    nx: ArrayLike,
    h_obs_m: float,
    v2_tas_mps: float,
    headwind_mps: ArrayLike,
) -> Num:
    """Raw S as ground distance, m, exact for constant n_x and a constant headwind w.

    Model: accelerate at constant n_x to V2, then climb at V2. Along the air path
    dX = ds (V - w)/V: the speed part gives ((V2^2 - V^2)/2 - w (V2 - V)) / (g n_x), the
    height part (H_obs - h)(1 - w/V2) / n_x. Past V2 (or above the obstacle) the parts that
    are already done count as zero.
    """
    h = np.asarray(h_m, dtype=float)
    v = np.asarray(v_tas_mps, dtype=float)
    n = np.asarray(nx, dtype=float)
    w = np.asarray(headwind_mps, dtype=float)
    vv = np.minimum(v, v2_tas_mps)
    speed_part = (0.5 * (v2_tas_mps**2 - vv * vv) - w * (v2_tas_mps - vv)) / G0_MPS2
    # energy already above V2 counts as height
    extra_kin = np.maximum(0.0, (v * v - v2_tas_mps**2) / (2.0 * G0_MPS2))
    height_part = (h_obs_m - h - extra_kin) * (1.0 - w / v2_tas_mps)
    num = speed_part + height_part
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(n > NX_EPS, num / np.maximum(n, NX_EPS), np.where(num > 0, np.inf, num))
    return s if s.ndim else float(s)


def kinematic_ground_distance_m(
    v_target_tas_mps: float, v_tas_mps: ArrayLike, nx: ArrayLike, headwind_mps: ArrayLike
) -> Num:
    """Ground distance to reach a speed at constant n_x in a constant headwind, m.

    D = ((Vt^2 - V^2)/2 - w (Vt - V)) / (g n_x); zero once the speed is reached; inf when
    n_x <= eps and the speed is still ahead.
    """
    v = np.asarray(v_tas_mps, dtype=float)
    n = np.asarray(nx, dtype=float)
    vt = v_target_tas_mps
    w = np.asarray(headwind_mps, dtype=float)
    num = np.where(v < vt, 0.5 * (vt * vt - v * v) - w * (vt - v), 0.0) / G0_MPS2
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.where(num <= 0.0, 0.0, np.where(n > NX_EPS, num / np.maximum(n, NX_EPS), np.inf))
    return d if d.ndim else float(d)


def distance_to_decision_point_m(s_ground_m: F, l_obs_m: float) -> F:
    """D = S - L_obs, m (the paper's D_TPR)."""
    return s_ground_m - l_obs_m


def decision_point_m(x_m: F, d_m: F) -> F:
    """X_dp = X + D, m (the paper's X_TPR)."""
    return x_m + d_m


def runway_reserve_m(runway_length_m: float, x_m: F, d_m: F) -> F:
    """L_res = L_rw - X - D, m: positive when the energy is there before the obstacle."""
    return runway_length_m - x_m - d_m
