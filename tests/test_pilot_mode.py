"""Pilot mode: a trainee flies the ground run (throttle, rotate, reject) and gets a debrief.

Real JSBSim runs of the default scenario (Tu-204 class, 90 t, comfortable procedure). The
"trainee" here is the test: it watches the state one control step at a time and acts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from dynamics.pilot import Phase
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive
from dynamics.takeoff import TakeoffSim
from dynamics.units import KT_MPS
from predictors.advisory import ADVISORY_TEXT
from services.debrief import debrief
from services.takeoff_run import RunResult, assess, prepare


def new_sim(**settings: Any) -> TakeoffSim:
    """A simulation of the default scenario with dotted-key settings."""
    sc = derive(Scenario(), settings) if settings else Scenario()
    return prepare(sc)


@dataclass
class Flown:
    """A manual run flown to its end, with what the trainee saw when acting."""

    sim: TakeoffSim
    res: RunResult
    phase_at_order: Phase | None


def fly_manual(
    rotate_above_vr_kt: float | None = 0.0, reject_at_kt: float | None = None, **settings: Any
) -> Flown:
    """Throttle 1.0 from the start; rotate once CAS >= VR + rotate_above_vr_kt, or reject at
    reject_at_kt; then let the run finish."""
    sim = new_sim(**settings)
    sim.set_manual(True)
    sim.trainee_throttle(1.0)
    phase_at_order: Phase | None = None
    while sim.advance(1):
        st = sim.state
        assert st is not None
        if reject_at_kt is not None and st.cas_mps >= reject_at_kt * KT_MPS:
            phase_at_order = sim.pilot.phase
            assert sim.trainee_reject()
            break
        if (
            rotate_above_vr_kt is not None
            and st.cas_mps >= sim.speeds.vr_mps + rotate_above_vr_kt * KT_MPS
        ):
            phase_at_order = sim.pilot.phase
            assert sim.trainee_rotate()
            break
    sim.run()
    return Flown(sim, assess(sim), phase_at_order)


def ev(res: RunResult, name: str) -> dict[str, Any]:
    """The first event of that name."""
    return next(e for e in res.summary["events"] if e["name"] == name)


def names(res: RunResult) -> list[str]:
    """The event names of a run."""
    return [e["name"] for e in res.summary["events"]]


@pytest.fixture(scope="module")
def auto() -> RunResult:
    sim = new_sim()
    sim.run()
    return assess(sim)


@pytest.fixture(scope="module")
def at_vr() -> Flown:
    return fly_manual(0.0)


@pytest.fixture(scope="module")
def late() -> Flown:
    return fly_manual(20.0)


def test_automatic_run_debrief(auto: RunResult) -> None:
    """Automatic run: the automation rotates at VR (the 'rotate' event), continues at V1, and
    the debrief's advisory at V1 is the runner's own advisory_at_v1."""
    s = auto.summary
    assert s["pilot_mode"] == "automatic"
    assert not any(n.startswith("trainee_") for n in names(auto))
    d = debrief(s, auto.series)
    r = d["rotation"]
    assert not d["manual"] and r["by"] == "automation" and r["verdict"] == "on speed"
    assert r["x_m"] == pytest.approx(s["x_vr_m"], abs=1.0)
    assert abs(r["delta_kt"]) < 0.5
    dec = d["decision"]
    assert (dec["kind"], dec["relative_to_v1"]) == ("continue", "at V1")
    assert dec["x_m"] == pytest.approx(s["x_v1_m"], abs=1e-3)
    assert dec["advisory"]["text"] == s["advisory_at_v1"] is not None
    assert d["possible"]["x_tvv_m"] == s["x_tvv_m"]
    assert d["outcome"] == "cleared" and d["lines"][0].startswith("Outcome: takeoff completed")


def test_manual_rotation_at_vr_flies_like_the_automation(auto: RunResult, at_vr: Flown) -> None:
    """Throttle 1.0 and a rotation at VR: the same roll as the automation's (a rolling start
    at the procedure's lever rate) and a lift-off within a few metres of it."""
    m, a = at_vr.res.summary, auto.summary
    assert m["pilot_mode"] == "manual" and m["outcome"] == "cleared"
    assert at_vr.phase_at_order == Phase.ROLL
    assert m["x_vr_m"] == pytest.approx(a["x_vr_m"], abs=1.0)
    assert ev(at_vr.res, "thrust_set")["t_s"] == pytest.approx(ev(auto, "thrust_set")["t_s"])
    # the trainee acts on a state one control step old: the lift-off comes a little later
    assert 0.0 <= m["x_liftoff_m"] - a["x_liftoff_m"] < 10.0
    assert {"trainee_throttle", "trainee_rotate", "rotate", "liftoff"} <= set(names(at_vr.res))
    assert ev(at_vr.res, "trainee_rotate")["t_s"] == ev(at_vr.res, "rotate")["t_s"]
    d = debrief(m, at_vr.res.series)
    assert d["manual"] and d["rotation"]["by"] == "trainee"
    assert d["rotation"]["verdict"] == "on speed" and 0.0 <= d["rotation"]["delta_kt"] < 1.0
    assert any(line.startswith("You rotated at") for line in d["lines"])


def test_late_rotation_costs_runway_and_is_debriefed_late(at_vr: Flown, late: Flown) -> None:
    """No automatic rotation at VR in manual mode; rotating 20 kt late lifts off hundreds of
    metres further and the debrief says late by ~20 kt."""
    assert late.phase_at_order == Phase.ROLL  # still rolling 20 kt past VR
    s = late.res.summary
    assert s["outcome"] == "cleared"
    assert s["x_liftoff_m"] > at_vr.res.summary["x_liftoff_m"] + 200.0
    assert s["v_liftoff_mps"] > at_vr.res.summary["v_liftoff_mps"] + 15.0 * KT_MPS
    d = debrief(s, late.res.series)
    r = d["rotation"]
    assert r["verdict"] == "late" and r["delta_kt"] == pytest.approx(20.0, abs=1.5)
    assert r["x_m"] == pytest.approx(ev(late.res, "trainee_rotate")["x_m"])
    assert any("20 kt late" in line for line in d["lines"])
    assert d["decision"]["kind"] == "continue"


def test_trainee_reject_below_v1_stops_and_is_debriefed() -> None:
    """A trainee reject at 80 kt: the aircraft stops on the runway; the debrief has a reject
    before V1, at the trainee's moment, with the advisory shown then."""
    f = fly_manual(rotate_above_vr_kt=None, reject_at_kt=80.0)
    s, ser = f.res.summary, f.res.series
    assert s["outcome"] == "rejected_stopped"
    assert "liftoff" not in names(f.res) and "rotate" not in names(f.res)
    assert f.sim.pilot.phase == Phase.STOPPED and f.sim.pilot.lever == 0.0
    tr = ev(f.res, "trainee_reject")
    assert tr["cas_mps"] == pytest.approx(80.0 * KT_MPS, abs=0.5)
    assert tr["t_s"] <= ev(f.res, "reject")["t_s"] < tr["t_s"] + 0.1
    d = debrief(s, ser)
    dec = d["decision"]
    assert (dec["kind"], dec["by"], dec["relative_to_v1"]) == ("reject", "trainee", "before V1")
    assert dec["t_s"] == tr["t_s"] and dec["delta_v1_kt"] < -30.0
    i = int(np.searchsorted(ser["t_s"], tr["t_s"] + 1e-3, side="right")) - 1
    text = ADVISORY_TEXT[int(ser["advisory"][i])]
    assert text != ADVISORY_TEXT[0]  # thrust was set: the monitor was judging
    assert dec["advisory"]["text"] == text
    assert any(f"advisory said {text}" in line for line in d["lines"])
    assert any(line.startswith("You rejected at 81 kt") for line in d["lines"])
    assert d["rotation"] is None and d["liftoff"]["x_m"] is None


def test_no_throttle_never_releases_the_brakes() -> None:
    """Manual mode without a throttle: brakes held, no roll, the run ends as a timeout."""
    sim = new_sim(**{"sim.max_time_s": 10.0})
    sim.set_manual(True)
    sim.trainee_throttle(0.05)  # below the release threshold
    sim.run()
    res = assess(sim)
    s = res.summary
    assert s["outcome"] == "timeout"
    assert "brake_release" not in names(res) and "trainee_throttle" not in names(res)
    assert float(np.max(np.abs(res.series["x_m"]))) < 0.5
    assert sim.pilot.phase == Phase.HOLD
    d = debrief(s, res.series)
    assert d["decision"]["kind"] is None and d["rotation"] is None
    assert any("brakes were never released" in line for line in d["lines"])


def test_throttle_slews_both_ways_and_idle_is_not_a_reject() -> None:
    """The lever follows the trainee at the procedure's rate (1/advance_time per second),
    thrust_set waits for >= 90 % of takeoff thrust, and idle on the roll is not a reject."""
    sim = new_sim()
    sim.set_manual(True)
    p = sim.pilot
    top = p.s.takeoff_throttle
    rate = p.dt_s / p.s.advance_time_s  # lever per control step
    steps_per_s = round(1.0 / p.dt_s)
    sim.trainee_throttle(0.5)
    sim.advance(12 * steps_per_s)
    assert p.phase == Phase.ROLL and p.lever == pytest.approx(0.5 * top)
    assert "thrust_set" not in [e.name for e in sim.events]
    sim.trainee_throttle(2.0)  # clipped to 1.0
    assert p.manual_lever == 1.0
    sim.advance(8 * steps_per_s)
    assert p.lever == pytest.approx(top) and "thrust_set" in [e.name for e in sim.events]
    sim.trainee_throttle(0.0)
    sim.advance(steps_per_s)
    assert p.lever == pytest.approx(top - steps_per_s * rate, abs=1e-9)
    sim.advance(8 * steps_per_s)
    assert p.lever == 0.0 and p.phase == Phase.ROLL and p.reject_at_s is None
    assert not sim.done and "reject" not in [e.name for e in sim.events]


def test_mode_switch_and_trainee_orders_are_guarded() -> None:
    """set_manual only before the start; throttle and rotate only in manual mode; no rotate
    before the roll."""
    sim = new_sim()
    with pytest.raises(ValueError, match="set_manual\\(True\\)"):
        sim.trainee_throttle(1.0)
    sim.set_manual(True)
    assert not sim.trainee_rotate()  # brakes on: nothing to rotate
    sim.advance(1)
    with pytest.raises(ValueError, match="already started"):
        sim.set_manual(False)
    assert sim.manual
    with pytest.raises(ValueError, match="not a number"):
        sim.trainee_throttle(float("nan"))


@pytest.mark.parametrize("energy", [False, True])
def test_trainee_throttle_stops_acting_after_liftoff(energy: bool) -> None:
    """The trainee pulls the lever back to 80 % on the rotation: after lift-off the automation
    (and the energy control law when enabled) has the throttle, the lever back at takeoff."""
    sim = new_sim(**{"energy_control.enabled": energy})
    sim.set_manual(True)
    sim.trainee_throttle(1.0)
    p = sim.pilot
    top = p.s.takeoff_throttle
    lever_at_liftoff = None
    while sim.advance(1):
        assert sim.state is not None
        if p.phase == Phase.ROLL and sim.state.cas_mps >= sim.speeds.vr_mps:
            assert sim.trainee_rotate()
            sim.trainee_throttle(0.8)
        if lever_at_liftoff is None and "liftoff" in [e.name for e in sim.events]:
            lever_at_liftoff = p.lever
        if p.phase == Phase.AIRBORNE and sim.state.t_s - sim.t0_s > 45.0:
            break
    assert lever_at_liftoff is not None and lever_at_liftoff < top - 0.05
    assert p.lever == pytest.approx(top)
    assert (p.energy is not None and p.energy.engaged) == energy
    sim.run()
    assert sim.outcome == "cleared"


def test_debrief_advisory_is_the_one_before_v1() -> None:
    """An engine failed before V1 and the crew went on: the debrief quotes the advisory of
    the last sample before V1, the run's own advisory_at_v1 (not the past-V1 form)."""
    from dynamics.scenario import Scenario
    from dynamics.scenario_input import derive
    from services.debrief import debrief
    from services.takeoff_run import run_scenario

    sc = derive(Scenario(), {"failure.engine": 2, "failure.at_speed_kmh": 170.0})
    r = run_scenario(sc)
    d = debrief(r.summary, r.series)
    assert r.summary["advisory_at_v1"] is not None
    assert d["decision"]["advisory"]["text"] == r.summary["advisory_at_v1"]
    assert not r.summary["advisory_at_v1"].startswith("GO (past V1)")
