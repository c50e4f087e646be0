"""The accelerate-stop prediction and the GO / NO-GO advisory (beyond the paper, after TOPMS).

Stop prediction, if the crew rejected now: X_stop = X + Vg t_r + Vg^2 / (2 a_b), with t_r the
CS 25.109 allowance of 2 s (recognition and the configuration change) and a_b the mean
braking deceleration the model reached on this surface in the data card's stop runs.

Decision logic, per sample once the monitor is judging and the airspeed is valid (from
AIR_DATA_VALID_MPS, predictors.monitor: at a standstill in gusts or a tailwind the air data
read the wind, not the aircraft's speed; speeds compared as true airspeeds):
- below V1:
  - GO         when L_res >= 0: the energy for the obstacle comes before it (at the present,
               corrected rate);
  - NO-GO      when L_res < 0 (n_x <= eps gives L_res = -inf, so a decelerating aircraft is
               always NO-GO); `stop_margin_m` = ASDA end - X_stop says whether a stop still fits;
- NO-GO also when the measured n_x has stayed more than DEFICIT_FRACTION below the n_x the
  data card's all-engine run showed at the same speed (lag-compensated) for
  DEFICIT_PERSISTENCE_S: the takeoff data do not fit the aircraft (the accident the
  monitors exist for: speeds and thrust computed for a lighter aircraft);
- once the airspeed has reached V1 the crew is committed: GO, with the flag ENERGY SHORT when
  L_res < 0, for the rest of the run (a gust that drops the airspeed below V1 again does not
  reopen the decision: in moderate gusts it did, and gave NO-GO 200 m past V1).
Codes in the time series: 0 not judging, 1 GO, 2 NO-GO, 3 GO (committed), 4 GO (committed,
energy short), 5 NO-GO (acceleration below the card).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dynamics.takeoff_data import STOP_ALLOWANCE_S
from dynamics.units import G0_MPS2

Arr = NDArray[np.float64]

NOT_JUDGING, GO, NO_GO, GO_COMMITTED, GO_ENERGY_SHORT, NO_GO_DEFICIT = 0, 1, 2, 3, 4, 5
ADVISORY_TEXT = {
    NOT_JUDGING: "-",
    GO: "GO",
    NO_GO: "NO-GO",
    GO_COMMITTED: "GO (past V1)",
    GO_ENERGY_SHORT: "GO (past V1) - ENERGY SHORT",
    NO_GO_DEFICIT: "NO-GO (acceleration below the card)",
}

DEFICIT_FRACTION = 0.06
"""Measured n_x this far below the card's (a fraction of it) means the takeoff data do not
fit the aircraft (wrong mass, thrust, configuration): 10 t too light at 100 t is ~10 %;
a 1 % thrust error ~2.5 %; a 2 mg accelerometer bias ~1 %."""
DEFICIT_PERSISTENCE_S = 1.0
"""The deficit must hold this long, s."""


class DeficitDetector:
    """Acceleration below the data card's, held for a while: the takeoff data are wrong."""

    def __init__(self, profile: tuple[tuple[float, float], ...]) -> None:
        self.v = np.array([p[0] for p in profile], dtype=float)
        self.n = np.array([p[1] for p in profile], dtype=float)
        self._since: float | None = None
        self.t_flag_s: float | None = None

    def update(
        self, t_s: float, v_tas_mps: float, nx_f: float, lag_s: float, judging: bool
    ) -> bool:
        """Feed one sample; True once the deficit has held for DEFICIT_PERSISTENCE_S."""
        if self.t_flag_s is not None:
            return True
        if not judging or len(self.v) < 2:
            self._since = None
            return False
        v_lag = max(v_tas_mps - lag_s * G0_MPS2 * max(nx_f, 0.0), 0.0)
        if not self.v[0] <= v_lag <= self.v[-1]:
            return False
        expected = float(np.interp(v_lag, self.v, self.n))
        if expected > 0.0 and (expected - nx_f) / expected > DEFICIT_FRACTION:
            if self._since is None:
                self._since = t_s
            if t_s - self._since >= DEFICIT_PERSISTENCE_S:
                self.t_flag_s = t_s
                return True
        else:
            self._since = None
        return False


def stop_point_m(x_m: Arr, vg_mps: Arr, braking_decel_mps2: float) -> Arr:
    """Where the aircraft would stop if rejected now (ground coordinate), m."""
    v = np.maximum(vg_mps, 0.0)
    return x_m + v * STOP_ALLOWANCE_S + v * v / (2.0 * max(braking_decel_mps2, 0.1))


def past_v1(v_indicated_mps: Arr, v1_tas_mps: float, already: bool = False) -> NDArray[np.bool_]:
    """Per sample, whether the airspeed has reached V1 at or before it (true airspeeds, m/s):
    the decision is the crew's, on the indicator, and once made it stays made, whatever a
    gust does to the airspeed afterwards. `already`: V1 was reached in an earlier slice."""
    return np.logical_or.accumulate(np.asarray(v_indicated_mps) >= v1_tas_mps) | already


def advisory_codes(
    active: Arr, before_v1: NDArray[np.bool_], l_res_m: Arr, deficit: Arr | None = None
) -> Arr:
    """The advisory code per sample (see the module text); before_v1: not yet past V1."""
    ok = np.nan_to_num(l_res_m, nan=-np.inf) >= 0.0
    code = np.where(before_v1, np.where(ok, GO, NO_GO), np.where(ok, GO_COMMITTED, GO_ENERGY_SHORT))
    if deficit is not None:
        code = np.where(before_v1 & (deficit > 0.5), NO_GO_DEFICIT, code)
    return np.where(active > 0.5, code, NOT_JUDGING).astype(float)
