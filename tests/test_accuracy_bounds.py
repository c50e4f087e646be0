"""The held-out accuracy bounds this version reaches (issue 13; the note gives the measured
values and the bounds it does not reach yet): Table 1 within 5 m, light turbulence spread
within 25 m per case at 400 seeds, and no false NO-GO in 1000 takeoffs of the statistical
test in light turbulence."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from dynamics.scenario_input import derive, load_scenario
from services.accuracy import HELDOUT_DIR, fly
from services.results import ResultsDB
from services.stats_campaign import StatsOptions, run_stats_campaign, stats_summary
from services.table1 import table1

ROOT = Path(__file__).resolve().parent.parent


def test_table1_within_5_m() -> None:
    """Calm, sea level, held out: every scored Table-1 row within 5 m (4.1 m measured)."""
    refs = [f"table1_{m:03d}t_{s}" for m in (70, 90, 105) for s in ("comfortable", "energetic")]
    rows = table1([load_scenario(ROOT / "scenarios" / f"{r}.toml") for r in refs])
    errors = [r["error_m"] for r in rows if r["error_m"] is not None]
    assert len(errors) == 5
    assert max(abs(e) for e in errors) <= 5.0, errors


def test_light_turbulence_spread_per_case_and_no_false_nogo() -> None:
    """Gust sigma 1 m/s, 400 seeds per case: the error's standard deviation within 25 m in
    every case (14.5-22.5 m measured), and no NO-GO before V1 in a takeoff that clears."""
    cases = sorted(HELDOUT_DIR.glob("light_*.toml"))
    jobs = [(str(c), seed, False) for c in cases for seed in range(1, 401)]
    with ProcessPoolExecutor() as ex:
        trials = list(ex.map(fly, jobs, chunksize=8))
    assert not [t for t in trials if "error" in t]
    assert sum(t["false_nogo"] for t in trials) == 0
    for c in cases:
        e = [
            t["tvv_error_m"] for t in trials if t["case"] == c.stem and t["tvv_error_m"] is not None
        ]
        if c.stem == "light_070t_energetic":  # possible from the start: not scored
            assert e == []
            continue
        assert len(e) >= 390, (c.stem, len(e))
        assert np.std(e, ddof=1) <= 25.0, (c.stem, np.std(e, ddof=1))


def test_the_statistical_test_in_light_turbulence_says_no_false_nogo(tmp_path: Path) -> None:
    """1000 takeoffs of the paper's statistical test with gusts of sigma 1 m/s: no false NO-GO."""
    sc = derive(
        load_scenario(ROOT / "scenarios" / "table1_105t_comfortable.toml"),
        {"random.gust_mps": {"sigma": 1.0, "kind": "normal"}},
    )
    db = ResultsDB(tmp_path / "r.sqlite")
    camp = run_stats_campaign(sc, StatsOptions(trials=1000), db, seed=13)
    out = stats_summary(db, camp)
    assert out["stored"] == 1000 and out["failed"] == 0
    assert out["false_nogo"] == 0
