"""Statistical campaigns: the statistics' formulas exact on known samples, seeded draws,
a real results database that survives kill -9, and failed trials recorded, not fatal."""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dynamics.scenario import Scenario, default_cg_mac
from dynamics.scenario_input import derive
from predictors.statistics import (
    bootstrap_moments,
    kurtosis_standard_error,
    moments,
    zone_histogram,
)
from services.campaign_lock import CampaignBusyError, campaign_lock, lock_path
from services.results import ResultsDB
from services.stats_campaign import StatsOptions, draw_trial, run_stats_campaign, stats_summary

ROOT = Path(__file__).resolve().parent.parent


def test_moments_exact_on_small_samples() -> None:
    """g1 and g2 by hand: 1..5 is symmetric with excess kurtosis -1.3; 0,0,0,1 has skew 2/sqrt 3."""
    m = moments(np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    assert m["mean"] == 3.0 and m["std"] == pytest.approx(math.sqrt(2.5), abs=1e-15)
    assert m["skewness"] == pytest.approx(0.0, abs=1e-15)
    assert m["kurtosis"] == pytest.approx(-1.3, abs=1e-12)
    assert moments(np.array([0.0, 0.0, 0.0, 1.0]))["skewness"] == pytest.approx(
        2.0 / math.sqrt(3.0), abs=1e-12
    )
    assert kurtosis_standard_error(1000) == pytest.approx(0.1545, abs=5e-4)


def test_large_samples_and_their_intervals() -> None:
    """A normal sample's excess kurtosis is near 0 (inside its interval); a uniform one's -1.2."""
    rng = np.random.default_rng(5)
    b = bootstrap_moments(rng.normal(2.0, 3.0, 20000), n_boot=400, seed=1)
    assert abs(b["kurtosis"]["value"]) < 0.1
    assert b["kurtosis"]["ci_low"] < 0.0 < b["kurtosis"]["ci_high"]
    assert abs(b["mean"]["value"] - 2.0) < 4.0 * 3.0 / math.sqrt(20000)
    u = moments(rng.uniform(-1.0, 1.0, 20000))
    assert u["kurtosis"] == pytest.approx(-1.2, abs=0.05)
    x = np.random.default_rng(9).normal(size=60)
    assert bootstrap_moments(x, 200, seed=4) == bootstrap_moments(x, 200, seed=4)


def test_five_zones_count_every_value_once() -> None:
    """Zones at +-1 and +-2 sigma: counts add up, and a value on a bound goes to the centre side."""
    x = np.concatenate([np.zeros(20), [-5.0, 5.0, -2.0, 2.0]])
    z = zone_histogram(x)
    sd = float(np.std(x, ddof=1))
    assert z["bounds"] == pytest.approx([-2 * sd, -sd, sd, 2 * sd])
    assert sum(z["counts"]) == len(x)
    assert z["counts"] == [1, 1, 20, 1, 1]  # sd 1.588: +-2 between 1 and 2 sd, +-5 beyond
    with pytest.raises(ValueError, match="inner < outer"):
        zone_histogram(x, 2.0, 1.0)


def test_draws_are_seeded_per_trial_with_the_stated_sigma() -> None:
    """Trial i's draw depends on (seed, i) only; 3 sigma is the stated percentage of nominal."""
    nom = derive(Scenario(), {"mass.gross_kg": 105000.0})
    opt = StatsOptions(trials=10)
    assert draw_trial(nom, opt, 3, 7) == draw_trial(nom, opt, 3, 7)
    assert draw_trial(nom, opt, 3, 7) != draw_trial(nom, opt, 4, 7)
    m = np.array([draw_trial(nom, opt, 1, i)["mass.gross_kg"] for i in range(3000)])
    assert np.std(m) / 105000.0 == pytest.approx(0.05 / 3.0, rel=0.05)
    cg = np.array([draw_trial(nom, opt, 1, i)["mass.cg_mac"] for i in range(3000)])
    assert np.std(cg) == pytest.approx(0.035 / 3.0, rel=0.05)
    uni = StatsOptions(trials=10, dist="uniform")
    mu = np.array([draw_trial(nom, uni, 1, i)["mass.gross_kg"] for i in range(3000)])
    half = math.sqrt(3.0) * 0.05 / 3.0 * 105000.0
    assert np.max(np.abs(mu - 105000.0)) <= half + 1e-6
    assert np.std(mu) / 105000.0 == pytest.approx(0.05 / 3.0, rel=0.05)


def _cmd(db: Path, trials: int, workers: int, seed: int = 11) -> list[str]:
    return [
        sys.executable,
        "-m",
        "app",
        "campaign",
        "stats",
        "table1_105t_comfortable",
        "--trials",
        str(trials),
        "--seed",
        str(seed),
        "--db",
        str(db),
        "--workers",
        str(workers),
        "--no-progress",
        "--json",
    ]


def _rows(db: Path) -> list[tuple[int, str, str]]:
    with sqlite3.connect(db) as c:
        return c.execute("SELECT idx, status, outputs_json FROM trials ORDER BY idx").fetchall()


def test_killed_campaign_resumes_to_one_row_per_trial(tmp_path: Path) -> None:
    """kill -9 in the middle, the same command again: every index exactly once, and the same
    results as an uninterrupted run in one process."""
    db = tmp_path / "r.sqlite"
    n = 14
    p = subprocess.Popen(_cmd(db, n, 2), cwd=ROOT, start_new_session=True)
    t0 = time.monotonic()
    while True:
        assert time.monotonic() - t0 < 120, "no trial stored"
        if db.exists():
            try:
                if len(_rows(db)) >= 3:
                    break
            except sqlite3.OperationalError:
                pass
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    partial = len(_rows(db))
    assert 3 <= partial < n
    assert len(list(tmp_path.glob("r.sqlite.campaign-*.lock"))) == 1  # the killed one's, stale
    out = subprocess.run(_cmd(db, n, 2), cwd=ROOT, capture_output=True, text=True, check=True)
    assert not list(tmp_path.glob("*.lock"))  # taken over, then removed at the end
    summ = json.loads(out.stdout)
    rows = _rows(db)
    assert [r[0] for r in rows] == list(range(n))
    assert summ["stored"] == n and summ["failed"] == 0
    ref_db = tmp_path / "ref.sqlite"
    subprocess.run(_cmd(ref_db, n, 1), cwd=ROOT, capture_output=True, text=True, check=True)
    ref = _rows(ref_db)
    for (i, st, o), (j, st2, o2) in zip(rows, ref, strict=True):
        assert (i, st) == (j, st2)
        a, b = json.loads(o), json.loads(o2)
        for k, v in a.items():
            if isinstance(v, float):
                assert v == pytest.approx(b[k], rel=1e-9, abs=1e-9), k
            else:
                assert v == b[k], k
    with sqlite3.connect(db) as c:
        (n_c,) = c.execute("SELECT COUNT(*) FROM campaigns").fetchone()
    assert n_c == 1


def _proc_stat(pid: int) -> tuple[int, str, str] | None:
    """(parent pid, state, start time in ticks) of a living process from /proc, else None."""
    try:
        raw = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    f = raw[raw.rindex(")") + 2 :].split()  # after "pid (comm) "
    return int(f[1]), f[0], f[19]


def _descendants(pid: int) -> dict[int, str]:
    """Every living descendant of pid (found in /proc) with its start time (pid reuse)."""
    kids: dict[int, list[int]] = {}
    start: dict[int, str] = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit() and (st := _proc_stat(int(d.name))) is not None and st[1] != "Z":
            kids.setdefault(st[0], []).append(int(d.name))
            start[int(d.name)] = st[2]
    out: dict[int, str] = {}
    todo = list(kids.get(pid, []))
    while todo:
        c = todo.pop()
        out[c] = start[c]
        todo += kids.get(c, [])
    return out


def _alive(pid: int, started: str) -> bool:
    st = _proc_stat(pid)
    return st is not None and st[1] != "Z" and st[2] == started


def test_kill_9_of_a_campaign_leaves_no_worker_behind(tmp_path: Path) -> None:
    """kill -9 of `campaign stats --workers 2` (the parent alone, not its group) while trials
    are flown: within a few seconds none of its child processes is left (issue 18, item 11)."""
    db = tmp_path / "r.sqlite"
    p = subprocess.Popen(_cmd(db, 400, 2), cwd=ROOT, start_new_session=True)
    try:
        t0 = time.monotonic()
        while True:
            assert time.monotonic() - t0 < 120, "no trial stored"
            assert p.poll() is None, "the campaign ended before it was killed"
            if db.exists():
                try:
                    if len(_rows(db)) >= 2:
                        break
                except sqlite3.OperationalError:
                    pass
            time.sleep(0.05)
        kids = _descendants(p.pid)
        assert len(kids) >= 2, kids  # the two pool workers
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        t_kill = time.monotonic()
        while any(_alive(c, s) for c, s in kids.items()) and time.monotonic() - t_kill < 5.0:
            time.sleep(0.05)
        left = [c for c, s in kids.items() if _alive(c, s)]
        assert not left, f"left behind after kill -9 of {p.pid}: {left}"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(p.pid, signal.SIGKILL)  # the session: nothing of a failed run stays


def test_a_second_resumer_of_a_running_campaign_is_refused(tmp_path: Path) -> None:
    """Two processes on one campaign and database: while the first flies its trials the second
    exits 2 naming the campaign, the database and the first's pid; after kill -9 of the first
    its stale lock blocks nothing and the resume ends with one row per index (item 11)."""
    db = tmp_path / "r.sqlite"
    n = 60  # about 4 trials a second here: the second is refused within 3 s
    cmd = [*_cmd(db, n, 1), "--no-sensitivity"]
    a = subprocess.Popen(cmd, cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL)
    try:
        t0 = time.monotonic()
        while True:
            assert time.monotonic() - t0 < 120, "no trial stored"
            if db.exists():
                try:
                    if len(_rows(db)) >= 2:
                        break
                except sqlite3.OperationalError:
                    pass
            time.sleep(0.05)
        with sqlite3.connect(db) as c:
            ((cid,),) = c.execute("SELECT id FROM campaigns").fetchall()
        lock = tmp_path / f"r.sqlite.campaign-{cid}.lock"
        b = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert a.poll() is None, "the first ended before the second was refused"
        assert b.returncode == 2, b.stderr
        assert b.stdout == ""
        msg = b.stderr
        assert f"campaign {cid} in {db}" in msg and f"another process (pid {a.pid})" in msg, msg
        assert "holds it" in msg and "resume" in msg, msg
        os.killpg(a.pid, signal.SIGKILL)
        a.wait()
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(a.pid, signal.SIGKILL)
    partial = len(_rows(db))
    assert partial < n
    out = subprocess.run(
        [*_cmd(db, n, 2), "--no-sensitivity"], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    assert [r[0] for r in _rows(db)] == list(range(n))
    assert not lock.exists()


def test_failed_trials_are_recorded_and_the_campaign_goes_on(tmp_path: Path) -> None:
    """At the lightest mass with a wide CG spread some trials cannot be loaded (a mass below the
    type's range, a CG the load sheet cannot reach): recorded with the reason, the rest run."""
    db = ResultsDB(tmp_path / "f.sqlite")
    nom = derive(Scenario(), {"mass.gross_kg": 62100.0})
    opt = StatsOptions(trials=8, cg_3sigma_pct=45.0)
    camp = run_stats_campaign(nom, opt, db, seed=2, workers=1)
    rows = db.trials(camp.id)
    assert len(rows) == 8
    bad = [r for r in rows if r["status"] == "error"]
    assert bad and all(("not reachable" in r["reason"]) or ("outside" in r["reason"]) for r in bad)
    assert any(r["status"] == "ok" for r in rows)
    s = stats_summary(db, camp, boot=50)
    assert s["failed"] == len(bad) and s["stored"] == 8
    out = tmp_path / "f.csv"
    assert db.export_csv(camp.id, out) == 8
    text = out.read_text()
    assert text.startswith("# campaign: ") and "mass.cg_mac" in text
    import pyarrow.parquet as pq

    pq_path = tmp_path / "f.parquet"
    assert db.export(camp.id, pq_path) == 8
    t = pq.read_table(pq_path)
    assert t.num_rows == 8 and "mass.cg_mac" in t.column_names
    assert json.loads(t.schema.metadata[b"takeoff_stand"])["campaign"] == camp.id
    rep = tmp_path / "f.html"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "app",
            "report",
            camp.id[:6],
            "--out",
            str(rep),
            "--db",
            str(db.path),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    page = rep.read_text()
    assert camp.id in page and "skewness" in page and "plotly" in page
    bad_out = subprocess.run(
        [
            sys.executable,
            "-m",
            "app",
            "report",
            camp.id,
            "--out",
            str(tmp_path / "x.txt"),
            "--db",
            str(db.path),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert bad_out.returncode == 2 and "allowed: a .html file" in bad_out.stderr


def test_bad_campaign_options_name_the_field(tmp_path: Path) -> None:
    """--trials 0 is refused (exit 2) with the allowed range; nothing is written."""
    db = tmp_path / "x.sqlite"
    out = subprocess.run([*_cmd(db, 0, 1)], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2
    assert "--trials: 0 (allowed: 1 to 1000000)" in out.stderr
    assert not db.exists()
    bad_zones = [*_cmd(db, 5, 1), "--zone-inner-sigma", "3", "--zone-outer-sigma", "1"]
    out = subprocess.run(bad_zones, cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2 and "0 < inner < outer" in out.stderr
    assert not db.exists()  # refused before any trial ran
    listed = subprocess.run(
        [sys.executable, "-m", "app", "campaign", "list", "--db", str(db)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert listed.returncode == 0 and "no campaigns" in listed.stdout and not db.exists()


def test_unreachable_dask_scheduler_is_named() -> None:
    """No scheduler at the address: a RuntimeError naming it (checked before any row is made)."""
    import socket

    from services.campaign import check_dask

    with socket.socket() as sk:  # a port nobody listens on
        sk.bind(("127.0.0.1", 0))
        port = sk.getsockname()[1]
    with pytest.raises(RuntimeError, match=f"--dask tcp://127.0.0.1:{port}: no scheduler answers"):
        check_dask(f"tcp://127.0.0.1:{port}", timeout_s=2.0)


def test_tiny_campaign_json_is_strict(tmp_path: Path) -> None:
    """With 3 trials the kurtosis is undefined: --json says null, never NaN."""
    db = tmp_path / "t.sqlite"
    out = subprocess.run(
        [*_cmd(db, 3, 1), "--json", "--no-sensitivity"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    d = json.loads(out.stdout, parse_constant=lambda c: pytest.fail(f"{c} in --json"))
    assert d["trials"] == 3 and d["kurtosis_se_normal"] is None


def test_dask_cluster_gives_the_local_results(tmp_path: Path) -> None:
    """The same campaign on a Dask LocalCluster and on local processes: equal to 1e-9."""
    from distributed import LocalCluster

    nom = derive(Scenario(), {"mass.gross_kg": 105000.0})
    opt = StatsOptions(trials=6)
    local = ResultsDB(tmp_path / "local.sqlite")
    c1 = run_stats_campaign(nom, opt, local, seed=21, workers=2)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as lc:
        dk = ResultsDB(tmp_path / "dask.sqlite")
        c2 = run_stats_campaign(nom, opt, dk, seed=21, dask_address=lc.scheduler_address)
    assert c1.id == c2.id
    a, b = local.trials(c1.id), dk.trials(c2.id)
    assert [r["idx"] for r in b] == list(range(6))
    for ra, rb in zip(a, b, strict=True):
        assert ra["inputs"] == rb["inputs"] and ra["status"] == rb["status"] == "ok"
        for k, v in ra["outputs"].items():
            if isinstance(v, float):
                assert v == pytest.approx(rb["outputs"][k], rel=1e-9, abs=1e-9), k
            else:
                assert v == rb["outputs"][k], k


def test_random_table_draws_and_their_levels() -> None:
    """The scenario's [random] table: each factor drawn with its sigma and kind, after mass and CG."""
    from dynamics.scenario_input import ScenarioError, scenario_from_dict

    nom = scenario_from_dict(
        {
            "mass": {"gross_kg": 105000.0},
            "weather": {"isa_dev_c": 5.0, "wind_speed_mps": 4.0},
            "random": {
                "temperature_c": {"sigma": 3.0},
                "wind_mps": {"sigma": 1.0, "kind": "uniform"},
                "friction_pct": {"sigma": 10.0},
            },
        }
    )
    opt = StatsOptions(trials=10)
    d = [draw_trial(nom, opt, 5, i) for i in range(3000)]
    t = np.array([x["weather.isa_dev_c"] for x in d])
    assert np.mean(t) == pytest.approx(5.0, abs=0.2) and np.std(t) == pytest.approx(3.0, rel=0.05)
    w = np.array([x["weather.wind_speed_mps"] for x in d])
    assert np.max(np.abs(w - 4.0)) <= math.sqrt(3.0) + 1e-9
    f = np.array([x["airfield.friction_factor"] for x in d])
    assert np.std(f) == pytest.approx(0.10, rel=0.05)
    # mass and CG draws are the same with or without the extra factors
    plain = derive(nom, {"random": {}})
    assert draw_trial(plain, opt, 5, 3)["mass.gross_kg"] == d[3]["mass.gross_kg"]
    with pytest.raises(ScenarioError, match=r"random.temperature_c.sigma"):
        scenario_from_dict({"random": {"temperature_c": {"sigma": -1.0}}})


def test_friction_and_sensitivity_trends() -> None:
    """Less rolling friction, a shorter roll; heavier, a later X_TVV; headwind, an earlier one."""
    from services.stats_campaign import sensitivity
    from services.takeoff_run import run_scenario

    sc = derive(Scenario(), {"mass.gross_kg": 105000.0})
    lo = run_scenario(derive(sc, {"airfield.friction_factor": 0.5})).summary
    hi = run_scenario(derive(sc, {"airfield.friction_factor": 1.5})).summary
    assert lo["x_vr_m"] < hi["x_vr_m"]
    s = sensitivity(sc)
    assert s["per_tonne"]["x_tvv_m"] > 0.0
    assert s["per_kt_headwind"]["x_tvv_m"] < 0.0
    assert s["per_pct_thrust"]["x_tvv_m"] < 0.0  # more thrust: possible earlier


def test_thrust_scatter_is_delivered_and_shortens_the_roll() -> None:
    """engines.thrust_factor scales the thrust JSBSim applies (the state reports it delivered),
    and more thrust reaches VR sooner; the bundled aircraft gets the same hook."""
    from dynamics.preflight import new_takeoff

    def roll(k: float, aircraft: str = "tu204", mass_kg: float = 90000.0) -> tuple[float, float]:
        sim = new_takeoff(
            derive(
                Scenario(),
                {
                    "aircraft": aircraft,
                    "mass.gross_kg": mass_kg,
                    "mass.cg_mac": default_cg_mac(aircraft),  # inside the type's CG range
                    "engines.thrust_factor": k,
                },
            )
        )
        while sim.advance(30) and sim.state is not None and sim.state.cas_mps < 30.0:
            pass
        st = sim.state
        assert st is not None
        fx_n = sim.model.fdm["forces/fbx-external-lbs"] * 4.4482216152605
        return sum(st.thrust_n), fx_n

    t1, ext1 = roll(1.0)
    t2, ext2 = roll(1.05)
    assert abs(ext1) < 1.0  # no scatter force at factor 1 (the engines run: no dead-engine force)
    assert ext2 == pytest.approx(0.05 / 1.05 * t2, rel=0.02)  # the added force is 5 % of rated
    b1, bext1 = roll(1.0, "737", 70000.0)
    b2, bext2 = roll(1.08, "737", 70000.0)
    assert abs(bext1) < 1.0 and bext2 == pytest.approx(0.08 / 1.08 * b2, rel=0.02)
    assert t2 / t1 == pytest.approx(1.05, rel=0.01) and b2 / b1 == pytest.approx(1.08, rel=0.01)
    from services.takeoff_run import run_scenario

    sc = derive(Scenario(), {"mass.gross_kg": 100000.0})
    lo = run_scenario(derive(sc, {"engines.thrust_factor": 0.95})).summary
    hi = run_scenario(derive(sc, {"engines.thrust_factor": 1.05})).summary
    assert hi["x_vr_m"] < lo["x_vr_m"] and hi["x_tvv_m"] < lo["x_tvv_m"]


def test_gusts_are_seeded_have_their_sigma_and_change_the_run() -> None:
    """The gust process: stationary sigma as set (normal and uniform), correlation over its
    scale length, the same history for the same seed; in a run the gusts move VR's point."""
    from dynamics.gusts import GustProcess, scale_length_m
    from services.takeoff_run import run_scenario

    assert scale_length_m(0.0) == pytest.approx(20 / 0.1935**1.2 * 0.3048, rel=1e-3)
    for kind in ("normal", "uniform"):
        g = GustProcess(2.0, 0.0, seed=3, kind=kind)  # type: ignore[arg-type]
        xs = np.array([g.step(0.1, 50.0, 0.0) for _ in range(40000)])
        assert np.std(xs[:, 0]) == pytest.approx(2.0, rel=0.05)  # wind from north: along = north
        lag = round(scale_length_m(0.0) / 5.0)  # one scale length at 50 m/s and 0.1 s steps
        r = np.corrcoef(xs[:-lag, 0], xs[lag:, 0])[0, 1]
        assert r == pytest.approx(math.exp(-1.0), abs=0.05)
    a = GustProcess(1.0, 90.0, seed=8)
    b = GustProcess(1.0, 90.0, seed=8)
    assert [a.step(0.05, 30.0, 1.0) for _ in range(5)] == [
        b.step(0.05, 30.0, 1.0) for _ in range(5)
    ]
    sc = derive(Scenario(), {"weather.gust_mps": 1.5})
    s1 = run_scenario(sc).summary
    s2 = run_scenario(sc).summary
    s3 = run_scenario(derive(sc, {"weather.turbulence_seed": 99})).summary
    assert s1["x_vr_m"] == s2["x_vr_m"]
    assert s1["x_vr_m"] != s3["x_vr_m"]


def test_random_thrust_and_gusts() -> None:
    """thrust_pct and gust_mps drawn after the earlier factors (their draws unchanged); the
    earlier accelerometer factors are refused, naming what replaces them."""
    from dynamics.scenario_input import ScenarioError, scenario_from_dict

    base = {"mass": {"gross_kg": 105000.0}, "random": {"temperature_c": {"sigma": 3.0}}}
    more = {
        **base,
        "random": {
            "temperature_c": {"sigma": 3.0},
            "thrust_pct": {"sigma": 2.0},
            "gust_mps": {"sigma": 1.0, "kind": "uniform"},
        },
    }
    opt = StatsOptions(trials=10)
    d0 = [draw_trial(scenario_from_dict(base), opt, 2, i) for i in range(2000)]
    d1 = [draw_trial(scenario_from_dict(more), opt, 2, i) for i in range(2000)]
    assert [x["weather.isa_dev_c"] for x in d0] == [x["weather.isa_dev_c"] for x in d1]
    k = np.array([x["engines.thrust_factor"] for x in d1])
    assert np.std(k) == pytest.approx(0.02, rel=0.07) and np.mean(k) == pytest.approx(
        1.0, abs=0.002
    )
    assert all(x["weather.gust_mps"] == 1.0 and x["weather.gust_dist"] == "uniform" for x in d1)
    assert len({x["weather.turbulence_seed"] for x in d1}) == len(d1)
    assert not any(k.startswith("prediction.") for x in d1 for k in x)
    for key in ("nx_bias_mg", "nx_noise_mg"):
        with pytest.raises(ScenarioError, match=rf"random.{key}: .*prediction.sensor"):
            scenario_from_dict({"random": {key: {"sigma": 1.0}}})


def test_kept_time_series_sit_beside_the_database(tmp_path: Path) -> None:
    """--keep-series: one Parquet file per trial beside the DB, equal to the trial run alone."""
    from services.campaign import read_trial_series, series_file
    from services.takeoff_run import run_scenario

    db = ResultsDB(tmp_path / "r.sqlite")
    nom = derive(Scenario(), {"sim.fly_past_obstacle_m": 0.0})
    camp = run_stats_campaign(nom, StatsOptions(trials=2), db, seed=4, workers=1, keep_series=True)
    rows = db.trials(camp.id)
    assert [r["outputs"]["series_file"] for r in rows] == [
        str(series_file(db.path, camp.id, i).relative_to(tmp_path)) for i in range(2)
    ]
    ser = read_trial_series(db.path, camp.id, 1)
    assert ser is not None
    from services.stats_campaign import trial_scenario

    again = run_scenario(derive(trial_scenario(nom, StatsOptions(trials=2)), rows[1]["inputs"]))
    for col in ("t_s", "x_m", "cas_mps"):
        np.testing.assert_array_equal(ser[col], again.series[col])
    assert read_trial_series(db.path, camp.id, 5) is None


def test_series_grid_table_and_claims(tmp_path: Path) -> None:
    """The series runs its grid once (resumable), X_TVV moves earlier as the obstacle moves away,
    and the claims are judged point by point."""
    from services.series_campaign import (
        SeriesOptions,
        run_series_campaign,
        series_claims,
        series_table,
    )

    db = ResultsDB(tmp_path / "s.sqlite")
    opt = SeriesOptions(masses=2, heights_m=(100.0,), distances_m=(500.0, 2500.0), failure="none")
    camp = run_series_campaign(Scenario(), opt, db, workers=2)
    rows = series_table(db, camp)
    assert len(rows) == 4 and {r["mass_kg"] for r in rows} == {62000.0, 115000.0}
    for m in (62000.0, 115000.0):
        near, far = (
            next(r for r in rows if r["mass_kg"] == m and r["obstacle_distance_m"] == d)
            for d in (500.0, 2500.0)
        )
        assert far["x_tvv_m"] is not None
        assert near["x_tvv_m"] is None or far["x_tvv_m"] < near["x_tvv_m"]
    again = run_series_campaign(Scenario(), opt, db, workers=2)
    assert again.id == camp.id and len(db.trials(camp.id)) == 4
    from app.cli import main

    assert main(["report", camp.id, "--db", str(db.path), "--out", str(tmp_path / "s.html")]) == 0
    page = (tmp_path / "s.html").read_text(encoding="utf-8")
    assert "Series of takeoffs" in page and "claim beyond_1500_m_energy_before_vr" in page
    assert page.count("<tr>") == 1 + 4 + 6  # header, the 4 points, the 6 provenance rows
    c = series_claims(
        [
            {
                "engine_failed": False,
                "status": "ok",
                "obstacle_distance_m": 1600.0,
                "x_tvv_m": 900.0,
                "x_vr_m": 1000.0,
                "possible_from_start": False,
                "mass_kg": 1.0,
                "obstacle_height_m": 1.0,
            },
            {
                "engine_failed": False,
                "status": "ok",
                "obstacle_distance_m": 2500.0,
                "x_tvv_m": 1200.0,
                "x_vr_m": 1000.0,
                "possible_from_start": False,
                "mass_kg": 2.0,
                "obstacle_height_m": 1.0,
            },
            {
                "engine_failed": True,
                "status": "ok",
                "obstacle_distance_m": 2500.0,
                "x_tvv_m": None,
                "x_vr_m": None,
                "possible_from_start": False,
                "mass_kg": 3.0,
                "obstacle_height_m": 1.0,
            },
        ]
    )
    b15, b20 = c["beyond_1500_m_energy_before_vr"], c["beyond_2000_m_from_the_start"]
    assert (b15["points"], b15["held"], b15["holds"]) == (2, 1, False)
    assert (b20["points"], b20["held"]) == (1, 0) and b20["exceptions"][0]["mass_kg"] == 2.0


def test_a_changed_scenario_does_not_resume_and_says_so(tmp_path: Path) -> None:
    """The same scenario name, options and seed with other content is a new campaign, and the
    earlier one is named as no longer matching; resuming the unchanged one says nothing."""
    db = ResultsDB(tmp_path / "r.sqlite")
    opt = StatsOptions(trials=3)
    notes: list[str] = []
    first = run_stats_campaign(Scenario(), opt, db, seed=4, stop_after=0, on_note=notes.append)
    again = run_stats_campaign(Scenario(), opt, db, seed=4, stop_after=0, on_note=notes.append)
    assert again.id == first.id and notes == []
    edited = derive(Scenario(), {"description": "obstacle moved"})
    other = run_stats_campaign(edited, opt, db, seed=4, stop_after=0, on_note=notes.append)
    assert other.id != first.id
    assert len(notes) == 1 and first.id in notes[0] and "no longer matches" in notes[0]


def test_sensor_grade_is_a_campaign_factor_paired_by_seed(tmp_path: Path) -> None:
    """Two statistical campaigns of the same seed, one with the ideal unit and one with an
    MS9010: the same trials flown (mass, CG, the flight), each trial's unit drawn from its
    own seed (their errors differ trial to trial), the campaigns stored apart."""
    db = ResultsDB(tmp_path / "r.sqlite")
    nom = derive(Scenario(), {"sim.fly_past_obstacle_m": 0.0})
    opt = StatsOptions(trials=3)
    ideal = run_stats_campaign(nom, opt, db, seed=8, workers=1)
    mems = run_stats_campaign(
        derive(nom, {"prediction.sensor": "ms9010"}), opt, db, seed=8, workers=1
    )
    assert ideal.id != mems.id
    a, b = db.trials(ideal.id), db.trials(mems.id)
    assert [t["inputs"] for t in a] == [t["inputs"] for t in b]
    assert [t["outputs"]["x_vr_m"] for t in a] == [t["outputs"]["x_vr_m"] for t in b]
    shift = [
        t["outputs"]["x_tvv_m"] - u["outputs"]["x_tvv_m"]
        for t, u in zip(a, b, strict=True)
        if t["outputs"]["x_tvv_m"] is not None and u["outputs"]["x_tvv_m"] is not None
    ]
    assert len(shift) == 3 and len({round(s, 3) for s in shift}) == 3, shift


def test_campaign_lock_refuses_a_second_holder_in_the_same_process(tmp_path: Path) -> None:
    """Record locks do not exclude their own process: a second run of one campaign in it is
    refused too; another campaign is not; the side file is gone at the end."""
    db = tmp_path / "r.sqlite"
    with campaign_lock(db, "abc"):
        assert lock_path(db, "abc").read_text().strip() == str(os.getpid())
        busy = r"campaign abc in .*r\.sqlite: this process"
        with pytest.raises(CampaignBusyError, match=busy), campaign_lock(db, "abc"):
            pass
        with campaign_lock(db, "other"):
            pass
    assert list(tmp_path.iterdir()) == []
