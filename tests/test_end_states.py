"""Honest end states (issue 17, item 2) without a browser: why "not judging", the end state's
words in both unit systems, who rejected, and a live run's reasons against the monitor's own
conditions."""

from __future__ import annotations

import re
from dataclasses import replace
from typing import Any

import pytest

from dynamics.scenario import Scenario
from predictors.advisory import ADVISORY_TEXT, NO_GO, NO_GO_DEFICIT, NOT_JUDGING
from predictors.monitor import AIR_DATA_VALID_MPS, not_judging_reason
from services.debrief import debrief_lines
from services.end_state import end_state, rejected_by
from services.session import Frame, LiveRun
from ui.indicator_view import _parked_frame
from ui.readout import advisory_block, advisory_words
from ui.units import System, fmt_length, fmt_speed


def test_not_judging_reasons_are_the_monitor_s_conditions() -> None:
    """Before takeoff thrust, with the brakes on, just after their release, below the valid
    airspeed: each its own reason (SI)."""
    assert not_judging_reason(False, False, False) == "takeoff thrust not set"
    assert not_judging_reason(False, False, True) == "takeoff thrust not set"
    assert not_judging_reason(False, True, False) == "brakes not released"
    assert not_judging_reason(False, True, True) == "brakes just released, the roll settling"
    assert not_judging_reason(True, True, True) == (f"airspeed below {AIR_DATA_VALID_MPS:.0f} m/s")


def test_not_judging_reads_in_the_browser_s_units() -> None:
    """'not judging: airspeed below 15 m/s' as 54 km/h or 29 kt; the box says why."""
    f = replace(_parked_frame(), judging_note=not_judging_reason(True, True, True))
    assert advisory_words(f, "si") == "not judging: airspeed below 54 km/h"
    assert advisory_words(f, "pilot") == "not judging: airspeed below 29 kt"
    assert "not judging: airspeed below 29 kt" in advisory_block(f, "pilot")


def test_live_run_gives_a_reason_exactly_where_the_advisory_says_nothing() -> None:
    """The default takeoff: every frame whose advisory is '-' has its reason, the others
    none; thrust first, then the airspeed, in that order."""
    run = LiveRun(Scenario())
    while run.advance(60):
        pass
    silent = [f for f in run.frames if f.advisory == ADVISORY_TEXT[NOT_JUDGING]]
    assert silent and all(f.judging_note for f in silent)
    assert all(not f.judging_note for f in run.frames if f.advisory != ADVISORY_TEXT[0])
    notes = list(dict.fromkeys(f.judging_note for f in silent))
    assert notes[0] == "takeoff thrust not set"
    assert notes[-1] == f"airspeed below {AIR_DATA_VALID_MPS:.0f} m/s"
    assert run.end is not None and run.end.word == "CLEARED"


def _summary(outcome: str, events: list[tuple[str, float]], **kw: Any) -> dict[str, Any]:
    return {
        "outcome": outcome,
        "outcome_reason": kw.pop("reason", ""),
        "events": [
            {"name": n, "x_m": x, "t_s": 0.0, "cas_mps": 0.0, "h_m": 0.0} for n, x in events
        ],
        "x_obstacle_m": 4000.0,
        "obstacle_clearance_m": kw.pop("clearance", None),
    }


def _text(s: dict[str, Any], system: System = "si", **kw: Any) -> str:
    e = end_state(s, 3000.0, kw.pop("asda", 3000.0), kw.pop("x", 0.0), kw.pop("cas", 0.0))
    return e.text(lambda v: fmt_speed(v, system), lambda x: fmt_length(x, system))


def test_end_state_words() -> None:
    """Each outcome in words, no raw identifier; who rejected from the events."""
    strike = _summary("obstacle_strike", [("obstacle", 4000.0)], clearance=-26.0)
    assert _text(strike) == "OBSTACLE STRIKE \u2014 26 m below the obstacle top"
    assert _text(strike, "pilot") == "OBSTACLE STRIKE \u2014 85 ft below the obstacle top"
    pilot = _summary("rejected_stopped", [("trainee_reject", 500.0), ("stopped", 1840.0)])
    assert _text(pilot) == (
        "REJECTED BY THE PILOT \u2014 stopped at 1840 m, 1160 m before the runway end"
    )
    fail = _summary(
        "rejected_stopped", [("engine_failure", 600.0), ("reject", 650.0), ("stopped", 3100.0)]
    )
    assert _text(fail, asda=3300.0) == (
        "REJECTED (engine failure) \u2014 stopped at 3100 m, 100 m past the runway end, "
        "on the stopway"
    )
    run_off = _summary("rejected_overrun", [("reject", 900.0)])
    assert _text(run_off, x=3300.0) == (
        "REJECTED (scenario's reject speed), OVERRUN \u2014 still moving at 3300 m, 300 m "
        "past the runway end"
    )
    side = _summary("runway_excursion", [], reason="left the runway side at x=1234 m")
    assert _text(side, x=1234.4) == "RUNWAY EXCURSION \u2014 left the runway side at 1234 m"
    end = _summary("overrun", [])
    assert _text(end, "pilot", x=3001.0, cas=60.0) == (
        "OVERRUN \u2014 on the ground at the runway end at 117 kt"
    )
    assert _text(_summary("cleared", [], clearance=203.4)) == (
        "CLEARED \u2014 obstacle passed 203 m above"
    )
    assert rejected_by(["reject", "trainee_reject", "engine_failure"]) == "the pilot"
    assert rejected_by(["engine_failure"]) == ""


def test_trainee_reject_never_blames_the_acceleration() -> None:
    """While a trainee's reject brakes, the deficit's NO-GO reads NO-GO and the box names the
    pilot; the debrief's outcome line says the pilot rejected and where it stopped."""
    f: Frame = replace(
        _parked_frame(),
        phase="reject",
        advisory=ADVISORY_TEXT[NO_GO_DEFICIT],
        rejected_by="the pilot",
    )
    box = re.sub(r"<[^>]+>", " ", advisory_block(f, "si"))  # what it reads (data: the monitor's)
    assert "REJECT BY THE PILOT" in box and "acceleration below the card" not in box
    assert advisory_words(f, "si") == ADVISORY_TEXT[NO_GO]
    e = end_state(
        _summary("rejected_stopped", [("trainee_reject", 300.0), ("stopped", 579.0)]),
        3000.0,
        3000.0,
        579.0,
    )
    d = {
        "manual": True,
        "outcome": "rejected_stopped",
        "end": e,
        "brake_released": False,
    }
    assert debrief_lines(d)[0] == (
        "Outcome: rejected takeoff by the pilot (stopped at 579 m, 2421 m before the runway end)."
    )
    assert pytest.approx(e.x_m) == 579.0
