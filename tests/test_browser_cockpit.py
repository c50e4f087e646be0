"""The cockpit display in a real browser (issue 17, item 1): an orthographic side profile that
fills the view beside the panel, the markers never hidden (an edge arrow with the distance
when out of view), no label over another or over a line, a speed tape with V1, VR and V2 bugs
and a trend vector, height and speed against their commands, the annunciator in view; the
display and the panel show the same moment; readable at 1280x800 and 1920x1080.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from browser_steps import (
    ROOT,
    UI_WAIT_MS,
    choose,
    display_labels,
    display_overlaps,
    open_page,
    shot,
    tab,
)
from playwright.sync_api import Page, expect

from dynamics.scenario import Scenario
from dynamics.units import FT_M, KT_MPS
from services.library import ScenarioLibrary
from services.session import Frame
from ui.cockpit import FOLLOW_WINDOW_M
from ui.stand import StandServer

SIZES = ((1280, 800), (1920, 1080))
"""A tablet at arm's length and a desktop screen, px."""


@pytest.fixture
def stand(tmp_path: Path) -> Iterator[StandServer]:
    """The stand on its defaults (90 t, 3000 m, the obstacle 4000 m out, cleared)."""
    app = StandServer(Scenario(), port=0, library=ScenarioLibrary(ROOT / "scenarios", tmp_path))
    yield app
    app.close()


def _display_box(page: Page) -> dict[str, float]:
    return dict(
        page.evaluate("() => document.getElementById('cockpit').getBoundingClientRect().toJSON()")
    )


def _by_key(page: Page) -> dict[str, dict[str, Any]]:
    return {b["key"]: b for b in display_labels(page)}


def _start(page: Page, acceleration: str) -> None:
    tab(page, "Run")
    choose(page, "Time acceleration", acceleration)
    page.get_by_role("button", name="Start takeoff").click()


MOMENTS: tuple[tuple[str, Callable[[Frame], bool]], ...] = (
    ("early in the roll", lambda f: f.phase == "roll" and f.cas_mps > 15.0),
    ("near V1", lambda f: f.phase == "roll" and f.cas_mps > 55.0),
    ("lift-off", lambda f: f.phase in ("rotate", "airborne") and f.h_m > 2.0),
    ("over the obstacle's height", lambda f: f.h_m > 120.0),
)
"""Where a takeoff is held to read the display: (what, when the last frame has reached it)."""


def _pause_at(page: Page, stand: StandServer, when: str, reached: Callable[[Frame], bool]) -> None:
    """Hold the run once its last frame has `reached` a moment, and let the page draw it."""
    deadline = time.monotonic() + 90
    while True:
        run = stand.session.run
        if run is not None and run.frames and reached(run.frames[-1]):
            break
        assert run is None or not run.done, f"the run ended before {when}"
        assert time.monotonic() < deadline, f"{when} not reached"
        time.sleep(0.02)
    stand.session.pause()
    page.wait_for_timeout(400)


def _assert_clear(page: Page, when: str) -> None:
    bad = display_overlaps(page)
    assert not bad, (when, bad)


@pytest.mark.parametrize(("width_px", "height_px"), SIZES)
def test_the_display_fills_the_view_beside_the_panel_and_its_labels_never_overlap(
    browser: Any, stand: StandServer, width_px: int, height_px: int
) -> None:
    """At each size: the display covers the 3D view's whole area and nothing of the panel; its
    text is at least 12 px; through a takeoff at x8, held at MOMENTS and after the run, no
    label overlaps another label or a line, read from the page's own boxes."""
    page = open_page(browser, stand, height_px=height_px, width_px=width_px)
    expect(page.locator("#cockpit-svg")).to_be_visible(timeout=UI_WAIT_MS)
    d = _display_box(page)
    canvas = page.evaluate(
        "() => document.querySelector('canvas').getBoundingClientRect().toJSON()"
    )
    for k in ("left", "top", "width", "height"):
        assert abs(d[k] - canvas[k]) <= 1.0, (k, d, canvas)
    start = page.get_by_role("button", name="Start takeoff").bounding_box()
    assert start is not None and d["right"] <= start["x"], (d, start)  # not under the panel
    assert d["width"] >= 0.6 * width_px and d["height"] >= 0.95 * height_px, d
    sizes = page.evaluate(
        "() => [...document.querySelectorAll('#cockpit text')].map((t) => parseFloat(t.getAttribute('font-size')))"
    )
    assert sizes and min(sizes) >= 12.0, min(sizes)
    _assert_clear(page, "before the run")
    _start(page, "8")
    for when, reached in MOMENTS:
        _pause_at(page, stand, when, reached)
        _assert_clear(page, when)
        stand.session.resume()
    expect(page.locator("#ro-after")).to_be_visible(timeout=UI_WAIT_MS)
    page.wait_for_timeout(600)
    _assert_clear(page, "after the run")
    keys = _by_key(page)
    for k in ("marker-tvv", "marker-true_dp", "marker-true_v1", "marker-true_vr", "marker-end"):
        assert k in keys, (k, sorted(keys))
    shot(page, f"i17_cockpit_{width_px}x{height_px}")


def test_markers_out_of_view_are_edge_arrows_with_their_distance(
    browser: Any, stand: StandServer
) -> None:
    """Following the aircraft early in the roll the obstacle (4000 m out) is beyond the view:
    an edge arrow at the right with its distance; with the whole takeoff shown it is in view,
    on its own line; after the run the view is the whole takeoff with the true points."""
    page = open_page(browser, stand)
    sc = stand.draft.scenario
    x_obs_m = sc.airfield.tora_eff_m + sc.obstacle.distance_m
    assert x_obs_m > FOLLOW_WINDOW_M  # the default scenario puts it out of a following view
    obstacle = _by_key(page)["marker-obstacle"]
    assert obstacle["edge"] == "right" and obstacle["text"].endswith("▶"), obstacle
    assert f"at {x_obs_m:.0f} m" in obstacle["text"], obstacle
    page.get_by_label("Display follows the aircraft").uncheck()
    deadline = time.monotonic() + 5
    while _by_key(page)["marker-obstacle"]["edge"] != "":
        assert time.monotonic() < deadline, _by_key(page)["marker-obstacle"]
        page.wait_for_timeout(100)
    inside = _by_key(page)["marker-obstacle"]
    assert abs(float(inside["x"]) - x_obs_m) < 0.01, inside
    lines = page.evaluate(
        "() => document.querySelectorAll('#cockpit [data-line=marker-obstacle]').length"
    )
    assert lines == 1
    _assert_clear(page, "whole takeoff, before the run")


def test_speed_tape_bugs_trend_commands_and_the_same_moment_as_the_panel(
    browser: Any, stand: StandServer
) -> None:
    """During the roll: the tape's airspeed and the XG_V1 marker are those of the panel's
    readout at the same moment (read together), the V1, VR and V2 bugs are there, the trend
    vector points up while accelerating; in the air the speed and height commands are shown
    at the run's commanded values; the annunciator is the panel's, at the top of the display;
    in kt / ft the tape and the markers speak kt and ft."""
    page = open_page(browser, stand)
    _start(page, "2")
    read_both = """() => ({
        cas: document.getElementById('ro-cas')?.dataset.si,
        v1: document.getElementById('ro-xg_v1')?.dataset.si,
        tape: document.getElementById('cockpit-speed')?.textContent,
        marker: document.querySelector('#cockpit [data-label=marker-v1]')?.dataset.x,
        trend: document.querySelector('#cockpit [data-trend]')?.dataset.trend,
    })"""
    for v_mps in (20.0, 35.0, 50.0):  # held at each speed: the page draws that moment
        _pause_at(
            page, stand, f"{v_mps} m/s", lambda f, v=v_mps: f.phase == "roll" and f.cas_mps > v
        )
        r = page.evaluate(read_both)
        assert abs(float(r["marker"]) - float(r["v1"])) < 0.01, r
        assert int(r["tape"]) == round(max(float(r["cas"]), 0.0) * 3.6), r
        assert r["trend"] is not None and float(r["trend"]) > 0.0, r
        stand.session.resume()
        for _ in range(3):  # and while it moves: read together, they are one frame
            r = page.evaluate(read_both)
            if r["marker"] and r["v1"]:
                assert abs(float(r["marker"]) - float(r["v1"])) < 0.01, r
    keys = _by_key(page)
    for bug in ("V1", "VR", "V2"):
        assert any(k.startswith(f"speed-bug-{bug}") for k in keys), (bug, sorted(keys))
    # the display is redrawn whole at each frame: its elements are read in one call
    head = page.evaluate(
        """() => { const e = document.getElementById('cockpit-annunciator-head');
                   return { text: e.textContent, top: e.getBoundingClientRect().top }; }"""
    )
    panel_head = page.locator("#ro-advisory-head").inner_text()
    assert head["text"].startswith(panel_head), (head, panel_head)
    d = _display_box(page)
    assert head["top"] < d["top"] + 0.12 * d["height"], (head, d)  # in the pilot's view
    # in the air: the commands
    run = stand.session.run
    assert run is not None
    prof = run.sim.pilot.profile
    assert prof is not None
    deadline = time.monotonic() + 60
    while run.frames[-1].phase != "airborne" or run.frames[-1].h_m < 20.0:
        assert time.monotonic() < deadline and not run.done
        page.wait_for_timeout(200)
    page.wait_for_timeout(300)
    cmds = page.evaluate(
        "() => [...document.querySelectorAll('#cockpit [data-cmd]')].map((e) => parseFloat(e.dataset.cmd))"
    )
    assert len(cmds) == 2, cmds
    assert abs(cmds[1] - prof.h_final_m) < 0.01, (cmds, prof.h_final_m)
    assert abs(cmds[0] - run.v_cmd_mps[-1] * 3.6) < 2.0, (cmds, run.v_cmd_mps[-1] * 3.6)
    assert _by_key(page)["height-cmd"]["text"] == f"CMD {round(prof.h_final_m)}"
    _assert_clear(page, "in the climb")
    choose(page, "Units", "kt / ft")
    deadline = time.monotonic() + 5
    while "kt" not in _by_key(page)["speed-title"]["text"]:
        assert time.monotonic() < deadline
        page.wait_for_timeout(100)
    keys = _by_key(page)
    assert keys["height-title"]["text"] == "H ft"
    assert keys["height-cmd"]["text"] == f"CMD {round(prof.h_final_m / FT_M)}"
    texts = " ".join(str(b["text"]) for b in keys.values())
    assert " m " not in texts and "km/h" not in texts, texts
    tape = page.evaluate("() => document.getElementById('cockpit-speed').textContent")
    cas = run.frames[-1].cas_mps / KT_MPS
    assert tape is not None and math.isclose(int(tape), cas, abs_tol=8.0), (tape, cas)
    shot(page, "i17_cockpit_climb_kt_ft")
