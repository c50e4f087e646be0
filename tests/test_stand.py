"""The live stand without a browser: the session, the panel's draft, the scenario library.

The browser shows what these objects compute; here they are checked against the headless run
(`python -m app run` is `services.takeoff_run.run_scenario`).
"""

from __future__ import annotations

import json
import math
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dynamics.inertial import UNIT_INPUTS, InertialUnit, Measured, as_measured
from dynamics.pilot import takeoff_roll_start_s
from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError, derive, load_scenario
from predictors.monitor import AirMotion, Monitor
from services.library import ScenarioLibrary, scenario_toml
from services.session import MAX_ACCELERATION, LiveRun, StandSession
from services.takeoff_run import (
    assess,
    event_times_s,
    monitor_config,
    monitor_constants,
    prepare,
    run_scenario,
)
from ui.fields import Draft, panel_fields
from ui.units import runway_ticks, tick_step

ROOT = Path(__file__).resolve().parent.parent
SCEN = ROOT / "scenarios"


def test_live_run_equals_the_headless_run() -> None:
    """The browser's run is the CLI's run: same summary, and the live X_TVV is the batch one."""
    sc = load_scenario(SCEN / "table1_090t_energetic.toml")
    live = LiveRun(sc)
    while live.advance(15):
        pass
    assert live.result is not None
    cli = run_scenario(sc).summary
    s = live.result.summary
    for k in ("outcome", "x_tvv_m", "x_v1_m", "x_vr_m", "x_dp_true_m", "obstacle_clearance_m"):
        assert s[k] == cli[k], k
    assert live.live_summary()["x_tvv_m"] == pytest.approx(cli["x_tvv_m"], abs=1e-3)
    # the marker shown on the last ground frames is the reached point
    reached = [f for f in live.frames if f.tvv_reached]
    assert reached and reached[0].x_tvv_m == pytest.approx(cli["x_tvv_m"], abs=1e-3)
    assert all(not f.tvv_reached for f in live.frames if f.x_m < cli["x_tvv_m"] - 1.0)


@pytest.mark.parametrize(
    "path",
    [SCEN / "table1_105t_comfortable.toml", SCEN / "heldout" / "moderate_090t_comfortable.toml"],
    ids=["calm", "moderate_gusts"],
)
def test_chunked_streaming_equals_batch_with_a_mems_unit(path: Path) -> None:
    """The inertial unit and update_many over uneven slices equal the batch unit and monitor;
    in gusts the gust level and the climb-out's loss with it too."""
    sc = derive(load_scenario(path), {"prediction.sensor": "ms9010"})
    sim = prepare(sc)
    sim.run()
    r = assess(sim)
    ser = r.series
    unit = InertialUnit(sim.sc)
    rng = np.random.default_rng(5)
    parts, i, n = [], 0, len(ser["t_s"])
    while i < n:
        j = min(n, i + int(rng.integers(1, 200)))
        parts.append(unit.measure({k: ser[k][i:j] for k in UNIT_INPUTS}))
        i = j
    m = Measured.concat(parts).columns()
    # the same numbers in any slicing: n_x to the bit; the runway-axes force through the
    # attitude, whose products chain in another order in other slices, to rounding
    assert np.array_equal(m["nx_measured"], ser["nx_measured"])
    for k, v in m.items():
        assert np.max(np.abs(v - ser[k])) < 1e-12, k
    assert not np.array_equal(ser["nx_measured"], ser["nx"])  # the unit has errors
    nxm = ser["nx_measured"]
    air_ser = as_measured(ser)
    sp = Monitor(monitor_constants(sim.sc, sim.data), monitor_config(sim.sc))
    t_act = takeoff_roll_start_s(event_times_s(r.summary["events"]))
    rng = np.random.default_rng(3)
    i, outs, gust = 0, [], []
    n = len(ser["t_s"])
    while i < n:
        j = min(n, i + int(rng.integers(1, 40)))
        sl = slice(i, j)
        outs.append(
            sp.update_many(
                ser["t_s"][sl],
                ser["x_m"][sl],
                ser["h_cg_m"][sl],
                ser["tas_mps"][sl],
                ser["gs_mps"][sl],
                nxm[sl],
                ser["wow_main"][sl],
                (ser["gear_pos"][sl] < 0.02).astype(float),
                t_active_s=t_act,
                air=AirMotion(*(air_ser[k][sl] for k in AirMotion.COLUMNS)),
            )
        )
        assert sp.samples is not None and sp.samples.gust_sigma_mps is not None
        gust.append(sp.samples.gust_sigma_mps)
        i = j
    whole = r.prediction.samples.gust_sigma_mps
    assert whole is not None and np.array_equal(np.concatenate(gust), whole)
    d = np.concatenate([o["d_corr_m"] for o in outs])
    fin = np.isfinite(ser["d_corr_m"])
    assert np.array_equal(np.isfinite(d), fin)
    assert np.max(np.abs(d[fin] - ser["d_corr_m"][fin])) < 1e-9
    adv = np.concatenate([o["advisory"] for o in outs])
    assert np.array_equal(adv, ser["advisory"])
    assert sp.events()["x_tvv_m"] == pytest.approx(r.prediction.x_tvv_m, abs=1e-9)


def test_session_paces_time_and_pauses() -> None:
    """x10 for about 1.5 s of wall time gives about 15 s of flight; pause holds; step moves one tick."""
    s = StandSession(Scenario())
    try:
        s.set_acceleration(10.0)
        s.start()
        time.sleep(1.5)
        s.pause()
        time.sleep(0.1)
        assert s.run is not None
        t_paused = s.run.t_s
        assert 10.0 < t_paused < 20.0, t_paused
        time.sleep(0.3)
        assert s.run.t_s == t_paused
        s.step(1)
        time.sleep(0.2)
        assert s.run.t_s == pytest.approx(t_paused + s.run.control_dt_s, abs=1e-9)
        s.set_acceleration(MAX_ACCELERATION)
        s.resume()
        assert s.wait_finished(60.0)
        assert s.state == "finished" and s.run.result is not None
        with pytest.raises(ValueError, match="at least 1"):
            s.set_acceleration(0.5)
    finally:
        s.close()


def test_fail_now_during_a_run_is_an_engine_failure_event() -> None:
    """The "fail now" button fails the engine at the moment it is pressed, in the same run."""
    s = StandSession(Scenario())
    try:
        s.set_acceleration(20.0)
        s.start()
        while s.run is None or s.run.t_s < 15.0:
            time.sleep(0.02)
        s.fail_engine_now(2)
        s.set_acceleration(MAX_ACCELERATION)
        assert s.wait_finished(60.0)
        ev = {e["name"]: e for e in s.run.result.summary["events"]}
        assert "engine_failure" in ev
        assert 15.0 <= ev["engine_failure"]["t_s"] < 17.0
    finally:
        s.close()


def test_a_run_that_cannot_start_is_a_message() -> None:
    """A CG the load sheet cannot reach: the session says why and stays ready."""
    s = StandSession(Scenario())
    try:
        # inside the type's CG range, outside what the load sheet reaches at 62 t with any
        # fuel load it tries (the message gives the widest)
        bad = derive(Scenario(), {"mass.cg_mac": 0.205, "mass.gross_kg": 62000.0})
        with pytest.raises(RuntimeError, match=r"could not start.*allowed: 0\.217 to 0\.435"):
            s.start(bad)
        assert s.state == "ready" and s.run is None
    finally:
        s.close()


def test_draft_messages_name_the_field_and_the_range() -> None:
    """A bad panel value gives the scenario model's message beside its own control."""
    specs = panel_fields(["tu204", "737"], ["l1"])
    mass = next(f for f in specs if f.key == "mass.gross_kg")
    d = Draft.of(Scenario())
    mass.apply(d.data, 600000.0)
    assert not d.validate()
    msgs = d.problems_for(mass)
    assert msgs == ["mass.gross_kg: given 600000.0; allowed: " + mass.range_text(d.data)]
    assert "62000 to 115000 kg (62\u2013115 t)" in msgs[0] and msgs[0].endswith(
        mass.hint_text(d.data)
    )
    assert d.scenario is not None and d.scenario.mass.gross_kg == 90000.0  # the last valid
    mass.apply(d.data, 95000.0)
    assert d.validate() and d.scenario is not None and d.scenario.mass.gross_kg == 95000.0


def test_draft_checks_coefficients_against_the_correction_in_effect() -> None:
    """A coefficient of another correction shows beside its control, whether the correction
    is the draft's own or the defaults file's; switching back makes the draft valid."""
    d = Draft.of(Scenario())
    spec = next(s for s in panel_fields(["tu204"], ["l1"]) if s.key == "prediction.coefficients.l1")
    spec.apply(d.data, 0.5)
    assert d.validate()
    d.data["prediction"]["correction"] = "fixed"
    assert not d.validate()
    assert any("not a coefficient of the 'fixed' correction" in p for p in d.problems_for(spec))
    d.data["prediction"]["correction"] = "energy"
    assert d.validate()


def test_failure_controls_write_exactly_one_trigger() -> None:
    """Engine, trigger and value controls compose a failure the scenario model accepts."""
    specs = {f.key: f for f in panel_fields(["tu204"], [])}
    d = Draft.of(Scenario())
    specs["failure.engine"].apply(d.data, "2 (right)")
    assert d.validate(), d.problems
    assert d.scenario is not None and d.scenario.failure.at_v1
    specs["failure.trigger"].apply(d.data, "at speed, km/h")
    specs["failure.at_time_s"].apply(d.data, 180.0)
    assert d.validate(), d.problems
    f = d.scenario.failure
    assert (f.engine, f.at_speed_kmh, f.at_v1, f.at_time_s) == (2, 180.0, False, None)
    specs["weather.temperature_mode"].apply(d.data, "OAT")
    specs["weather.isa_dev_c"].apply(d.data, 30.0)
    assert d.validate() and d.scenario.weather.oat_c == 30.0


def test_ticks_are_round_in_the_display_unit() -> None:
    """Ticks fall on round metres or round feet, labelled in that unit."""
    assert tick_step(5000.0) == 500.0
    si = runway_ticks(0.0, 4000.0, "si")
    assert [t for t, _ in si][:3] == [0.0, 500.0, 1000.0] and si[-1] == (4000.0, "4000")
    ft = runway_ticks(0.0, 3048.0, "pilot")
    assert ft[1][1] == "1000" and ft[1][0] == pytest.approx(304.8)


def test_library_protects_shipped_files_and_saved_files_run_unchanged(tmp_path: Path) -> None:
    """Save refuses shipped names and silent overwrites; the file runs the same with the CLI."""
    lib = ScenarioLibrary(SCEN, tmp_path / "user")
    sc = derive(Scenario(), {"mass.gross_kg": 97000.0, "obstacle.height_m": 80.0})
    with pytest.raises(ScenarioError, match="shipped"):
        lib.save(sc, "table1_090t_comfortable")
    with pytest.raises(ScenarioError, match="not a valid scenario name"):
        lib.save(sc, "../escape")
    shipped = (SCEN / "table1_090t_comfortable.toml").read_bytes()
    p = lib.save(sc, "my_case")
    with pytest.raises(ScenarioError, match="overwrite"):
        lib.save(derive(sc, {"mass.gross_kg": 99000.0}), "my_case")
    assert load_scenario(p).mass.gross_kg == 97000.0  # the refused save changed nothing
    assert (SCEN / "table1_090t_comfortable.toml").read_bytes() == shipped
    assert lib.free_name("my_case") == "my_case_2"
    assert any(e.label == "my_case (user)" for e in lib.entries())
    out = subprocess.run(
        [sys.executable, "-m", "app", "run", str(p), "--json"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    cli = json.loads(out.stdout)
    direct = run_scenario(sc).summary
    for k in ("outcome", "x_tvv_m", "x_v1_m", "obstacle_clearance_m", "x_dp_true_m"):
        assert cli[k] == direct[k], k
    assert "null" not in scenario_toml(sc) and "None" not in scenario_toml(sc)


def test_serve_refuses_a_busy_port() -> None:
    """A busy port is an error with a message (exit 2), never a move to another port."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        out = subprocess.run(
            [sys.executable, "-m", "app", "serve", "--port", str(port)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert out.returncode == 2
    assert f"port {port}" in out.stderr and "busy" in out.stderr


def test_pilot_mode_through_the_session() -> None:
    """A trainee's throttle and rotation reach the same run through the session's queue."""
    s = StandSession(Scenario())
    try:
        s.set_acceleration(MAX_ACCELERATION)
        s.start(manual=True)
        s.command(lambda r: r.sim.trainee_throttle(1.0))
        while (
            s.run is None or not s.run.frames or s.run.frames[-1].cas_mps < s.run.sim.speeds.vr_mps
        ):
            assert not (s.run is not None and s.run.done)
            time.sleep(0.001)
        s.command(lambda r: r.sim.trainee_rotate())
        assert s.wait_finished(60.0)
        summ = s.run.result.summary
        names = [e["name"] for e in summ["events"]]
        assert "trainee_rotate" in names and summ["outcome"] == "cleared"
        assert math.isfinite(summ["x_liftoff_m"])
    finally:
        s.close()


def test_replay_scrubs_the_last_run_and_shows_the_truth_at_its_end(tmp_path: Path) -> None:
    """Scrubbing shows the frame of that moment; the true points only once the replay ends."""
    from ui.stand import StandServer

    app = StandServer(Scenario(), port=0, library=ScenarioLibrary(SCEN, tmp_path))
    try:
        app.session.set_acceleration(MAX_ACCELERATION)
        assert app.start() == ""
        assert app.session.wait_finished(60.0)
        run = app.session.run
        assert run is not None and run.result is not None
        app.replay_t = 10.0
        snap = app.snapshot()
        assert snap.replay and snap.frame is not None and snap.summary is None
        assert 10.0 - run.control_dt_s < snap.frame.t_s <= 10.0 + 1e-9
        app.replay_t = run.frames[-1].t_s
        snap = app.snapshot()
        assert snap.summary is not None and snap.summary["x_tvv_m"] == run.result.summary["x_tvv_m"]
        # playing advances the replay at the stand's acceleration (capped for a replay)
        app.replay_t, app.replay_playing = 0.0, True
        time.sleep(0.5)
        assert 2.0 < (app.replay_t or 0.0) < 40.0
        # the operator's role: a second browser is refused while the first holds it
        app.role.arrive(1)  # a connected operator (the first in, on loopback)
        app.role.arrive(2)
        assert app.operator == 1
        assert "release control first" in app.take_control(2)
        app.role.leave(1)
        assert app.take_control(2) == "" and app.operator == 2
        assert "not connected" in app.take_control(1)  # a closed connection never operates
    finally:
        app.close()


def test_kh_kv_search_fills_the_panel_with_its_optimum(tmp_path: Path) -> None:
    """The panel's search button runs tune-energy on the draft and puts the gains found in it."""
    from ui.stand import StandServer

    app = StandServer(Scenario(), port=0, library=ScenarioLibrary(SCEN, tmp_path))
    try:
        app.search_evals = 4
        before = app.draft.scenario
        assert before is not None and before.energy_control.kh is None
        app.start_search("energy")
        t0 = time.monotonic()
        while app.job:
            assert time.monotonic() - t0 < 240
            time.sleep(0.2)
        assert app.job_text.startswith("tune-energy:"), app.job_text
        sc = app.draft.scenario
        assert sc is not None and sc.energy_control.kh is not None and sc.energy_control.kv
        assert f"'kh': {sc.energy_control.kh}" in app.job_text
    finally:
        app.close()
