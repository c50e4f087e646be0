"""The truth a prediction is judged against, from the same simulated takeoff (METHOD.md 4)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.energy_height import energy_height_m

Arr = NDArray[np.float64]


@dataclass(frozen=True)
class Truth:
    """The true points of one run, ground coordinates from brake release, m."""

    x_energy_m: float | None  # first X where h + V^2/2g reaches E_req (None: never)
    x_dp_true_m: float | None  # X_E - L_obs
    x_v1_m: float | None  # where the CAS reached V1
    x_vr_m: float | None
    x_thrust_set_m: float
    possible_from_start: bool  # X_dp_true lies before the thrust-set point: not scored
    reason: str


def energy_point_m(x_m: Arr, h_m: Arr, v_tas_mps: Arr, e_req_m: float) -> float | None:
    """First X where E = h + V^2/(2g) reaches e_req (linear between samples), or None."""
    e = energy_height_m(h_m, v_tas_mps)
    idx = np.nonzero(e >= e_req_m)[0]
    if len(idx) == 0:
        return None
    i = int(idx[0])
    if i == 0:
        return float(x_m[0])
    f = (e_req_m - e[i - 1]) / (e[i] - e[i - 1])
    return float(x_m[i - 1] + f * (x_m[i] - x_m[i - 1]))


def truth_from_run(
    summary: dict[str, Any],
    l_obs_m: float,
    x_active_m: float = 0.0,
    runway_length_m: float = math.inf,
    energy_key: str = "x_energy_m",
) -> Truth:
    """The truth of a finished run, from its summary (events are interpolated there).

    x_active_m is where the monitor starts judging (thrust set, brakes released): a true
    decision point before it is "possible from the start" and is not scored. energy_key names
    the energy point: "x_energy_m", relative to the mean air mass (the scored truth), or
    "x_energy_tas_m", with the true airspeed (gusts in it).
    """
    ev = {e["name"]: e for e in summary["events"]}
    x_ts = x_active_m if "thrust_set" in ev else 0.0
    xe = summary.get(energy_key)
    if xe is None:
        reason = f"energy never reached ({summary.get('outcome')})"
        return Truth(None, None, summary.get("x_v1_m"), summary.get("x_vr_m"), x_ts, False, reason)
    xdp = xe - l_obs_m
    pfs = xdp < x_ts
    beyond = xdp > runway_length_m
    reason = (
        "possible from the start: not scored"
        if pfs
        else "not possible: the energy comes after the obstacle (decision point past the runway end)"
        if beyond
        else "scored"
    )
    return Truth(xe, xdp, summary.get("x_v1_m"), summary.get("x_vr_m"), x_ts, pfs, reason)


def rms(x: Arr) -> float | None:
    """Root mean square of the finite values, or None if there are none."""
    v = x[np.isfinite(x)]
    return float(math.sqrt(float(np.mean(v * v)))) if len(v) else None
