"""The held-out accuracy bounds this version reaches (issue 13; the note gives the measured
values and the bounds it does not reach yet): Table 1 within 5 m, light turbulence spread
within 25 m per case at 400 seeds, moderate within 50 m at 200, and no false NO-GO in 1000
takeoffs of the statistical test in light turbulence. Hot and high, winds and the engine
failure's call: tests/test_climb_out.py."""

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
    """Calm, sea level, held out: every scored Table-1 row within 5 m (1.2 m measured; 4.1 m
    with the fitted climb-out)."""
    refs = [f"table1_{m:03d}t_{s}" for m in (70, 90, 105) for s in ("comfortable", "energetic")]
    rows = table1([load_scenario(ROOT / "scenarios" / f"{r}.toml") for r in refs])
    errors = [r["error_m"] for r in rows if r["error_m"] is not None]
    assert len(errors) == 5
    assert max(abs(e) for e in errors) <= 5.0, errors


def _spread_per_case(prefix: str, seeds: int, least_scored: int) -> dict[str, float]:
    """Fly every held-out case of a turbulence level over its seeds: no trial fails, no false
    NO-GO, every scored case has least_scored trials scored; the error's σ per case, m."""
    cases = sorted(HELDOUT_DIR.glob(f"{prefix}_*.toml"))
    jobs = [(str(c), seed, False) for c in cases for seed in range(1, seeds + 1)]
    with ProcessPoolExecutor() as ex:
        trials = list(ex.map(fly, jobs, chunksize=8))
    assert not [t for t in trials if "error" in t]
    assert sum(t["false_nogo"] for t in trials) == 0
    out = {}
    for c in cases:
        e = [
            t["tvv_error_m"] for t in trials if t["case"] == c.stem and t["tvv_error_m"] is not None
        ]
        if c.stem.endswith("_070t_energetic"):  # possible from the start: not scored
            assert e == []
            continue
        assert len(e) >= least_scored, (c.stem, len(e))
        out[c.stem] = float(np.std(e, ddof=1))
    return out


def test_light_turbulence_spread_per_case_and_no_false_nogo() -> None:
    """Gust sigma 1 m/s, 400 seeds per case: the error's standard deviation within 25 m in
    every case (4.5-16.5 m measured; 14.5-22.5 m with the fitted climb-out and n_x along the
    gusty air velocity), and no NO-GO before V1 in a takeoff that clears."""
    spread = _spread_per_case("light", 400, 390)
    assert len(spread) == 5 and max(spread.values()) <= 25.0, spread


def test_moderate_turbulence_spread_per_case_and_no_false_nogo() -> None:
    """Gust sigma 2 m/s, 200 seeds per case: the error's standard deviation within 50 m in
    every case (6.4-29.8 m measured; up to 59 m before), and no false NO-GO."""
    spread = _spread_per_case("moderate", 200, 180)
    assert len(spread) == 5 and max(spread.values()) <= 50.0, spread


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
