"""The accelerate-stop prediction and the GO / NO-GO advisory (beyond the paper, after TOPMS).

Stop prediction, if the crew rejected now: X_stop = X + Vg t_r + Vg^2 / (2 a_b), with t_r the
CS 25.109 allowance of 2 s (recognition and the configuration change) and a_b the mean
braking deceleration the model reached on this surface in the data card's stop runs.

Decision logic, per sample once the monitor is judging (speeds compared as true airspeeds):
- below V1:
  - GO         when L_res >= 0: the energy for the obstacle comes before it (at the present,
               corrected rate);
  - NO-GO      when L_res < 0 (n_x <= eps gives L_res = -inf, so a decelerating aircraft is
               always NO-GO); `stop_margin_m` = ASDA end - X_stop says whether a stop still fits;
- at or above V1 the crew is committed: GO, with the flag ENERGY SHORT when L_res < 0.
Codes in the time series: 0 not judging, 1 GO, 2 NO-GO, 3 GO (committed), 4 GO (committed,
energy short).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]

STOP_ALLOWANCE_S = 2.0
"""CS 25.109 time allowance at the speed of the reject, s."""

NOT_JUDGING, GO, NO_GO, GO_COMMITTED, GO_ENERGY_SHORT = 0, 1, 2, 3, 4
ADVISORY_TEXT = {
    NOT_JUDGING: "-",
    GO: "GO",
    NO_GO: "NO-GO",
    GO_COMMITTED: "GO (past V1)",
    GO_ENERGY_SHORT: "GO (past V1) - ENERGY SHORT",
}


def stop_point_m(x_m: Arr, vg_mps: Arr, braking_decel_mps2: float) -> Arr:
    """Where the aircraft would stop if rejected now (ground coordinate), m."""
    v = np.maximum(vg_mps, 0.0)
    return x_m + v * STOP_ALLOWANCE_S + v * v / (2.0 * max(braking_decel_mps2, 0.1))  # type: ignore[no-any-return]


def advisory_codes(active: Arr, v_tas_mps: Arr, v1_tas_mps: float, l_res_m: Arr) -> Arr:
    """The advisory code per sample (see the module text)."""
    ok = np.nan_to_num(l_res_m, nan=-np.inf) >= 0.0
    before_v1 = v_tas_mps < v1_tas_mps
    code = np.where(before_v1, np.where(ok, GO, NO_GO), np.where(ok, GO_COMMITTED, GO_ENERGY_SHORT))
    return np.where(active > 0.5, code, NOT_JUDGING).astype(float)  # type: ignore[no-any-return]
