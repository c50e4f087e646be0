"""The stand's own speed: its takeoff loop against a bare JSBSim loop on the same model, in the
same process (interleaved, so that the machine's drift does not bias the ratio); the live step
with an inertial unit against the ideal one; the live step in measured mode (the estimator on)
against ideal mode."""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from dynamics.inertial import InertialUnit, factory_unit
from dynamics.preflight import new_takeoff
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive
from services.session import FULL_SPEED_CHUNK, LiveRun


def bare_us_per_step(sc: Scenario, steps: int) -> float:
    """Wall time of a bare FGFDMExec.run() loop on the scenario's model (full thrust roll), us/step."""
    sim = new_takeoff(sc)  # same model, same set-up, then a bare loop
    fdm = sim.model.fdm
    for i in range(sim.at.engines):
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = 1.0
    fdm["fcs/left-brake-cmd-norm"] = 0.0
    fdm["fcs/right-brake-cmd-norm"] = 0.0
    run = fdm.run
    t0 = time.perf_counter()
    for _ in range(steps):
        run()
    return (time.perf_counter() - t0) / steps * 1e6


def run_bench(sc: Scenario, repeats: int = 5) -> dict[str, Any]:
    """Best-of-N figures, stand and bare loop interleaved: realtime factor, us/step, ratio.

    The machine's speed drifts by tens of percent between seconds here; interleaving the
    two measurements and taking each one's minimum keeps the ratio honest.
    """
    best_wall = float("inf")
    best_bare = float("inf")
    steps = 0
    sim_time = 0.0
    ratios = []
    for _ in range(max(1, repeats)):
        sim = new_takeoff(sc)
        sim.run()
        if sim.wall_time_s < best_wall:
            best_wall = sim.wall_time_s
            steps = sim.steps
            sim_time = float(sim.summary()["sim_time_s"])
        bare_i = bare_us_per_step(sc, min(sim.steps, 8000))
        best_bare = min(best_bare, bare_i)
        ratios.append(sim.wall_time_s / max(sim.steps, 1) * 1e6 / bare_i)
    stand = best_wall / max(steps, 1) * 1e6
    return {
        "scenario": sc.name,
        "sim_time_s": round(sim_time, 3),
        "steps": steps,
        "wall_time_s": round(best_wall, 4),
        "realtime_factor": round(sim_time / best_wall, 1),
        "stand_us_per_step": round(stand, 2),
        "bare_jsbsim_us_per_step": round(best_bare, 2),
        # the median of back-to-back pairs: robust to the machine's drift
        "ratio_to_bare_jsbsim": round(float(statistics.median(ratios)), 3),
        "ratio_of_best_times": round(stand / best_bare, 3),
        "control_rate_hz": round(1.0 / (sc.sim.dt_s * sc.sim.control_every), 1),
        "record_rate_hz": round(1.0 / sc.sim.record_interval_s, 1),
        "model_rate_hz": round(1.0 / sc.sim.dt_s, 1),
        "repeats": repeats,
    }


def live_us_per_step(sc: Scenario) -> tuple[float, int]:
    """Wall time of one live run at full speed: the simulation, the inertial unit and the
    monitor fed slice by slice as the session feeds them, and the assessment at the end,
    us per model step, and the steps."""
    run = LiveRun(sc)
    t0 = time.perf_counter()
    while run.advance(FULL_SPEED_CHUNK):
        pass
    wall = time.perf_counter() - t0
    if run.error is not None:
        raise RuntimeError(f"the live run failed: {run.error}")
    return wall / max(run.sim.steps, 1) * 1e6, run.sim.steps


def sensor_bench(sc: Scenario, grade: str = "ms9010", repeats: int = 5) -> dict[str, Any]:
    """The live step with the inertial unit of this grade against the ideal one, best of N
    each, interleaved; the factory calibration (once per unit, cached) outside the timing."""
    unit_sc = derive(sc, {"prediction.sensor": grade})
    factory_unit(grade, unit_sc.sim.seed)
    best = {"ideal": float("inf"), grade: float("inf")}
    ratios = []
    for _ in range(max(1, repeats)):
        ideal, _ = live_us_per_step(derive(sc, {"prediction.sensor": "ideal"}))
        unit, _ = live_us_per_step(unit_sc)
        best["ideal"] = min(best["ideal"], ideal)
        best[grade] = min(best[grade], unit)
        ratios.append(unit / ideal)
    standing = InertialUnit(unit_sc)
    t0 = time.perf_counter()
    standing.power_up(np.array([1.0, 0.0, 0.0, 0.0]), 0.0)
    power_up_ms = (time.perf_counter() - t0) * 1e3
    return {
        "live_us_per_step_ideal": round(best["ideal"], 2),
        f"live_us_per_step_{grade}": round(best[grade], 2),
        "sensor_ratio_to_ideal": round(float(statistics.median(ratios)), 3),
        "sensor_ratio_of_best_times": round(best[grade] / best["ideal"], 3),
        # once per run, standing before the roll (outside the step): the unit read over the
        # standing time, its zero correction and levelling
        "sensor_power_up_ms": round(power_up_ms, 2),
    }


def navigation_bench(sc: Scenario, repeats: int = 5) -> dict[str, Any]:
    """The live step with the monitor in measured mode (the MS9010 unit, the air data, the
    satellite receiver and the estimator inside the timed loop) against ideal mode with the
    same unit and against everything ideal, best of N each, interleaved."""
    ideal = derive(sc, {"prediction.sensor": "ideal"})
    unit = derive(sc, {"prediction.sensor": "ms9010"})
    measured = derive(unit, {"prediction.navigation.mode": "measured"})
    factory_unit("ms9010", unit.sim.seed)
    best = {"ideal": float("inf"), "unit": float("inf"), "measured": float("inf")}
    to_ideal, to_unit = [], []
    for _ in range(max(1, repeats)):
        i, _n = live_us_per_step(ideal)
        u, _n = live_us_per_step(unit)
        m, _n = live_us_per_step(measured)
        best = {
            "ideal": min(best["ideal"], i),
            "unit": min(best["unit"], u),
            "measured": min(best["measured"], m),
        }
        to_ideal.append(m / i)
        to_unit.append(m / u)
    return {
        "live_us_per_step_measured": round(best["measured"], 2),
        "navigation_ratio_to_ideal": round(float(statistics.median(to_ideal)), 3),
        # the estimator's own share: measured mode against ideal mode with the same unit
        "navigation_ratio_to_unit": round(float(statistics.median(to_unit)), 3),
    }
