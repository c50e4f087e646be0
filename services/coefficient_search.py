"""The coefficient searches the operator starts on a draft scenario: the energy control's
gains (`tune-energy` on the scenario itself) and the monitor's correction (`calibrate` on the
shipped calibration runs of its aircraft and procedure, scored on the Table-1 cases). Each
gives the scenario changes that carry its result, and a sentence saying what it found."""

from __future__ import annotations

from typing import Any

from dynamics.scenario import Scenario
from services.calibrate import calibrate
from services.energy_tuning import tune
from services.library import CALIBRATION_DIR, SCENARIOS_DIR, ScenarioLibrary

SearchResult = tuple[dict[str, Any], str]
"""Dotted scenario changes and a sentence for the operator."""


def search_energy_gains(sc: Scenario, max_evals: int) -> SearchResult:
    """Kh, Kv and the other tuned gains of the energy control, searched on this scenario."""
    res = tune([sc], [], max_evals=max_evals)
    opt = res["optimum"]
    text = (
        f"tune-energy: cost {res['cost_tuning_defaults']} -> {res['cost_tuning_optimum']} "
        f"in {res['evaluations']} flights; gains {opt} set in the panel"
    )
    return {f"energy_control.{k}": v for k, v in opt.items()}, text


def fit_correction(sc: Scenario, library: ScenarioLibrary | None = None) -> SearchResult:
    """The scenario's correction fitted as the project calibrates: on the calibration runs of
    its aircraft and procedure, scored on the Table-1 cases (never fitted on)."""
    lib = library or ScenarioLibrary()
    cal = lib.fitting_set(CALIBRATION_DIR, sc.aircraft, sc.procedure.style)
    if len(cal) < 2:
        raise ValueError(
            f"no calibration runs for {sc.aircraft}/{sc.procedure.style} in scenarios/calibration"
        )
    kind = sc.prediction.correction or "energy"
    hold = lib.fitting_set(SCENARIOS_DIR, sc.aircraft, sc.procedure.style, "table1_*.toml")
    out = calibrate(cal, hold, [kind])[0]
    coef = {k: float(v) for k, v in out["best_coefficients"].items()}
    row = out["corrections"][0]
    text = (
        f"calibrate ({kind}) on {len(cal)} runs, held out {len(hold)}: "
        f"held-out rms {row['held_out'].get('rms_m')} m; coefficients set in the panel"
    )
    return {"prediction.correction": kind, "prediction.coefficients": coef}, text
