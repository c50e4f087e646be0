"""The takeoff data card: balanced-field V1, TOD, ASD and the limiting factor, from the model.

For a V1 candidate (CAS) the card flies, in the full model, with the scenario's procedure:
- accelerate-go: the critical engine (1) fails at V1 (VEF = V1: about a second of margin
  against CS 25.107's VEF), the crew continues; distance to 35 ft (CS 25.111/113);
- accelerate-stop: the engine fails at V1 and the crew's first action is at V1 (no delay);
  idle, maximum braking, spoilers, no reverse; plus 2 s at V1 (CS 25.109(a)(1));
- all engines to 35 ft, times 1.15 (CS 25.113(a)(2)).
Three candidates between VMCG and VR are flown and the distances interpolated (quadratic in
V1, both are smooth and monotone there); V1 is where the margins to the declared distances
are equal: ASDA - ASD(V1) = TODA - TOD(V1), capped at VR and floored at VMCG (balanced
field when TODA = ASDA). The mean braking deceleration of the stop runs is kept for the
monitor's accelerate-stop prediction. The card is computed for the reported conditions: the
mean wind, no gusts or turbulence.
"""

from __future__ import annotations

import functools
import json
from typing import Any

import numpy as np

from dynamics.scenario import Scenario
from dynamics.scenario_input import derive, scenario_from_dict
from dynamics.takeoff import TakeoffSim
from dynamics.takeoff_data import STOP_ALLOWANCE_S, DataCard, book_data
from dynamics.units import KMH_MPS


def _fly(sc: Scenario) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Fly one card run (ended at 35 ft, or when stopped): its summary and series."""
    sim = TakeoffSim(sc, book_data(sc))
    sim.stop_at = "35ft" if not sc.reject.enabled else None
    sim.run()
    return sim.summary(), sim.series


def _engine_out_at(sc: Scenario, v1_kmh: float, reject: bool) -> Scenario:
    """The scenario with engine 1 failing at V1; the crew rejects at once, or continues."""
    changes: dict[str, Any] = {
        "procedure.v1_kmh": v1_kmh,
        "failure.engine": 1,
        "failure.at_speed_kmh": v1_kmh,
        "failure.at_time_s": None,
        "failure.at_position_m": None,
        "failure.at_v1": False,
        "reject.enabled": reject,
    }
    if reject:
        changes.update(
            {
                "reject.trigger": "failure",
                "reject.recognition_delay_s": 0.0,
                "reject.above_v1": True,
            }
        )
    return derive(sc, changes)


def _go_distance(sc: Scenario, v1_kmh: float) -> float | None:
    """Accelerate-go: engine out at V1, continued; distance to 35 ft, m."""
    return _fly(_engine_out_at(sc, v1_kmh, reject=False))[0]["x_35ft_m"]


def _stop_distance(sc: Scenario, v1_kmh: float) -> tuple[float | None, float | None]:
    """Accelerate-stop at V1 (with the 2 s allowance), m, and the mean braking deceleration, m/s^2."""
    s, _ = _fly(_engine_out_at(sc, v1_kmh, reject=True))
    ev = {e["name"]: e for e in s["events"]}
    if "stopped" not in ev or "reject" not in ev:
        return None, None
    v_gs = ev["reject"]["cas_mps"]  # at V1, close to the ground speed in still air
    d_stop = ev["stopped"]["x_m"] - ev["reject"]["x_m"]
    decel = v_gs * v_gs / (2.0 * d_stop) if d_stop > 0 else None
    return ev["stopped"]["x_m"] + STOP_ALLOWANCE_S * v_gs, decel


def _aeo_distance(
    sc: Scenario, v1_kmh: float
) -> tuple[float | None, tuple[tuple[float, float], ...]]:
    """1.15 x the all-engine distance to 35 ft, and the n_x(V) the roll shows on the way."""
    s, ser = _fly(
        derive(
            sc,
            {
                "procedure.v1_kmh": v1_kmh,
                "failure.engine": 0,
                "failure.at_v1": False,
                "failure.at_time_s": None,
                "failure.at_speed_kmh": None,
                "failure.at_position_m": None,
                "reject.enabled": False,
            },
        )
    )
    ts = next((e["t_s"] for e in s["events"] if e["name"] == "thrust_set"), 0.0)
    t_vr = next((e["t_s"] for e in s["events"] if e["name"] == "vr"), float("inf"))
    m = (ser["t_s"] >= ts) & (ser["t_s"] <= t_vr) & (ser["wow_main"] > 0.5)
    v, n = ser["tas_mps"][m], ser["nx"][m]
    prof: tuple[tuple[float, float], ...] = ()
    if len(v) > 4:
        grid = np.linspace(float(v.min()), float(v.max()), 24)
        prof = tuple((float(g), float(np.interp(g, v, n))) for g in grid)
    return (None if s["x_35ft_m"] is None else 1.15 * s["x_35ft_m"]), prof


def _interp_root(v: np.ndarray, f: np.ndarray) -> float | None:
    """Root of a quadratic through three points inside [v0, v2], or None."""
    coef = np.polyfit(v, f, 2)
    roots = [
        r.real
        for r in np.roots(coef)
        if abs(r.imag) < 1e-9 and v[0] - 1e-6 <= r.real <= v[-1] + 1e-6
    ]
    return float(roots[0]) if roots else None


def compute_card(
    sc: Scenario, vr_mps: float, v2_mps: float, vmcg_mps: float, toda: float, asda: float
) -> DataCard:
    """The balanced-field card for a scenario whose VR, V2 and VMCG are known (CAS).

    The card's runs fly on an unbounded runway; the declared distances (from brake release)
    only enter the comparison.
    """
    lo = min(vmcg_mps, vr_mps)
    cands = np.array([lo, 0.5 * (lo + vr_mps), vr_mps])
    if cands[-1] - cands[0] < 0.5:
        cands = np.array([vr_mps - 1.0, vr_mps - 0.5, vr_mps])
    kmh = cands / KMH_MPS
    aeo, prof = _aeo_distance(sc, float(kmh[-1]))
    go = [_go_distance(sc, float(k)) for k in kmh]
    stops = [_stop_distance(sc, float(k)) for k in kmh]
    asd = [x[0] for x in stops]
    decels = [x[1] for x in stops if x[1] is not None]
    decel = float(np.mean(decels)) if decels else None
    if any(g is None for g in go) or any(s is None for s in asd):
        # an engine-out continuation that never reaches 35 ft, or a stop that never ends
        v1 = vr_mps
        return DataCard(
            v1,
            vr_mps,
            v2_mps,
            vmcg_mps,
            "VR (engine-out go not possible)",
            None,
            aeo,
            None,
            None,
            toda,
            asda,
            "engine-out climb",
            decel,
            False,
            prof,
        )
    go_a = np.array(go, dtype=float)
    asd_a = np.array(asd, dtype=float)
    tod_a = np.maximum(go_a, aeo if aeo is not None else 0.0)
    margin = (asda - asd_a) - (toda - tod_a)  # falls as V1 rises; zero at the balanced V1
    if margin[0] <= 0.0:
        v1, rule = float(cands[0]), "VMCG floor"
    elif margin[-1] >= 0.0:
        v1, rule = float(cands[-1]), "VR cap"
    else:
        root = _interp_root(cands, margin)
        v1, rule = (float(root), "balanced") if root is not None else (float(cands[-1]), "VR cap")
    tod_oei = float(np.polyval(np.polyfit(cands, go_a, 2), v1))
    asd_v1 = float(np.polyval(np.polyfit(cands, asd_a, 2), v1))
    tod = max(tod_oei, aeo or 0.0)
    feasible = tod <= toda and asd_v1 <= asda
    if not feasible:
        limiting = "TODA" if tod - toda >= asd_v1 - asda else "ASDA"
    else:
        limiting = {"VMCG floor": "VMCG", "VR cap": "VR"}.get(rule, "balanced (TODA/ASDA)")
        if rule == "balanced" and aeo is not None and aeo >= tod_oei:
            limiting = "all-engine distance (1.15 x)"
    return DataCard(
        v1,
        vr_mps,
        v2_mps,
        vmcg_mps,
        rule,
        tod,
        aeo,
        tod_oei,
        asd_v1,
        toda,
        asda,
        limiting,
        decel,
        feasible,
        prof,
    )


CALM = {"turbulence": "none", "turbulence_seed": 1, "gust_mps": 0.0, "gust_until_m": None}
"""The card is the crew's: computed for the reported mean wind, without the gusts to come."""


def _card_key(sc: Scenario) -> str:
    d = sc.model_dump(mode="json")
    for k in (
        "name",
        "description",
        "failure",
        "reject",
        "prediction",
        "obstacle",
        "random",
        "expect",
    ):
        d.pop(k, None)
    d["procedure"].pop("v1_kmh", None)
    d["weather"].update(CALM)
    d["sim"]["seed"] = 0  # the accelerometer's: the card's runs do not read it
    return json.dumps(d, sort_keys=True)


@functools.lru_cache(maxsize=256)
def _card_cached(key: str, vr_mps: float, v2_mps: float, vmcg_mps: float) -> DataCard:
    data = json.loads(key)
    probe = scenario_from_dict(data)
    toda, asda = probe.airfield.toda_eff_m, probe.airfield.asda_eff_m
    data["obstacle"] = {"height_m": 0.0, "distance_m": 10.0}
    data["sim"]["energy_cap_m"] = 0.0
    data["airfield"].update(
        runway_length_m=6000.0, toda_m=None, asda_m=None, lineup_allowance_m=0.0
    )
    data["sim"]["max_time_s"] = 200.0
    return compute_card(scenario_from_dict(data), vr_mps, v2_mps, vmcg_mps, toda, asda)


def data_card(sc: Scenario, vr_mps: float, v2_mps: float, vmcg_mps: float) -> DataCard:
    """The card of a scenario (cached on what matters for it)."""
    return _card_cached(_card_key(sc), round(vr_mps, 6), round(v2_mps, 6), round(vmcg_mps, 6))
