"""The wind as air data and an inertial unit give it, and the speed relative to an air mass.

The air data give the true airspeed and its direction in the body (angles of attack and
sideslip), the attitude turns it into runway axes, and the inertial unit gives the ground
velocity: their difference is the wind at the aircraft, gusts included (runway axes: along
towards the runway end, across to the right; m/s). Against the mean wind, the speed relative
to the mean air mass is what the energy of METHOD.md counts in gusty air.
"""

from __future__ import annotations

import math
from typing import Any

from dynamics.model import State


def body_to_runway(st: State, u: float, v: float, w: float) -> tuple[float, float, float]:
    """A body-axis vector (forward, right, down) in runway axes (along, across to the right,
    up), by the attitude relative to the runway."""
    cth, sth = math.cos(st.theta_rad), math.sin(st.theta_rad)
    cph, sph = math.cos(st.phi_rad), math.sin(st.phi_rad)
    cps, sps = math.cos(st.psi_err_rad), math.sin(st.psi_err_rad)
    x = cth * cps * u + (sph * sth * cps - cph * sps) * v + (cph * sth * cps + sph * sps) * w
    y = cth * sps * u + (sph * sth * sps + cph * cps) * v + (cph * sth * sps - sph * cps) * w
    down = -sth * u + sph * cth * v + cph * cth * w
    return x, y, -down


def air_data_wind_mps(st: State) -> tuple[float, float]:
    """The wind at the aircraft (along the runway, across to the right), m/s: ground velocity
    minus air velocity, both in runway axes."""
    v = st.tas_mps
    ca, sa = math.cos(st.alpha_rad), math.sin(st.alpha_rad)
    cb, sb = math.cos(st.beta_rad), math.sin(st.beta_rad)
    x, y, _ = body_to_runway(st, v * ca * cb, v * sb, v * sa * cb)  # the air velocity
    return st.gs_mps - x, st.vy_mps - y


def specific_force_runway_g(st: State) -> tuple[float, float, float]:
    """The specific force at the CG (gravity not in it) in runway axes (along, across, up), g."""
    return body_to_runway(st, *st.f_body_g)


def mean_air_speed_mps(
    gs_mps: float, vy_mps: float, climb_mps: float, wind_along_mps: float, wind_across_mps: float
) -> float:
    """The speed relative to an air mass moving at the given wind (runway axes), m/s."""
    a, c = gs_mps - wind_along_mps, vy_mps - wind_across_mps
    return math.sqrt(a * a + c * c + climb_mps * climb_mps)


TRACK_MIN_MPS = 1.0
"""Below this speed along the track the track's frame is not defined, m/s."""


def track_frame(
    gs_mps: Any, vy_mps: Any, climb_mps: Any, wind_along_mps: Any, wind_across_mps: Any
) -> tuple[Any, Any, Any]:
    """The motion in the track's frame of an air mass moving at the given wind (runway axes;
    floats or numpy arrays): the speed along the track and up, m/s; the gain n_x |V| / V_track
    that turns the specific force into the energy rate per metre of track; the speed across
    the track, m/s (its energy is a constant offset). Below TRACK_MIN_MPS along the track the
    frame is not defined: the gain is 1 there and the caller keeps the true airspeed."""
    along = gs_mps - wind_along_mps
    across = vy_mps - wind_across_mps
    track2 = along * along + climb_mps * climb_mps
    v_track = track2**0.5
    slow = v_track <= TRACK_MIN_MPS
    gain = (track2 + across * across) ** 0.5 / (v_track + slow) * (1 - slow) + slow
    return v_track, gain, across


def nx_along_mean_air(
    nx: float,
    f_g: tuple[float, float, float],
    air_mps: tuple[float, float, float],
    mean_air_mps: tuple[float, float, float],
) -> float:
    """n_x (measured along the air velocity, gusts in it) moved onto the velocity relative to
    the mean air: the specific force f's component along the latter plus what the measurement
    adds to f's component along the former (its errors; runway axes). Where the air velocity
    is TRACK_MIN_MPS or less (a gust as fast as the aircraft) it has no direction to take a
    measurement along: f's component along the mean-air velocity; where the mean-air velocity
    is that slow, n_x as measured."""
    m = math.sqrt(sum(x * x for x in mean_air_mps))
    if m <= TRACK_MIN_MPS:
        return nx
    dot = lambda d: f_g[0] * d[0] + f_g[1] * d[1] + f_g[2] * d[2]  # noqa: E731
    along_mean = dot(mean_air_mps) / m
    a = math.sqrt(sum(x * x for x in air_mps))
    return along_mean + (nx - dot(air_mps) / a if a > TRACK_MIN_MPS else 0.0)
