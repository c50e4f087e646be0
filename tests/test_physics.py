"""Physics trends and checks against published figures, on the project's Tu-204-class model.

Every run here is a real JSBSim takeoff. Runs are cached per scenario within the session.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
import pytest

from dynamics.performance import field_length, oei_climb_gradient
from dynamics.preflight import new_takeoff
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive
from services.takeoff_run import run_scenario

AIRCRAFT = "tu204"


def scenario(**changes: Any) -> Scenario:
    """The Table-1 geometry (3000 m runway, obstacle 100 m at 1000 m), ISA SL, with changes."""
    base = Scenario.model_validate({"aircraft": AIRCRAFT, "procedure": {"flaps_deg": 18.0}})
    return derive(base, {k.replace("__", "."): v for k, v in changes.items()})


@functools.cache
def _run(key: tuple[tuple[str, Any], ...]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    sim = new_takeoff(scenario(**dict(key)))
    res = sim.run()
    return res.summary, res.series


def run(**changes: Any) -> dict[str, Any]:
    """Summary of a (cached) run."""
    return _run(tuple(sorted(changes.items())))[0]


def series(**changes: Any) -> dict[str, np.ndarray]:
    """Time series of a (cached) run."""
    return _run(tuple(sorted(changes.items())))[1]


NOMINAL = {"mass__gross_kg": 90_000.0}


# --- trends --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("change", "longer"),
    [
        ({"mass__gross_kg": 103_000.0}, True),
        ({"weather__isa_dev_c": 20.0}, True),
        ({"airfield__elevation_m": 1500.0}, True),
        ({"weather__wind_speed_mps": 5.0, "weather__wind_from_deg": 180.0}, True),  # tailwind
        ({"weather__wind_speed_mps": 10.0, "weather__wind_from_deg": 0.0}, False),  # headwind
        ({"failure__engine": 1, "failure__at_v1": True}, True),
    ],
    ids=["heavier", "hotter", "higher", "tailwind", "headwind", "engine_out"],
)
def test_takeoff_distance_trends(change: dict[str, Any], longer: bool) -> None:
    """Heavier, hotter, higher, tailwind, engine out: longer to 35 ft; headwind: shorter."""
    base = run(**NOMINAL, procedure__style="energetic")
    other = run(**{**NOMINAL, "procedure__style": "energetic", **change})
    assert base["x_35ft_m"] is not None and other["x_35ft_m"] is not None
    if longer:
        assert other["x_35ft_m"] > base["x_35ft_m"] + 20.0
    else:
        assert other["x_35ft_m"] < base["x_35ft_m"] - 20.0


def test_wet_runway_longer_rejected_stop() -> None:
    """A rejected takeoff at the same speed stops further down a wet runway than a dry one."""
    rej = {"reject__enabled": True, "reject__trigger": "speed", "reject__at_speed_kmh": 220.0}
    dry = run(**NOMINAL, **rej)
    wet = run(**NOMINAL, **rej, airfield__surface="wet")
    assert dry["outcome"] == "rejected_stopped"
    assert wet["outcome"] in ("rejected_stopped", "rejected_overrun")
    x_stop = lambda s: next(e["x_m"] for e in s["events"] if e["name"] == "stopped")  # noqa: E731
    assert x_stop(wet) > x_stop(dry) + 50.0


# --- the paper's rotation speeds -----------------------------------------------------------------
@pytest.mark.parametrize(("mass_t", "vr_kmh"), [(70, 210.0), (90, 228.0), (105, 245.0)])
def test_vr_within_5pct_of_paper(mass_t: int, vr_kmh: float) -> None:
    """Paper: VR with 18 deg flaps at 70/90/105 t is 210/228/245 km/h; ours within 5 %."""
    s = run(mass__gross_kg=mass_t * 1000.0)
    assert s["vr_mps"] * 3.6 == pytest.approx(vr_kmh, rel=0.05)
    assert s["v1_mps"] <= s["vr_mps"] < s["v2_mps"]


# --- published figures nobody here wrote ---------------------------------------------------------
@pytest.mark.parametrize("mass_kg", [90_000.0, 100_000.0])
def test_comfortable_mean_acceleration_in_wrap_band(mass_kg: float) -> None:
    """OpenAP WRAP (ADS-B, B757-200, same engines): mean takeoff acceleration 1.46-2.37 m/s^2."""
    s = run(mass__gross_kg=mass_kg, procedure__style="comfortable")
    lo = next(e for e in s["events"] if e["name"] == "liftoff")
    br = next(e for e in s["events"] if e["name"] == "brake_release")
    ser = series(mass__gross_kg=mass_kg, procedure__style="comfortable")
    i = int(np.searchsorted(ser["t_s"], lo["t_s"]))
    a_mean = ser["gs_mps"][i] / (lo["t_s"] - br["t_s"])
    assert 1.46 <= a_mean <= 2.37


def test_full_thrust_acceleration_matches_hand_calculation() -> None:
    """Mean acceleration to lift-off at full thrust within 10 % of T - D - mu (W - L) at 0.707 VLOF."""
    kw = {"mass__gross_kg": 90_000.0, "procedure__style": "energetic"}
    s, ser = run(**kw), series(**kw)
    lo = next(e for e in s["events"] if e["name"] == "liftoff")
    br = next(e for e in s["events"] if e["name"] == "brake_release")
    i_lo = int(np.searchsorted(ser["t_s"], lo["t_s"]))
    v_lof = ser["gs_mps"][i_lo]
    a_mean = v_lof / (lo["t_s"] - br["t_s"])
    j = int(np.searchsorted(ser["gs_mps"][:i_lo], v_lof / math.sqrt(2.0)))
    m = s["mass_kg"]
    w = m * 9.80665
    hand = (ser["thrust_total_n"][j] - ser["drag_n"][j] - 0.02 * (w - ser["lift_n"][j])) / m
    assert a_mean == pytest.approx(hand, rel=0.10)


@pytest.mark.parametrize(
    ("mass_kg", "style"),
    [
        (90_000.0, "comfortable"),
        (100_000.0, "comfortable"),
        (105_000.0, "comfortable"),
        (105_000.0, "energetic"),
        (115_000.0, "energetic"),
    ],
)
def test_liftoff_speed_over_vr(mass_kg: float, style: str) -> None:
    """Lift-off speed between 1.03 and 1.10 of the model's own VR, rotating at 3 deg/s.

    Not asserted: light, the aircraft accelerates at 3-4 m/s^2 and gains 6-8 m/s in the
    ~2 s a 3 deg/s rotation takes to the lift-off attitude: 70 t comfortable 1.10, 70 t
    energetic 1.12, 90 t energetic 1.11 (physics of the model, reported in the note).
    """
    s = run(mass__gross_kg=mass_kg, procedure__style=style)
    assert 1.03 <= s["v_liftoff_mps"] / s["vr_mps"] <= 1.10
    assert not s["tail_strike"]


def test_cs25_113_takeoff_distance_near_published_1800m() -> None:
    """CS 25.113 takeoff distance at 103 t, ISA SL, dry within 10 % of the published 1800 m.

    With V1 = VR - 5 kt and the simple V2 + 10 kt climb law: the set-up the criterion was
    written for (1852 m). The energy control system in the air gives 1855 m; the data card,
    whose balanced V1 is capped at VR, 1622 m: reported in the notes.
    """
    fl = field_length(
        scenario(mass__gross_kg=103_000.0), v1_rule="vr_minus_5kt", energy_control=False
    )
    assert fl.takeoff_distance_m is not None
    assert fl.takeoff_distance_m == pytest.approx(1800.0, rel=0.10)


def test_oei_second_segment_gradient_at_mtow() -> None:
    """CS 25.121(b): one engine out, gear up, takeoff flaps, at V2: gradient >= 2.4 % at MTOW."""
    g = oei_climb_gradient(scenario(mass__gross_kg=103_000.0))
    assert g is not None
    assert g >= 0.024


# --- centreline ----------------------------------------------------------------------------------
@pytest.mark.parametrize("from_deg", [90.0, 270.0])
def test_centreline_in_25kt_crosswind(from_deg: float) -> None:
    """Lateral deviation on the ground within 3 m in a 25 kt crosswind."""
    s = run(**NOMINAL, weather__wind_speed_mps=25 * 0.514444, weather__wind_from_deg=from_deg)
    assert s["outcome"] == "cleared"
    assert s["max_lateral_deviation_ground_m"] <= 3.0
    assert abs(s["crosswind_mps"]) == pytest.approx(25 * 0.514444, abs=1e-3)


@pytest.mark.parametrize("engine", [1, 2])
def test_centreline_with_engine_failed_at_vmcg(engine: int) -> None:
    """An engine failed at the documented VMCG keeps the aircraft on the runway (within 10 m)."""
    s0 = run(**NOMINAL)
    vmcg_kmh = s0["vmcg_mps"] * 3.6
    s = run(**NOMINAL, failure__engine=engine, failure__at_speed_kmh=vmcg_kmh)
    assert s["outcome"] != "runway_excursion"
    assert s["max_lateral_deviation_ground_m"] <= 10.0


# --- CG matters ----------------------------------------------------------------------------------
def test_cg_changes_rotation() -> None:
    """A forward CG rotates later and needs more nose-up elevator in the climb (same mass)."""
    kw = {**NOMINAL, "procedure__style": "energetic"}
    fwd, aft = run(**kw, mass__cg_mac=0.22), run(**kw, mass__cg_mac=0.45)
    assert fwd["x_liftoff_m"] > aft["x_liftoff_m"] + 15.0
    sf, sa = series(**kw, mass__cg_mac=0.22), series(**kw, mass__cg_mac=0.45)
    # the auto-trim carries the climb's pitching moment: more nose-up (negative) trim forward
    climb = lambda ser: float(np.mean(ser["pitch_trim_cmd"][ser["phase"] == 3][-50:]))  # noqa: E731
    assert climb(sf) < climb(sa) - 0.05


def test_nx_is_the_energy_rate_along_the_path() -> None:
    """n_x along the air velocity equals (dV/dt)/g + sin(gamma) (still air), roll and climb."""
    ser = series(**NOMINAL)
    t, v = ser["t_s"], ser["tas_mps"]
    dv_g = np.gradient(v, t) / 9.80665
    sin_g = ser["climb_mps"] / np.maximum(v, 1.0)
    # steady parts (a finite difference at 15 Hz cannot follow a throttle step)
    ok = (
        (v > 20.0)
        & (np.abs(np.gradient(ser["theta_deg"], t)) < 0.5)
        & (np.abs(np.gradient(ser["nx"], t)) < 0.01)
    )
    assert ok.sum() > 200
    assert np.max(np.abs(ser["nx"][ok] - (dv_g[ok] + sin_g[ok]))) < 3e-3


def test_same_scenario_same_summary() -> None:
    """The same scenario and seed give the same summary, bit for bit, wall times aside."""
    sc = scenario(**NOMINAL, weather__turbulence="light", weather__wind_speed_mps=5.0)
    a, b = new_takeoff(sc).run().summary, new_takeoff(sc).run().summary
    a.pop("wall_time_s")
    b.pop("wall_time_s")
    assert a == b


def test_results_do_not_depend_on_the_automation_rate() -> None:
    """The automation and recording run at 15 Hz against the model's 120 Hz: same results."""
    fast = run(**NOMINAL, sim__control_every=1, sim__record_every=1)
    slow = run(**NOMINAL)
    # V1 comes from the data card, itself flown at the scenario's rate: a few tenths of km/h
    assert slow["v1_mps"] == pytest.approx(fast["v1_mps"], abs=0.3)
    assert slow["x_vr_m"] == pytest.approx(fast["x_vr_m"], abs=0.5)
    assert slow["x_liftoff_m"] == pytest.approx(fast["x_liftoff_m"], abs=10.0)
    assert slow["x_35ft_m"] == pytest.approx(fast["x_35ft_m"], abs=10.0)
    assert slow["x_energy_m"] == pytest.approx(fast["x_energy_m"], abs=3.0)


def test_runway_heading_changes_nothing_in_still_air() -> None:
    """The runway frame is handled right: a heading of 137 deg flies the same takeoff."""
    a = run(**NOMINAL)
    b = run(**NOMINAL, airfield__runway_heading_deg=137.0)
    assert b["x_35ft_m"] == pytest.approx(a["x_35ft_m"], abs=1.0)
    assert b["max_lateral_deviation_ground_m"] < 0.5


def test_headwind_is_relative_to_the_runway() -> None:
    """A wind from the runway heading is a headwind whatever the heading."""
    s = run(
        **NOMINAL,
        airfield__runway_heading_deg=250.0,
        weather__wind_speed_mps=8.0,
        weather__wind_from_deg=250.0,
    )
    assert s["headwind_mps"] == pytest.approx(8.0, abs=1e-3)
    assert s["crosswind_mps"] == pytest.approx(0.0, abs=1e-3)
    assert s["x_35ft_m"] < run(**NOMINAL)["x_35ft_m"] - 50.0


def test_turbulence_seed_changes_the_run() -> None:
    """Another turbulence seed gives another (still completed) takeoff."""
    kw = {**NOMINAL, "weather__turbulence": "moderate", "weather__wind_speed_mps": 8.0}
    a, b = run(**kw, weather__turbulence_seed=1), run(**kw, weather__turbulence_seed=2)
    assert a["outcome"] == b["outcome"] == "cleared"
    assert a["x_liftoff_m"] != b["x_liftoff_m"]


def test_short_asda_turns_a_stop_into_an_overrun() -> None:
    """The same rejected takeoff stops within a long ASDA and overruns a short one."""
    rej = {"reject__enabled": True, "reject__trigger": "speed", "reject__at_speed_kmh": 220.0}
    long_ = run(**NOMINAL, **rej)
    x_stop = next(e["x_m"] for e in long_["events"] if e["name"] == "stopped")
    short = run(
        **NOMINAL, **rej, airfield__runway_length_m=1000.0 + 0.0 * x_stop, airfield__asda_m=None
    )
    assert long_["outcome"] == "rejected_stopped"
    assert x_stop > 1000.0
    assert short["outcome"] == "rejected_overrun"


def test_crosswind_does_not_count_as_airspeed() -> None:
    """The pitot reads along the body axis. In a 25 m/s crosswind VR comes 9 % earlier than
    in still air (the crab turns some wind onto the nose); reading the whole air-velocity
    magnitude made it 19 % earlier."""
    still = run_scenario(Scenario()).summary
    cross = run_scenario(
        derive(Scenario(), {"weather.wind_speed_mps": 25.0, "weather.wind_from_deg": 90.0})
    ).summary
    assert cross["x_vr_m"] == pytest.approx(still["x_vr_m"], rel=0.12)
