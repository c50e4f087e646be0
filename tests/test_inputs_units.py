"""The panel's number reading, its mass range and the unit of every after-run text, without a
browser (issue 17; tests/test_browser_inputs.py has the same in Chromium)."""

from __future__ import annotations

import re
from typing import Any

import pytest

from dynamics.scenario import Scenario
from services.debrief import debrief, debrief_lines
from services.takeoff_run import run_scenario
from ui.fields import Draft, number_text, panel_fields, parse_number, shows
from ui.units import fmt_length, fmt_speed, si_text

METRES = re.compile(r"\d m\b")

REASONS = (  # the sentences dynamics/takeoff.py ends a run with, numbers in SI
    "26.0 m below the obstacle top",
    "stopped at x=1234 m (ASDA end 3000 m)",
    "still at 12.3 m/s 300 m past the ASDA end",
    "wheels on the ground at the runway end, 72.3 m/s CAS",
    "left the runway side at x=1500 m",
    "TOD 1622 m > TODA 1500 m, ASD 1700 m > ASDA 1600 m",
    "an engine-out run of the card reaches no 35 ft or no stop in 6 km",
)


def test_si_sentences_read_in_the_display_units() -> None:
    """Distances and speeds of the simulation's sentences in kt/ft or km/h/m, to the digits
    given; times and the 35 ft screen height left as they are."""
    assert si_text(REASONS[0], "pilot") == "85.3 ft below the obstacle top"
    assert si_text(REASONS[3], "si") == "wheels on the ground at the runway end, 260.3 km/h CAS"
    assert si_text("state out of bounds at t=1.23 s", "pilot") == "state out of bounds at t=1.23 s"
    for text in REASONS:
        pilot, si = si_text(text, "pilot"), si_text(text, "si")
        assert not METRES.search(pilot) and "m/s" not in pilot and " km" not in pilot, pilot
        assert "m/s" not in si and " kt" not in si, si


@pytest.fixture(scope="module")
def auto_debrief() -> dict[str, Any]:
    """The debrief of the default takeoff flown by the automation."""
    r = run_scenario(Scenario())
    return debrief(r.summary, r.series)


def test_debrief_lines_in_each_unit(auto_debrief: dict[str, Any]) -> None:
    """The same sentences in kt and m by default, in km/h and m, or in kt and ft."""
    default = auto_debrief["lines"]
    assert default == debrief_lines(auto_debrief)
    assert any(" kt" in line for line in default)
    kmh = debrief_lines(auto_debrief, lambda v: fmt_speed(v, "si"), lambda x: fmt_length(x, "si"))
    ft = debrief_lines(
        auto_debrief, lambda v: fmt_speed(v, "pilot"), lambda x: fmt_length(x, "pilot")
    )
    assert len(kmh) == len(ft) == len(default)
    assert all(" kt" not in line for line in kmh) and any("km/h" in line for line in kmh)
    assert all(not METRES.search(line) and "km/h" not in line for line in ft)
    assert any(" ft" in line for line in ft)


def test_numbers_are_read_as_written_or_refused() -> None:
    """A number reads as itself; what is not one is None (never another number)."""
    assert [parse_number(t) for t in ("90000", " -2.5 ", "1e12", ".5", "1.")] == [
        90000.0,
        -2.5,
        1e12,
        0.5,
        1.0,
    ]
    for t in ("abc", "12abc", "1,5", "1 000", "inf", "nan", "1e999", "-", "", "0x10"):
        assert parse_number(t) is None, t
    assert number_text(90000.0) == "90000" and number_text(0.35) == "0.35"
    assert number_text(None) == "" and shows("95000.0", 95000) and not shows("9", 95000)


def test_a_refused_entry_keeps_the_value_and_blocks_the_draft() -> None:
    """Text that is no number: a message naming the field, its value kept and its range; the
    draft is not valid until a number comes; a fractional seed goes to the model (refused)."""
    specs = {f.key: f for f in panel_fields(["tu204", "737"], [])}
    mass, seed = specs["mass.gross_kg"], specs["sim.seed"]
    d = Draft.of(Scenario())
    assert not d.edit(mass, "12abc")
    assert d.data["mass"]["gross_kg"] == 90000.0 and d.scenario is not None
    (msg,) = d.problems_for(mass)
    assert msg == (
        "mass.gross_kg: '12abc' is not a number; 90000 kept; "
        "allowed: the tu204's range, 62000 to 115000 kg (62\u2013115 t)"
    )
    assert d.edit(mass, "95000") and d.problems_for(mass) == []
    assert not d.edit(seed, "12.5") and d.data["sim"]["seed"] == 12.5
    assert d.edit(seed, "12") and d.data["sim"]["seed"] == 12


def test_the_mass_has_the_type_s_range_only() -> None:
    """Outside the field's bounds or the type's range: one message, the type's range as in
    the hint; another type, its own."""
    mass = next(f for f in panel_fields(["tu204", "737"], []) if f.key == "mass.gross_kg")
    d = Draft.of(Scenario())
    for m in ("600000", "300000", "1000"):
        assert not d.edit(mass, m)
        assert d.problems_for(mass) == [
            f"mass.gross_kg: given {float(m)!r}; " + mass.hint_text(d.data)
        ]
    d.data["aircraft"] = "737"
    assert not d.validate()
    assert mass.hint_text(d.data) == "allowed: the 737's range, 42000 to 70000 kg (42\u201370 t)"
    assert d.problems_for(mass)[0].endswith(mass.hint_text(d.data))
