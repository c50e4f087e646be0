"""`python -m app table1`: the paper's Table 1 rerun on our model, beside the paper's figures."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from typing import Any

from dynamics.scenario import Scenario
from services.takeoff_run import run_scenario

PAPER_TABLE1 = [
    # mass t, style, X_V1, X_TVV, lead, error (paper's Table 1)
    (70, "comfortable", 1037.65, 752.36, 285.29, -0.81),
    (70, "energetic", 602.15, 154.05, 448.10, 2.87),
    (90, "comfortable", 1066.63, 909.27, 157.35, -0.78),
    (90, "energetic", 784.36, 133.18, 651.18, 0.37),
    (105, "comfortable", 1268.55, 1213.41, 55.14, -5.42),
    (105, "energetic", 1201.15, 957.15, 244.00, -0.23),
]


def table1(scenarios: list[Scenario]) -> list[dict[str, Any]]:
    """Rerun the paper's Table 1 on our model, rows beside the paper's figures."""
    with ProcessPoolExecutor() as ex:
        results = list(ex.map(run_scenario, scenarios))
    rows = []
    for sc, r in zip(scenarios, results, strict=True):
        s = r.summary
        mass_t = round(sc.mass.gross_kg / 1000.0)
        paper = next(
            (p for p in PAPER_TABLE1 if p[0] == mass_t and p[1] == sc.procedure.style), None
        )
        rows.append(
            {
                "mass_t": mass_t,
                "style": sc.procedure.style,
                "x_v1_m": s["x_v1_m"],
                "x_tvv_m": s["x_tvv_m"],
                "x_dp_true_m": s["x_dp_true_m"],
                "lead_m": s["lead_m"],
                "lead_true_m": s["lead_true_m"],
                "error_m": s["tvv_error_m"],
                "possible_from_start": s["possible_from_start"],
                "truth_possible_from_start": s["truth_possible_from_start"],
                "correction": s["correction"],
                "outcome": s["outcome"],
                "paper": None
                if paper is None
                else {
                    "x_v1_m": paper[2],
                    "x_tvv_m": paper[3],
                    "lead_m": paper[4],
                    "error_m": paper[5],
                },
            }
        )
    return rows
