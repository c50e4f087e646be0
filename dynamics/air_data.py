"""The wind as air data and an inertial unit give it, and the speed relative to an air mass.

The air data give the true airspeed and its direction in the body (angles of attack and
sideslip), the attitude turns it into runway axes, and the inertial unit gives the ground
velocity: their difference is the wind at the aircraft, gusts included (runway axes: along
towards the runway end, across to the right; m/s). Against the mean wind, the speed relative
to the mean air mass is what the energy of METHOD.md counts in gusty air.
"""

from __future__ import annotations

import math

from dynamics.model import State


def air_data_wind_mps(st: State) -> tuple[float, float]:
    """The wind at the aircraft (along the runway, across to the right), m/s: ground velocity
    minus air velocity, both in runway axes."""
    v = st.tas_mps
    ca, sa = math.cos(st.alpha_rad), math.sin(st.alpha_rad)
    cb, sb = math.cos(st.beta_rad), math.sin(st.beta_rad)
    u, vv, w = v * ca * cb, v * sb, v * sa * cb  # air velocity, body axes
    cth, sth = math.cos(st.theta_rad), math.sin(st.theta_rad)
    cph, sph = math.cos(st.phi_rad), math.sin(st.phi_rad)
    cps, sps = math.cos(st.psi_err_rad), math.sin(st.psi_err_rad)
    x = cth * cps * u + (sph * sth * cps - cph * sps) * vv + (cph * sth * cps + sph * sps) * w
    y = cth * sps * u + (sph * sth * sps + cph * cps) * vv + (cph * sth * sps - sph * cps) * w
    return st.gs_mps - x, st.vy_mps - y


def mean_air_speed_mps(
    gs_mps: float, vy_mps: float, climb_mps: float, wind_along_mps: float, wind_across_mps: float
) -> float:
    """The speed relative to an air mass moving at the given wind (runway axes), m/s."""
    a, c = gs_mps - wind_along_mps, vy_mps - wind_across_mps
    return math.sqrt(a * a + c * c + climb_mps * climb_mps)
