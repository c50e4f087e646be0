"""A statistical campaign written straight into a results file, no takeoff flown: chosen errors
whose old kurtosis test (|g2| > 1.96 standard errors of a normal sample) says "differs from
normal" while their bootstrap 95 % interval includes 0, and whose mean interval excludes 0."""

from __future__ import annotations

import numpy as np

from dynamics.scenario import Scenario
from services.results import Campaign, ResultsDB

TRIALS = 30
SEED = 7  # the campaign's seed, which seeds its bootstrap
ERRORS_M = np.round(np.random.default_rng(34).standard_t(3, TRIALS) * 3.0 + 1.5, 2)
"""The trials' X_TVV errors, m: heavy tails, 30 of them (a 30-bin histogram is a comb)."""


def synthetic_campaign(db: ResultsDB, cid: str = "feedc0ffee-synthetic") -> Campaign:
    """Store a 30-trial statistical campaign of ERRORS_M; return its header."""
    camp = db.open_campaign(
        Campaign(
            id=cid,
            kind="stats",
            created_utc="2025-01-01T00:00:00",
            scenario_name="synthetic",
            scenario_hash="0" * 64,
            scenario_json=Scenario().model_dump_json(),
            options={"trials": TRIALS, "mass_3sigma_pct": 5.0, "cg_3sigma_pct": 10.0},
            seed=SEED,
            trials=TRIALS,
            code_version="test",
        )
    )
    for i, e in enumerate(ERRORS_M):
        db.record(
            camp,
            i,
            {
                "seed": i,
                "status": "ok",
                "inputs": {"mass.gross_kg": 90000.0 + 100.0 * i, "mass.cg_mac": 0.35},
                "outputs": {"tvv_error_m": float(e), "outcome": "cleared"},
                "wall_s": 0.1,
            },
        )
    return camp
