"""Any airliner through the stand (issue 16): every type is data, its speeds meet its published
table, its monitor is fitted on its own envelope and held out on cases no coefficient saw."""

from __future__ import annotations

import itertools
import subprocess
import sys
import xml.etree.ElementTree as ET
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from dynamics.aircraft_files import aircraft_xml_path
from dynamics.catalog import (
    BUNDLED_META_DIR,
    CLIMB_GRADIENT_MIN,
    AircraftRefusedError,
    aircraft_type,
    known_aircraft,
    read_metadata,
    refused_aircraft,
)
from dynamics.model import FlightModel
from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError, derive, scenario_from_dict
from dynamics.speeds import clmax
from dynamics.units import IN_M
from services.aircraft_check import SPEED_TOLERANCE, speed_rows
from services.takeoff_run import run_scenario
from services.type_envelope import (
    FIT_MASS_FRACTIONS,
    HELD_MASS_FRACTIONS,
    cg_ends_mac,
    held_out_calm,
    held_out_cg,
    held_out_envelope,
)
from ui.fields import panel_fields
from ui.readout import after_run_html

ROOT = Path(__file__).resolve().parent.parent
TYPES = known_aircraft()
CHECKED = [n for n in TYPES if aircraft_type(n).speeds_status != "flies, speeds unchecked"]
UNCHECKED = [n for n in TYPES if n not in CHECKED]
BUNDLED = [n for n in TYPES if aircraft_type(n).source == "jsbsim"]
CALM_BOUND_M = 10.0
"""Issue 16: X_TVV error on a type's held-out calm sea-level cases, max |error|."""
ENVELOPE_BOUND_M = 15.0
"""Issue 16: the same hot and high and in wind (1500 m ISA+25, headwind, crosswind)."""


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "app", *args],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )


def test_the_bundled_jets_fly_through_the_stand_by_name() -> None:
    """Issue 16 names seven bundled jets; each is a known type or refused with its reason."""
    named = {"737", "787-8", "A320", "B747", "MD11", "fokker100", "global5000"}
    assert named <= set(TYPES) | set(refused_aircraft())
    assert {"tu204", "737"} <= set(TYPES)


@pytest.mark.parametrize("name", CHECKED)
def test_vr_and_v2_meet_the_published_table(name: str) -> None:
    """VR and V2 (sea level ISA) within 5 % of the type's published table at three masses per
    takeoff flap setting the table covers (the source is cited in the type's metadata)."""
    rows = speed_rows(aircraft_type(name))
    assert len(rows) >= 3
    for r in rows:
        for err in (r.v2_error, r.vr_error):
            if err is not None:
                assert abs(err) <= SPEED_TOLERANCE, r.as_dict()
    assert aircraft_type(name).published is not None
    assert aircraft_type(name).published.source  # type: ignore[union-attr]


def test_a_type_without_a_public_table_says_so_in_list() -> None:
    """`list` marks each type's speeds checked or "flies, speeds unchecked", and names a
    refused type with its reason."""
    p = _cli("list")
    assert p.returncode == 0, p.stderr
    for n in TYPES:
        line = next(x for x in p.stdout.splitlines() if x.split()[:1] == [n])
        assert aircraft_type(n).speeds_status in line
    for n, reason in refused_aircraft().items():
        assert any(n in x and reason[:40] in x for x in p.stdout.splitlines())
    assert UNCHECKED == [] or "flies, speeds unchecked" in p.stdout


@pytest.mark.parametrize("name", TYPES)
def test_takeoff_flaps_raise_the_lift_the_file_reads(name: str) -> None:
    """The CLmax probe sets the flap position in the property the file's lift reads: more
    takeoff flap gives more CLmax (a probe of the wrong property gave the same at 5 and 15)."""
    at = aircraft_type(name)
    opts = sorted(set(at.takeoff_flaps_options_deg) | {0.0})
    cl = [clmax(name, f)[0] for f in opts]
    assert all(b > a + 0.02 for a, b in itertools.pairwise(cl)), list(zip(opts, cl, strict=True))


def test_climb_minima_and_engine_numbering_come_from_the_type() -> None:
    """CS 25.121(b): 2.4 / 2.7 / 3.0 % for two, three, four engines; every type names each
    engine, and the critical one (the card fails it) is the one farthest from the centreline."""
    assert CLIMB_GRADIENT_MIN == {2: 0.024, 3: 0.027, 4: 0.030}
    for n in TYPES:
        at = aircraft_type(n)
        assert at.climb_gradient_min == CLIMB_GRADIENT_MIN[at.engines]
        assert len(at.engine_names) == at.engines, n
        root = ET.parse(aircraft_xml_path(at)).getroot()
        ys = []
        for eng in root.findall("propulsion/engine"):
            loc = eng.find("location")
            loc = loc if loc is not None else eng.find("thruster/location")
            assert loc is not None, n
            scale = {"IN": IN_M, "FT": 0.3048, "M": 1.0}[(loc.get("unit") or "IN").upper()]
            ys.append(float(loc.findtext("y") or 0.0) * scale)
        assert len(ys) == at.engines, n
        assert abs(ys[at.critical_engine - 1]) == pytest.approx(max(abs(y) for y in ys)), n
        if at.engines > 2:  # pilots count from the left: engine 1 is the leftmost
            assert ys[0] == pytest.approx(min(ys)), n


@pytest.mark.parametrize("name", BUNDLED)
def test_the_load_sheet_reaches_the_mass_range_on_the_stand_stations(name: str) -> None:
    """The file's own point masses (crew, cabins, cargo) are emptied and the payload loaded
    on the stand's two stations: the gross mass and CG come out as asked at both ends of
    the type's range, to 1 kg and 0.001 MAC."""
    at = aircraft_type(name)
    m = FlightModel(at, 1.0 / 120.0)
    for mass in (at.min_takeoff_mass_kg, at.mtow_kg):
        m.set_mass_cg(mass, 0.30)
        m.fdm.run_ic()
        assert m.fdm["inertia/weight-lbs"] * 0.45359237 == pytest.approx(mass, abs=1.0)
        assert m.cg_mac() == pytest.approx(0.30, abs=1e-3)
        others = [i for i in range(m.n_pointmasses) if i not in m.i_payload]
        assert all(m.fdm[f"inertia/pointmass-weight-lbs[{i}]"] == 0.0 for i in others)


def test_a_refused_type_is_refused_by_name_with_its_reason() -> None:
    """A type whose model cannot fly a takeoff: `run` exits 2 naming it and the measured
    reason, and `aircraft check` the same."""
    refused = refused_aircraft()
    if not refused:
        pytest.skip("no type is refused")
    name, reason = next(iter(refused.items()))
    with pytest.raises(AircraftRefusedError):
        aircraft_type(name)
    p = _cli("run", "--set", f"aircraft={name}")
    assert p.returncode == 2
    assert name in p.stderr and reason[:40] in p.stderr
    p = _cli("aircraft", "check", name, "--speeds-only")
    assert p.returncode == 2 and reason[:40] in p.stderr


def test_a_misspelt_metadata_key_is_refused_by_name(tmp_path: Path) -> None:
    """A metadata file with a key the stand does not read is an error naming the table, the
    key and the allowed ones, not a setting silently left at its default."""
    text = (BUNDLED_META_DIR / "A320.toml").read_text(encoding="utf-8")
    assert read_metadata("A320", BUNDLED_META_DIR / "A320.toml", "jsbsim").omit_fcs_inputs
    bad = tmp_path / "A320.toml"
    bad.write_text(text.replace("omit_fcs_inputs", "omit_fcs_input", 1), encoding="utf-8")
    with pytest.raises(ValueError, match=r"\[stand\] omit_fcs_input: not a key.*omit_fcs_inputs"):
        read_metadata("A320", bad, "jsbsim")
    bad.write_text(text + "\n[stands]\nx = 1\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"\[stands\]: not a metadata table"):
        read_metadata("A320", bad, "jsbsim")


def test_aircraft_check_prints_the_speeds_against_the_table() -> None:
    """`aircraft check NAME --speeds-only`: one row per mass and flap with the published V2
    and the error; exit 0 within 5 %; an unknown type exits 2 naming the allowed ones."""
    p = _cli("aircraft", "check", "737", "--speeds-only")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "FlightDataUtilities" in p.stdout and "within 5 %" in p.stdout
    assert sum(line.strip().startswith(("1 ", "5 ", "15 ")) for line in p.stdout.splitlines()) == 9
    p = _cli("aircraft", "check", "C172", "--speeds-only")
    assert p.returncode == 2 and "allowed:" in p.stderr


def test_the_generated_held_out_cases_are_not_fitting_cases() -> None:
    """calibrate --aircraft fits on masses none of the held-out cases fly."""
    assert not set(FIT_MASS_FRACTIONS) & set(HELD_MASS_FRACTIONS)


def _held_out_errors(cases: list[Scenario]) -> dict[str, float]:
    """Fly held-out cases: the X_TVV error of each scored one, m. A case the truth finds
    possible from brake release has no decision point to err on: it must be one the monitor
    calls possible from the start too (asserted), and is left out of the errors."""
    out = {}
    for sc in cases:
        s = run_scenario(sc).summary
        if s["truth_possible_from_start"]:
            assert s["possible_from_start"], (sc.name, s["x_tvv_m"])
            continue
        assert s["tvv_error_m"] is not None, (sc.name, s["outcome"])
        out[sc.name] = float(s["tvv_error_m"])
    return out


@pytest.mark.parametrize("name", TYPES)
def test_the_monitor_is_fitted_per_type_held_out_calm(name: str) -> None:
    """Issue 16: X_TVV error on the type's own held-out cases (calm, sea level; three masses
    x two procedures; runway 1.3 x its field length at that mass; obstacle 100 m at 1000 m
    past the runway) max |error| <= 10 m, with the coefficients `calibrate --aircraft` wrote;
    at least three of the six scored (a light one may be possible from brake release)."""
    cases = held_out_calm(name)
    assert len(cases) == 6
    errs = _held_out_errors(cases)
    assert len(errs) >= 3, errs
    assert max(abs(e) for e in errs.values()) <= CALM_BOUND_M, errs


@pytest.mark.parametrize("name", TYPES)
def test_the_monitor_holds_in_wind_and_hot_and_high(name: str) -> None:
    """The same held out at 1500 m ISA+25, in an 8 m/s headwind and a 10 m/s crosswind:
    max |error| <= 15 m. (The A320's comfortable takeoff at 74 t in the crosswind becomes
    possible only during the rotation: it holds since the monitor stopped reading the
    rotation's fall of n_x as a failed engine.)"""
    cases = held_out_envelope(name)
    assert len(cases) >= 4
    errs = _held_out_errors(cases)
    assert len(errs) >= 2, errs
    assert max(abs(e) for e in errs.values()) <= ENVELOPE_BOUND_M, errs


@pytest.mark.parametrize("name", TYPES)
def test_the_monitor_holds_at_the_ends_of_the_cg_range(name: str) -> None:
    """Held out at the forward and aft ends of the type's CG range (fitted at 0.30 MAC), calm
    sea level, the held-out masses x both procedures: max |error| <= 15 m (the envelope's
    bound: an off-nominal loading the fit never saw)."""
    cases = held_out_cg(name)
    at = aircraft_type(name)
    assert {c.mass.cg_mac for c in cases} == set(cg_ends_mac(at))
    errs = _held_out_errors(cases)
    assert len(errs) >= 2, errs
    assert max(abs(e) for e in errs.values()) <= ENVELOPE_BOUND_M, errs


def test_a_cg_outside_the_type_range_is_refused_naming_it() -> None:
    """A scenario's CG outside its type's range is refused, naming the field and the range."""
    lo, hi = aircraft_type("737").cg_range_mac
    with pytest.raises(
        ScenarioError, match=rf"mass.cg_mac: outside the 737 range.*{lo:.2f} to {hi:.2f} MAC"
    ):
        scenario_from_dict({"aircraft": "737", "mass": {"gross_kg": 60000.0, "cg_mac": hi + 0.05}})


LIGHT_TURBULENCE_SIGMA_BOUND_M = 25.0 * 1.2
"""Issue 16: in light turbulence the Tu-204's sigma bound (25 m at gust sigma 1 m/s,
tests/test_accuracy_bounds.py) times 1.2."""
TURBULENCE_SEEDS = 12


def _tvv_error(sc: Scenario) -> float | None:
    return run_scenario(sc).summary["tvv_error_m"]


@pytest.mark.parametrize("name", TYPES)
def test_the_monitor_holds_in_light_turbulence(name: str) -> None:
    """The type's middle held-out mass (comfortable, calm sea level case) flown in gusts of
    sigma 1 m/s, 12 turbulence seeds: every trial scored, the error's standard deviation
    within 30 m (its mean is reported by `calibrate --aircraft`, not bounded here)."""
    base = held_out_calm(name)[2]
    scs = [
        derive(base, {"weather.gust_mps": 1.0, "weather.turbulence_seed": k + 1})
        for k in range(TURBULENCE_SEEDS)
    ]
    with ProcessPoolExecutor() as ex:
        errs = list(ex.map(_tvv_error, scs))
    assert all(e is not None for e in errs), errs
    assert float(np.std(np.asarray(errs, dtype=float), ddof=1)) <= LIGHT_TURBULENCE_SIGMA_BOUND_M


def test_the_panel_says_whether_the_speeds_were_checked() -> None:
    """After a run the panel's table names the type with its status; the aircraft list's
    hint gives every type's."""
    for n in TYPES:
        html_text = after_run_html({"aircraft": n, "outcome": "cleared"}, "si")
        assert f"{n}: {aircraft_type(n).speeds_status}" in html_text
    hint = next(f for f in panel_fields(TYPES, ["l1"]) if f.key == "aircraft").hint
    assert all(f"{n}: {aircraft_type(n).speeds_status}" in hint for n in TYPES)
