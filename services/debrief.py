"""The debrief of one takeoff: what the pilot (trainee or automation) did and what it gave.

A pure function of a run's assessed summary and series (`services.takeoff_run.assess`): the rotation
speed against VR, where the takeoff became possible (the monitor's X_TVV and the true
decision point), the decision taken (continue or reject) and when, what the advisory said at
that moment, and the outcome; plus short sentences for the trainee (`debrief_lines`: kt and m
by default, a browser's units in the stand; SI inside).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from dynamics.pilot import Phase
from dynamics.recording import PHASE_CODES
from dynamics.units import KT_MPS
from predictors.advisory import (
    ADVISORY_TEXT,
    GO,
    GO_COMMITTED,
    GO_ENERGY_SHORT,
    NO_GO,
    NO_GO_DEFICIT,
)
from services.end_state import PHRASE, EndState

ON_SPEED_BAND_KT = 3.0
"""A rotation within this many knots of VR is on speed, kt."""
AT_V1_BAND_KT = 0.5
"""A decision within this many knots of V1 counts as at V1, kt."""

OUTCOME_TEXT = {
    **PHRASE,
    "rejected_stopped": "rejected takeoff, stopped on the runway",
}
"""Plain words for the outcomes of dynamics.recording.OUTCOMES (without a run's end state)."""


def _kt(v_mps: float) -> float:
    return v_mps / KT_MPS


def _first(events: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """First event of each name."""
    out: dict[str, dict[str, Any]] = {}
    for e in events:
        out.setdefault(str(e["name"]), e)
    return out


def _moment(e: dict[str, Any]) -> dict[str, float]:
    return {"t_s": float(e["t_s"]), "x_m": float(e["x_m"]), "cas_mps": float(e["cas_mps"])}


def _sample_at(series: dict[str, np.ndarray], t_s: float, before: bool = False) -> int | None:
    """Index of the last recorded sample at or before t_s (strictly before: before=True), or None."""
    t = series.get("t_s")
    if t is None or len(t) == 0:
        return None
    if before:  # what the pilot saw when deciding: the sample before the moment itself
        i = int(np.searchsorted(t, t_s - 1e-3, side="left")) - 1
    else:
        i = int(np.searchsorted(t, t_s + 1e-3, side="right")) - 1  # events are rounded to 0.1 ms
    return i if i >= 0 else None


def _rotation(
    ev: dict[str, dict[str, Any]], series: dict[str, np.ndarray], vr_mps: float, manual: bool
) -> dict[str, Any] | None:
    """When and at what speed the rotation started, against VR (SI and kt)."""
    e = ev.get("trainee_rotate") or ev.get("rotate")
    if e is not None:
        m = _moment(e)
    else:  # summaries without a rotate event: the first sample in the rotate phase
        ph = series.get("phase")
        if ph is None or not np.any(ph == PHASE_CODES[Phase.ROTATE]):
            return None
        i = int(np.argmax(ph == PHASE_CODES[Phase.ROTATE]))
        m = {k: float(series[k][i]) for k in ("t_s", "x_m", "cas_mps")}
    d = m["cas_mps"] - vr_mps
    d_kt = _kt(d)
    verdict = (
        "late" if d_kt > ON_SPEED_BAND_KT else "early" if d_kt < -ON_SPEED_BAND_KT else "on speed"
    )
    return {
        "by": "trainee" if manual else "automation",
        **m,
        "vr_mps": vr_mps,
        "delta_mps": d,
        "delta_kt": d_kt,
        "verdict": verdict,
    }


def _advisory_at(series: dict[str, np.ndarray], t_s: float) -> dict[str, Any]:
    """The advisory (code, text), runway reserve and stop margin (m) shown just before t_s.

    The last sample before the decision, as the run's own `advisory_at_v1` takes it: at the V1
    sample itself the advisory has already turned to its past-V1 form.
    """
    i = _sample_at(series, t_s, before=True)
    out: dict[str, Any] = {"code": None, "text": None, "l_res_m": None, "stop_margin_m": None}
    if i is None or "advisory" not in series:
        return out
    code = int(series["advisory"][i])
    out["code"] = code
    out["text"] = ADVISORY_TEXT.get(code)
    for key, col in (("l_res_m", "l_res_corr_m"), ("stop_margin_m", "stop_margin_m")):
        if col in series and math.isfinite(float(series[col][i])):
            out[key] = float(series[col][i])
    return out


def _decision(
    ev: dict[str, dict[str, Any]],
    series: dict[str, np.ndarray],
    v1_mps: float,
    rotation: dict[str, Any] | None,
    manual: bool,
) -> dict[str, Any]:
    """The decision (continue or reject), its moment against V1 and the advisory then."""
    none: dict[str, Any] = {
        "kind": None,
        "by": None,
        "t_s": None,
        "x_m": None,
        "cas_mps": None,
        "v1_mps": v1_mps,
        "delta_v1_kt": None,
        "relative_to_v1": None,
        "advisory": _advisory_at({}, 0.0),
        "advisory_agrees": None,
    }
    rej = ev.get("trainee_reject") or ev.get("reject")
    if rej is not None:
        kind = "reject"
        by = "trainee" if "trainee_reject" in ev else "automation"
        m = _moment(rej)
    else:
        # continuing: committed at V1, or earlier by rotating before it
        cands = [_moment(ev["v1"])] if "v1" in ev else []
        if rotation is not None:
            cands.append({k: float(rotation[k]) for k in ("t_s", "x_m", "cas_mps")})
        if not cands and "liftoff" in ev:
            cands.append(_moment(ev["liftoff"]))
        if not cands:
            return none
        kind = "continue"
        by = "trainee" if manual else "automation"
        m = min(cands, key=lambda c: c["t_s"])
    d_kt = _kt(m["cas_mps"] - v1_mps)
    rel = "at V1" if abs(d_kt) <= AT_V1_BAND_KT else "before V1" if d_kt < 0 else "after V1"
    adv = _advisory_at(series, m["t_s"])
    code = adv["code"]
    if code in (NO_GO, NO_GO_DEFICIT):
        agrees: bool | None = kind == "reject"
    elif code in (GO, GO_COMMITTED, GO_ENERGY_SHORT):
        agrees = kind == "continue"
    else:
        agrees = None
    return {
        "kind": kind,
        "by": by,
        **m,
        "v1_mps": v1_mps,
        "delta_v1_kt": d_kt,
        "relative_to_v1": rel,
        "advisory": adv,
        "advisory_agrees": agrees,
    }


def kt_text(v_mps: float) -> str:
    """A speed in whole knots, from m/s: the debrief's lines by default."""
    return f"{_kt(v_mps):.0f} kt"


def m_text(x_m: float) -> str:
    """A distance in whole metres: the debrief's lines by default."""
    return f"{x_m:.0f} m"


def debrief_lines(
    d: dict[str, Any],
    speed: Callable[[float], str] = kt_text,
    length: Callable[[float], str] = m_text,
) -> list[str]:
    """Short sentences for the trainee from a debrief (`debrief`), speeds (m/s) and
    distances (m) written by speed and length: kt and m by default, a browser's units there."""
    you = d["manual"]
    lines: list[str] = []
    outcome = d["outcome"]
    end: EndState | None = d.get("end")
    if end is not None:  # the annunciator's words: who rejected, where it stopped
        lines.append(end.sentence(speed, length))
    else:
        lines.append(f"Outcome: {OUTCOME_TEXT.get(str(outcome), str(outcome))}.")
    if not d["brake_released"]:
        lines.append(
            "The brakes were never released: "
            + ("the throttle never came above 10 %." if you else "the takeoff never started.")
        )
        return lines
    r = d["rotation"]
    if r is not None:
        who = "You" if r["by"] == "trainee" else "The automation"
        how = (
            "on speed"
            if r["verdict"] == "on speed"
            else f"{speed(abs(r['delta_mps']))} {r['verdict']}"
        )
        lines.append(
            f"{who} rotated at {speed(r['cas_mps'])}, {how} "
            f"(VR {speed(r['vr_mps'])}), at {length(r['x_m'])}."
        )
    elif d["decision"]["kind"] != "reject":
        lines.append("No rotation.")
    lo = d["liftoff"]
    if lo["x_m"] is not None:
        lines.append(f"Lift-off at {length(lo['x_m'])}, {speed(lo['cas_mps'])}.")
    p = d["possible"]
    if p["x_tvv_m"] is None:
        lines.append("The monitor never called the takeoff possible.")
    elif p["possible_from_start"]:
        lines.append("The monitor had the takeoff possible from the start of the roll.")
    else:
        lines.append(f"The monitor called the takeoff possible at {length(p['x_tvv_m'])}.")
    if p["x_dp_true_m"] is not None:
        lines.append(f"In truth it became possible at {length(p['x_dp_true_m'])}.")
    fail = d["engine_failure"]
    if fail is not None:
        lines.append(
            f"Engine failure at {speed(fail['cas_mps'])}, at {length(fail['x_m'])}, "
            f"t = {fail['t_s']:.1f} s."
        )
    dec = d["decision"]
    if dec["kind"] is not None:
        who = "You" if dec["by"] == "trainee" else "The automation"
        verb = "rejected" if dec["kind"] == "reject" else "continued"
        v1 = speed(dec["v1_mps"])
        when = (
            f"at V1 ({v1})"
            if dec["relative_to_v1"] == "at V1"
            else f"{speed(abs(dec['cas_mps'] - dec['v1_mps']))} {dec['relative_to_v1']} ({v1})"
        )
        lines.append(
            f"{who} {verb} at {speed(dec['cas_mps'])}, {when}, at {length(dec['x_m'])}, "
            f"t = {dec['t_s']:.1f} s."
        )
        text = dec["advisory"]["text"]
        if text is None or text == ADVISORY_TEXT[0]:
            lines.append("The advisory was not judging yet at that moment.")
        else:
            agree = {True: " - you agreed with it", False: " - you went against it"}.get(
                dec["advisory_agrees"], ""
            )
            lines.append(f"At that moment the advisory said {text}{agree}.")
    if dec["kind"] == "reject" and d["stopped_x_m"] is not None and end is None:
        lines.append(f"Stopped at {length(d['stopped_x_m'])}.")
    return lines


def debrief(
    summary: dict[str, Any], series: dict[str, np.ndarray], end: EndState | None = None
) -> dict[str, Any]:
    """Debrief of an assessed run (summary, series of assess; end: how it ended, for the
    outcome line in the annunciator's words): SI values, lines in kt and m (`debrief_lines`
    writes them in other units)."""
    events = list(summary.get("events") or [])
    ev = _first(events)
    manual = summary.get("pilot_mode") == "manual" or any(
        str(e["name"]).startswith("trainee_") for e in events
    )
    v1 = float(summary["v1_mps"])
    vr = float(summary["vr_mps"])
    rotation = _rotation(ev, series, vr, manual)
    lo = ev.get("liftoff")
    d: dict[str, Any] = {
        "manual": manual,
        "outcome": summary.get("outcome"),
        "outcome_reason": summary.get("outcome_reason"),
        "end": end,
        "v1_mps": v1,
        "vr_mps": vr,
        "rotation": rotation,
        "liftoff": {
            "x_m": float(lo["x_m"]) if lo else None,
            "cas_mps": float(lo["cas_mps"]) if lo else None,
        },
        "possible": {
            "x_tvv_m": summary.get("x_tvv_m"),
            "possible_from_start": bool(summary.get("possible_from_start")),
            "x_dp_true_m": summary.get("x_dp_true_m"),
            "truth_possible": summary.get("truth_possible"),
        },
        "engine_failure": _moment(ev["engine_failure"]) if "engine_failure" in ev else None,
        "decision": _decision(ev, series, v1, rotation, manual),
        "brake_released": "brake_release" in ev,
        "stopped_x_m": float(ev["stopped"]["x_m"]) if "stopped" in ev else None,
    }
    d["lines"] = debrief_lines(d)
    return d
