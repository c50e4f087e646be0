"""The inertial unit on a run's path (dynamics/inertial.py): the ideal grade is the truth bit
for bit, the unit reads the recorded body force and rotation, its seed is the run's, the old
accelerometer keys are refused by name, the live session streams what the batch measures."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import sensors.quaternion as quat
from dynamics.inertial import (
    MEASURED_COLUMNS,
    TRUTH_COLUMNS,
    InertialUnit,
    attitude_quaternions,
    measure_series,
    nx_along_air,
)
from dynamics.scenario_input import ScenarioError, derive, load_scenario, scenario_from_dict
from sensors import AttitudeIntegrator
from services.session import LiveRun
from services.takeoff_run import assess, call_error_m, prepare, rejudge, run_scenario

ROOT = Path(__file__).resolve().parents[1]
T1 = ROOT / "scenarios" / "table1_090t_comfortable.toml"


@pytest.fixture(scope="module")
def flown() -> tuple:
    sim = prepare(load_scenario(T1))
    sim.run()
    return sim.sc, assess(sim)


def test_ideal_unit_is_the_truth_bit_for_bit(flown: tuple) -> None:
    """With the ideal grade the monitor reads the recorded truth itself."""
    _, r = flown
    for truth, meas in zip(TRUTH_COLUMNS, MEASURED_COLUMNS, strict=True):
        assert np.array_equal(r.series[truth], r.series[meas]), meas


def test_n_x_from_the_body_force_and_air_angles_is_the_model_s(flown: tuple) -> None:
    """The recorded body force along the air velocity from the recorded angles of attack and
    sideslip is the model's n_x (where the air velocity has a direction)."""
    _, r = flown
    s = r.series
    d = math.pi / 180.0
    f = np.stack([s["f_x_g"], s["f_y_g"], s["f_z_g"]], axis=-1)
    nx = nx_along_air(f, s["alpha_deg"] * d, s["beta_deg"] * d, s["tas_mps"])
    moving = s["tas_mps"] > 1.0
    assert moving.sum() > 500
    assert np.max(np.abs(nx[moving] - s["nx"][moving])) < 1e-12


def test_true_rates_integrate_back_to_the_recorded_attitude(flown: tuple) -> None:
    """The gyros' input, the rotation between recorded attitudes over the interval, integrated
    as the unit's attitude integrates it, gives back the recorded attitudes (to rounding)."""
    sc, r = flown
    q = attitude_quaternions(r.series)
    dt = sc.sim.dt_s * sc.sim.record_every
    prev = np.concatenate([q[:1], q[:-1]])
    w = quat.to_rotation_vector(quat.multiply(quat.conjugate(prev), q)) / dt
    assert np.max(np.abs(w[:, 1])) > math.radians(2.0)  # the rotation is in it
    got = AttitudeIntegrator(q[0], dt).step(w)
    err = quat.rotation_angle(quat.multiply(quat.conjugate(got), q))
    assert np.max(err) < 1e-12


def test_the_unit_is_drawn_from_the_run_s_seed_and_does_not_fly(flown: tuple) -> None:
    """A run flown with an MS9010 from seed 3 is the ideal flight measured by that unit and
    judged again, to the last digit; its flight is the ideal one."""
    sc, r = flown
    unit_sc = derive(sc, {"prediction.sensor": "ms9010", "sim.seed": 3})
    direct = run_scenario(unit_sc)
    assert np.array_equal(direct.series["x_m"], r.series["x_m"])
    again = rejudge(r, r.config, measure_series(unit_sc, r.series))
    assert direct.prediction.x_tvv_m == again.x_tvv_m
    assert direct.summary["tvv_error_m"] == pytest.approx(
        call_error_m(again.x_tvv_m, r.truth, r.constants.runway_length_m), abs=5e-4
    )
    other = measure_series(derive(unit_sc, {"sim.seed": 4}), r.series)
    assert not np.array_equal(other.nx, direct.series["nx_measured"])


def test_power_up_compensation_takes_the_zero_off_at_rest(flown: tuple) -> None:
    """At rest before the roll a compensated MS9010 reads n_x within a few tenths of a mg of
    the truth; without the compensation its power-up zero (1 mg sigma by grade) and the
    mounting's tilt stay in it: over ten units the compensation cuts the error at rest."""
    sc, r = flown
    rest = slice(0, 5)
    with_c, without = [], []
    for seed in range(10):
        for comp, out in ((True, with_c), (False, without)):
            u = derive(
                sc,
                {
                    "prediction.sensor": "ms9010",
                    "sim.seed": seed,
                    "prediction.power_up_compensation": comp,
                },
            )
            m = InertialUnit(u).measure({k: v[:20] for k, v in r.series.items()})
            out.append(float(np.mean(m.nx[rest] - r.series["nx"][rest])) * 1e3)
    rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))  # noqa: E731
    assert rms(with_c) < 0.5, with_c
    assert rms(without) > 3.0 * rms(with_c), (without, with_c)


def test_the_unit_s_temperature_is_the_outside_air_s_unless_given() -> None:
    """Unset, the unit powers up at the outside air's temperature (2500 m at ISA+15: 13.75
    degC); given, at its own; the temperature changes at the given rate from power-up on."""
    sc = load_scenario(ROOT / "scenarios" / "heldout" / "hot2500_090t_comfortable.toml")
    assert sc.unit_power_up_c == pytest.approx(15.0 - 6.5 * 2.5 + 15.0, abs=0.05)
    warm = derive(
        sc,
        {
            "prediction.sensor_temperature_c": 30.0,
            "prediction.sensor_temperature_rate_c_per_min": 6.0,
            "prediction.standing_s": 30.0,
        },
    )
    u = InertialUnit(warm)
    assert u.temperature_c(np.array([-30.0, 0.0, 60.0])) == pytest.approx([30.0, 33.0, 39.0])


@pytest.mark.parametrize(
    ("changes", "needle"),
    [
        ({"prediction": {"sensor": "mems"}}, r"prediction.sensor: 'mems' .*ms9010"),
        (
            {"prediction": {"sensor_bias_mg": 1.0}},
            r"prediction.sensor_bias_mg: .*prediction.sensor",
        ),
        (
            {"prediction": {"sensor_noise_mg": 2.0}},
            r"prediction.sensor_noise_mg: .*prediction.sensor",
        ),
        (
            {"prediction": {"sensor_dist": "uniform"}},
            r"prediction.sensor_dist: .*prediction.sensor",
        ),
        ({"prediction": {"sensor": "mpu6050"}}, r"prediction.sensor: .*'ms9010'"),
        ({"prediction": {"standing_s": 0.0}}, r"prediction.standing_s: .*allowed: 1.0 to 1800.0"),
        (
            {"prediction": {"sensor_temperature_c": 90.0}},
            r"prediction.sensor_temperature_c: .*allowed: -60.0 to 70.0",
        ),
    ],
)
def test_bad_or_old_sensor_settings_are_refused_by_field(changes: dict, needle: str) -> None:
    """Every bad or retired sensor setting names its field and what is allowed or replaces it."""
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(changes)
    assert any(re.search(needle, p) for p in e.value.problems), e.value.problems


def test_the_live_session_streams_what_the_batch_measures() -> None:
    """A live run with an MS9010 fed in the session's slices ends with the same measurements
    and call as the headless run of the same scenario."""
    sc = derive(load_scenario(T1), {"prediction.sensor": "ms9010", "sim.seed": 11})
    live = LiveRun(sc)
    while live.advance(7):
        pass
    assert live.result is not None and live.error is None
    batch = run_scenario(sc)
    assert np.array_equal(live.result.series["nx_measured"], batch.series["nx_measured"])
    for k in MEASURED_COLUMNS[1:]:
        assert np.max(np.abs(live.result.series[k] - batch.series[k])) < 1e-12
    assert live.result.summary["x_tvv_m"] == batch.summary["x_tvv_m"]


@pytest.mark.parametrize(("grade", "bound_mg"), [("hg9900", 0.5), ("ms9010", 4.0)])
def test_measured_force_in_runway_axes_follows_the_truth(
    flown: tuple, grade: str, bound_mg: float
) -> None:
    """The unit's specific force in runway axes, through its own gyros' attitude, stays within
    a few tenths of a mg (navigation grade) or a few mg (MS9010) of the recorded truth over
    the whole run: the rotation, the levelling and the frames (a sign or an order wrong
    reads some 100 mg; the calm-air figures cannot see it, the mean-air projection cancels it)."""
    sc, r = flown
    m = measure_series(derive(sc, {"prediction.sensor": grade, "sim.seed": 5}), r.series)
    for k, v in zip(MEASURED_COLUMNS[1:], (m.f_along_g, m.f_across_g, m.f_up_g), strict=True):
        truth = k.replace("_measured", "")
        assert np.max(np.abs(v - r.series[truth])) * 1e3 < bound_mg, k


def test_a_unit_warming_out_of_its_range_is_refused_by_field() -> None:
    """A rate that takes the unit out of its calibrated -60 to +70 degC within the standing
    time and the longest run is refused, naming the field and the rate allowed there."""
    with pytest.raises(ScenarioError) as e:
        derive(
            load_scenario(T1),
            {"prediction.sensor": "ms9010", "prediction.sensor_temperature_rate_c_per_min": 20.0},
        )
    (msg,) = e.value.problems
    assert msg.startswith("prediction.sensor_temperature_rate_c_per_min:")
    assert "95.0 degC" in msg and "allowed here: -18.75 to 13.75" in msg
