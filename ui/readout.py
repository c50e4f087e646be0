"""The indicator's numbers as HTML for the panel: markers, reserve, advisory, callouts, outcome.

Readable without colour: the advisory is a word with a symbol, a reached point says REACHED.
Each value carries an element id and its SI value as a data attribute (for tests and tools).
"""

from __future__ import annotations

import html
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from dynamics.catalog import aircraft_type
from predictors.advisory import ADVISORY_TEXT, NO_GO, NO_GO_DEFICIT, NOT_JUDGING
from services.end_state import EndState, reject_word
from services.session import Frame
from ui.profile import COASTING_LABEL
from ui.scene import EXAGGERATION
from ui.units import System, fmt_length, fmt_speed, si_text

DISCLAIMER = (
    "Training and test stand: the aircraft is a stand-in model built from public figures, "
    "not certified performance data. Do not use for flight planning."
)


def _si(v: float | None) -> str:
    return "" if v is None or not math.isfinite(v) else f"{v:.3f}"


def _row(key: str, label: str, text: str, si: float | None = None, extra: str = "") -> str:
    return (
        f'<tr><td style="padding:1px 6px 1px 0">{html.escape(label)}</td>'
        f'<td id="ro-{key}" data-si="{_si(si)}" style="font-weight:600;text-align:right">'
        f"{html.escape(text)}{extra}</td></tr>"
    )


def _writers(system: System) -> tuple[Callable[[float], str], Callable[[float], str]]:
    """The speed and length writers of a display's units, for the end state's words."""
    return (lambda v: fmt_speed(v, system)), (lambda x: fmt_length(x, system))


def advisory_words(f: Frame, system: System) -> str:
    """The advisory as the box reads it: the monitor's text, "not judging: <why>" when it
    says nothing; on a reject its NO-GO without the acceleration check's words (the
    braking itself is below the card: the stop is the pilot's or the automation's)."""
    if f.advisory == ADVISORY_TEXT[NOT_JUDGING]:
        why = si_text(f.judging_note, system)
        return f"not judging: {why}" if why else "not judging"
    if f.rejected_by and f.advisory == ADVISORY_TEXT[NO_GO_DEFICIT]:
        return ADVISORY_TEXT[NO_GO]
    return f.advisory


END_STYLE = {
    "ok": ("&#x2714;", "#2e7d32"),  # heavy check
    "stopped": ("&#x25A0;", "#1565c0"),  # black square: at rest
    "none": ("&#x2014;", "#616161"),
    "bad": ("&#x2716;", "#c62828"),  # heavy X
}
"""The end state's symbol and colour by severity (services.end_state.EndState.severity)."""


def _box(
    element: str, data: str, bg: str, head: str, sym: str, second: str, outcome: str = ""
) -> str:
    end = f' data-outcome="{html.escape(outcome)}"' if outcome else ""
    line2 = (
        f"<div id='{element}-second' style='font-size:0.7em;font-weight:400'>"
        f"{html.escape(second)}</div>"
        if second
        else ""
    )
    return (
        f'<div id="{element}" data-advisory="{html.escape(data)}"{end} '
        f'style="background:{bg};color:#fff;font-size:1.25em;font-weight:700;'
        f'padding:4px 8px;border-radius:4px;margin:2px 0">'
        f"<span id='{element}-head'>{html.escape(head)}</span> "
        f"<span style='font-size:0.8em'>{sym}</span>{line2}</div>"
    )


@dataclass(frozen=True)
class Annunciation:
    """What the annunciator says at one moment: its headline, symbol (HTML entity), colour,
    second line, the monitor's advisory it stands for and the run's outcome once ended."""

    head: str
    symbol: str
    background: str
    second: str
    advisory: str
    outcome: str = ""

    def as_dict(self) -> dict[str, str]:
        """The annunciation for a page (the symbol as its character, not an entity)."""
        return {
            "head": self.head,
            "sym": html.unescape(self.symbol),
            "bg": self.background,
            "second": self.second,
            "outcome": self.outcome,
        }


def annunciation(f: Frame, system: System, end: EndState | None = None) -> Annunciation:
    """The annunciator's words for a frame: the GO / NO-GO advisory (a word and a symbol,
    colour only as a second cue, "not judging: <why>"); on a reject who rejected, the advisory
    beneath; once the run has ended the end state in words (end), the last advisory second."""
    if end is not None:
        sym, bg = END_STYLE[end.severity]
        return Annunciation(
            end.text(*_writers(system)),
            sym,
            bg,
            f"advisory at the end: {advisory_words(f, system)}",
            f.advisory,
            end.outcome,
        )
    words = advisory_words(f, system)
    if f.rejected_by:
        head = reject_word(f.rejected_by, done=f.phase == "stopped")
        return Annunciation(head, "&#x2716; STOP", "#c62828", f"advisory: {words}", f.advisory)
    if words.startswith("NO-GO"):
        sym, bg = "&#x2716; STOP", "#c62828"  # heavy X
    elif words.startswith("GO") and "SHORT" in words:
        sym, bg = "&#x26A0; CONTINUE", "#ef6c00"  # warning sign
    elif words.startswith("GO"):
        sym, bg = "&#x2714; CONTINUE", "#2e7d32"  # heavy check
    else:
        sym, bg = "&#x2014;", "#616161"
    return Annunciation(words, sym, bg, "", f.advisory)


def advisory_block(
    f: Frame, system: System, end: EndState | None = None, element: str = "ro-advisory"
) -> str:
    """The annunciator as a block of the panel (`annunciation`'s words)."""
    a = annunciation(f, system, end)
    return _box(element, a.advisory, a.background, a.head, a.symbol, a.second, a.outcome)


def coasting_block(f: Frame, element_id: str = "ro-coasting") -> str:
    """The coasting cue, a block of its own under the advisory ("" while fixes come)."""
    if not f.coasting:
        return ""
    return (
        f'<div id="{element_id}" style="background:#ffb300;color:#000;font-weight:700;'
        'padding:3px 8px;border-radius:4px;margin:2px 0;border:2px dashed #000">'
        f"&#x26A0; {html.escape(COASTING_LABEL)}</div>"
    )


def card_block(
    verdict: str,
    notes: tuple[str, ...] | list[str],
    system: System,
    element_id: str = "ro-card",
) -> str:
    """The data card's word when it has one to say: the runway too short (or the engine-out
    takeoff not possible), or the reduced thrust given up for full thrust ("" otherwise); a
    word and a symbol, colour second; its notes' distances and speeds in the display units."""
    short = verdict not in ("feasible", "no card")
    if not short and not notes:
        return ""
    bg, fg = ("#c62828", "#fff") if short else ("#ffb300", "#000")
    title = (
        f"&#x26A0; {html.escape(verdict.upper())} (data card)" if short else "&#x26A0; data card"
    )
    lines = "".join(
        f"<div style='font-size:0.85em'>{html.escape(si_text(n, system))}</div>" for n in notes
    )
    return (
        f'<div id="{element_id}" data-verdict="{html.escape(verdict)}" style="background:{bg};'
        f'color:{fg};font-weight:700;padding:3px 8px;border-radius:4px;margin:2px 0">'
        f"{title}{lines}</div>"
    )


def readout_html(
    f: Frame | None,
    system: System,
    state: str,
    acceleration_text: str,
    speeds: dict[str, float] | None = None,
    replay: bool = False,
    card: tuple[str, tuple[str, ...]] = ("no card", ()),
    end: EndState | None = None,
) -> str:
    """The panel's live indicator numbers for one frame (see static_html for the rest); card:
    the takeoff data's verdict and notes (`TakeoffData.verdict`, `.notes`); end: how the run
    ended, once it has (the annunciator says it)."""
    parts = [f'<div id="ro" data-state="{state}" style="font-size:0.92em">']
    speed = "full speed" if acceleration_text == "max" else f"x{acceleration_text}"
    head = f"{state.upper()}" + (" (REPLAY)" if replay else "") + f" &middot; time {speed}"
    parts.append(f'<div id="ro-state" style="margin-bottom:2px">{head}</div>')
    parts.append(card_block(*card, system))
    if f is None:
        parts.append("<div>No run yet: press <b>Start takeoff</b>.</div>")
    else:
        parts.append(advisory_block(f, system, end))
        parts.append(coasting_block(f))
        if f.callouts:
            parts.append(
                f'<div id="ro-callout" style="font-weight:700;letter-spacing:0.05em">'
                f"&#x25B6; {html.escape(f.callouts[-1])}</div>"
            )
        rows = []
        if f.tvv_reached and f.x_tvv_m is not None:
            rows.append(
                _row(
                    "tvv",
                    "X_TVV (takeoff possible)",
                    f"{fmt_length(f.x_tvv_m, system)} REACHED",
                    f.x_tvv_m,
                )
            )
        else:
            pred = f.x_dp_pred_m if f.phase in ("hold", "roll") else None
            rows.append(
                _row(
                    "tvv",
                    "X_TVV (takeoff possible)",
                    f"{fmt_length(pred, system)} predicted" if pred is not None else "-",
                    None,
                )
            )
        ground = f.phase in ("hold", "roll")
        stopping = f.phase in ("reject", "stopped")
        for key, label, x in (
            ("xg_v1", "XG_V1 (V1 at)", f.xg_v1_m),
            ("xg_vr", "XG_Vr (Vr at)", f.xg_vr_m),
        ):
            rows.append(
                _row(
                    key,
                    label,
                    fmt_length(x, system) if ground else "-" if stopping else "passed",
                    x if ground else None,
                )
            )
        rows.append(
            _row(
                "l_res",
                "Runway reserve",
                fmt_length(f.l_res_m, system) if ground else "-",
                f.l_res_m,
            )
        )
        rows.append(_row("x", "Position", fmt_length(f.x_m, system), f.x_m))
        rows.append(  # a pitot reads nothing in a tailwind at a standstill
            _row("cas", "Airspeed (CAS)", fmt_speed(max(f.cas_mps, 0.0), system), f.cas_mps)
        )
        rows.append(_row("h", "Height", fmt_length(f.h_m, system), f.h_m))
        if speeds:
            rows.append(
                _row(
                    "speeds",
                    "V1 / VR / V2",
                    " / ".join(fmt_speed(speeds[k], system) for k in ("v1", "vr", "v2")),
                )
            )
        rows.append(_row("t", "Time", f"{f.t_s:.1f} s", f.t_s))
        parts.append(f"<table style='width:100%'>{''.join(rows)}</table>")
    parts.append("</div>")
    return "".join(parts)


def static_html(summary: dict[str, Any] | None, system: System, end: EndState | None = None) -> str:
    """What changes only between runs: the after-run table (end: its outcome in words), the
    scale note, the disclaimer.

    Kept apart from the live numbers so that the 30 Hz updates carry only what moves.
    """
    parts = [after_run_html(summary, system, end)] if summary is not None else []
    parts.append(
        "<div style='font-size:0.8em;color:#555;margin-top:3px'>The cockpit display states its "
        f"own height scale; the 3D view draws heights x{EXAGGERATION:.0f}.</div>"
    )
    parts.append(
        f"<div id='ro-disclaimer' style='font-size:0.8em;color:#555'>{html.escape(DISCLAIMER)}</div>"
    )
    return "".join(parts)


def after_run_html(s: dict[str, Any], system: System, end: EndState | None = None) -> str:
    """The outcome in words (end; its plain name without one) and the true points beside the
    predicted ones, after a run."""
    out = s.get("outcome") or "-"
    words = end.text(*_writers(system)) if end is not None else out.replace("_", " ")
    name = str(s.get("aircraft") or "")
    rows = [
        _row("aircraft", "aircraft", f"{name}: {aircraft_type(name).speeds_status}")
        if name
        else "",
        _row("outcome", "Outcome", words),
        _row(
            "tvv_final",
            "X_TVV predicted",
            fmt_length(s.get("x_tvv_m"), system),
            s.get("x_tvv_m"),
        ),
        _row(
            "dp_true",
            "true decision point",
            fmt_length(s.get("x_dp_true_m"), system),
            s.get("x_dp_true_m"),
        ),
        _row(
            "tvv_error",
            "error (predicted - true)",
            fmt_length(s.get("tvv_error_m"), system) if s.get("tvv_scored") else "not scored",
            s.get("tvv_error_m"),
        ),
        _row("x_v1", "true V1 point", fmt_length(s.get("x_v1_m"), system), s.get("x_v1_m")),
        _row("x_vr", "true VR point", fmt_length(s.get("x_vr_m"), system), s.get("x_vr_m")),
        _row("lead", "lead (X_V1 - X_TVV)", fmt_length(s.get("lead_m"), system), s.get("lead_m")),
        _row(
            "clearance",
            "obstacle clearance",
            fmt_length(s.get("obstacle_clearance_m"), system),
            s.get("obstacle_clearance_m"),
        ),
        _row("advisory_v1", "advisory at V1", str(s.get("advisory_at_v1") or "-")),
        *card_rows(s, system),
        *navigation_rows(s, system),
    ]
    reason = html.escape(si_text(str(s.get("outcome_reason") or ""), system))
    return (
        f"<div id='ro-after' data-outcome='{html.escape(out)}' style='margin-top:4px;"
        f"border-top:1px solid #999'><b>After the run</b><table style='width:100%'>"
        f"{''.join(rows)}</table><div id='ro-reason' style='font-size:0.8em'>{reason}</div></div>"
    )


def card_rows(s: dict[str, Any], system: System) -> list[str]:
    """The data card's verdict and distances for the after-run table ([] without a card)."""
    c = s.get("data_card")
    if not c:
        return []
    verdict = "feasible" if c.get("feasible") else str(s.get("card_verdict") or "not feasible")
    return [
        _row("card", "data card", verdict if c.get("feasible") else verdict.upper()),
        _row(
            "card_tod",
            "card TOD / TODA",
            f"{fmt_length(c.get('tod_m'), system)} / {fmt_length(c.get('toda_m'), system)}",
            c.get("tod_m"),
        ),
        _row(
            "card_asd",
            "card ASD / ASDA",
            f"{fmt_length(c.get('asd_m'), system)} / {fmt_length(c.get('asda_m'), system)}",
            c.get("asd_m"),
        ),
    ]


def navigation_rows(s: dict[str, Any], system: System) -> list[str]:
    """A measured-mode run's estimator errors for the after-run table ([] in ideal mode)."""
    if "coasting_s" not in s:
        return []
    x_err, w_err, coast = (
        s.get(k) for k in ("x_error_at_tvv_m", "mean_wind_error_at_v1_mps", "coasting_s")
    )
    return [
        _row(
            "nav_x_error",
            "position error at X_TVV (estimated - true)",
            fmt_length(x_err, system, 1, sign=True),
            x_err,
        ),
        _row(
            "nav_wind_error",
            "mean wind error at V1 (|estimated - true|)",
            fmt_speed(w_err, system, 1),
            w_err,
        ),
        _row("nav_coasting", "position coasting", f"{coast or 0.0:.1f} s", coast),
    ]


def pilot_html(
    f: Frame | None,
    system: System,
    speeds: dict[str, float] | None,
    card: tuple[str, tuple[str, ...]] = ("no card", ()),
    end: EndState | None = None,
) -> str:
    """The trainee's view in the Pilot tab: airspeed against V1 / VR / V2, the annunciator
    (the end state once the run has ended: end), callout; the data card's word on the runway
    when it has one (card: verdict and notes)."""
    if f is None:
        return "<div id='pilot-ro'>Start pilot mode, then open the throttle.</div>"
    sp = " / ".join(fmt_speed(speeds[k], system) for k in ("v1", "vr", "v2")) if speeds else "-"
    call = html.escape(f.callouts[-1]) if f.callouts else "&nbsp;"
    return (
        f"<div id='pilot-ro'>{advisory_block(f, system, end, 'pilot-advisory')}{coasting_block(f, 'pilot-coasting')}"
        f"{card_block(*card, system, element_id='pilot-card')}"
        f"<div style='font-size:1.6em;font-weight:700' id='pilot-cas'>"
        f"{fmt_speed(max(f.cas_mps, 0.0), system)}</div>"
        f"<div>V1 / VR / V2: <b>{sp}</b></div>"
        f"<div style='font-weight:700;letter-spacing:0.05em'>&#x25B6; {call}</div>"
        f"<div>at {fmt_length(f.x_m, system)}, height {fmt_length(f.h_m, system)}</div></div>"
    )
