"""The data card, certified in form (issue 16, part 5): CS 25.105(d)(1) wind factoring,
CS 25.109(c) wet braking, the reduced thrust checked against the card, and a card that says
the runway is too short shown as such (the CLI, the API's run record, the panel)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from api.runs import RunRecord
from app.run_commands import format_summary
from dynamics.datacard import (
    _card_key,
    _card_scenario,
    card_wind,
    compute_card,
    factored_headwind_mps,
    fly_climb_out,
)
from dynamics.environment import (
    ANTI_SKID_EFFICIENCY,
    DRY_BRAKING_MU,
    Environment,
    anti_skid_efficiency,
    wet_braking_mu,
    wet_tyre_ground_mu,
    wind_components_mps,
)
from dynamics.preflight import prepare_takeoff
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive, load_scenario
from dynamics.takeoff_data import DataCard, book_data
from dynamics.units import KT_MPS
from dynamics.wet_braking import WET_MU_STEP
from services.takeoff_run import assess, effective_scenario, prepare, run_scenario
from ui.readout import after_run_html, card_block, readout_html

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ROOT / "scenarios"


def _sc(name: str, changes: dict[str, object] | None = None) -> Scenario:
    sc = load_scenario(SCENARIOS / name)
    return derive(sc, changes) if changes else sc


def _card(sc: Scenario) -> dict[str, object]:
    """The card of a scenario as flown (the defaults file's gains in it), JSON form."""
    card = prepare_takeoff(effective_scenario(sc)).card
    assert card is not None
    return card.as_dict()


def _card_flown_in_its_wind(sc: Scenario) -> DataCard:
    """The card computed the way it was before the factoring: its runs flying the scenario's
    wind as given (to hold the factored card against)."""
    eff = effective_scenario(sc)
    sp = book_data(eff).speeds
    vr, v2, vmcg = (round(v, 6) for v in (sp.vr_mps, sp.v2_mps, sp.vmcg_mps))  # as data_card
    probe, base = _card_scenario(_card_key(eff))
    climb = fly_climb_out(derive(base, {"obstacle.height_m": probe.obstacle.height_m}), vr)
    a = probe.airfield
    return compute_card(base, vr, v2, vmcg, a.toda_eff_m, a.asda_eff_m, climb, climb.x_35ft_m)


# --- CS 25.109(c): the wet braking coefficient ------------------------------------------------


def _kt(v_kt: float) -> float:
    return v_kt * KT_MPS


def test_the_wet_curve_is_the_cs25_109c1_table() -> None:
    """mu_t/g,wet at V = 0, 100 and 150 kt ground speed for each listed tyre pressure, worked
    by hand from the table's cubics in V/100 (V the true ground speed in knots)."""
    # V = 0: the constant term of each row
    assert wet_tyre_ground_mu(0.0, 50.0) == pytest.approx(0.883, abs=1e-12)
    assert wet_tyre_ground_mu(0.0, 100.0) == pytest.approx(0.804, abs=1e-12)
    assert wet_tyre_ground_mu(0.0, 200.0) == pytest.approx(0.692, abs=1e-12)
    assert wet_tyre_ground_mu(0.0, 300.0) == pytest.approx(0.614, abs=1e-12)
    # V = 100 kt: the sum of each row's coefficients
    assert wet_tyre_ground_mu(_kt(100.0), 50.0) == pytest.approx(0.3030, abs=1e-9)
    assert wet_tyre_ground_mu(_kt(100.0), 100.0) == pytest.approx(0.2753, abs=1e-9)
    assert wet_tyre_ground_mu(_kt(100.0), 200.0) == pytest.approx(0.2529, abs=1e-9)
    assert wet_tyre_ground_mu(_kt(100.0), 300.0) == pytest.approx(0.2259, abs=1e-9)
    # V = 150 kt, 200 psi: -0.0331 * 3.375 + 0.252 * 2.25 - 0.658 * 1.5 + 0.692
    #   = -0.1117125 + 0.567 - 0.987 + 0.692
    assert wet_tyre_ground_mu(_kt(150.0), 200.0) == pytest.approx(0.1602875, abs=1e-9)
    # the ground speed's sign does not matter (a roll is along +x)
    assert wet_tyre_ground_mu(-_kt(150.0), 200.0) == wet_tyre_ground_mu(_kt(150.0), 200.0)


def test_the_wet_curve_interpolates_in_tyre_pressure() -> None:
    """Linear between the listed pressures (as the rule allows), held at the table's ends."""
    at_100kt = wet_tyre_ground_mu(_kt(100.0), 150.0)
    assert at_100kt == pytest.approx(0.5 * (0.2753 + 0.2529), abs=1e-9)
    assert wet_tyre_ground_mu(_kt(60.0), 250.0) == pytest.approx(
        0.5 * (wet_tyre_ground_mu(_kt(60.0), 200.0) + wet_tyre_ground_mu(_kt(60.0), 300.0)),
        abs=1e-12,
    )
    assert wet_tyre_ground_mu(_kt(80.0), 20.0) == wet_tyre_ground_mu(_kt(80.0), 50.0)
    assert wet_tyre_ground_mu(_kt(80.0), 400.0) == wet_tyre_ground_mu(_kt(80.0), 300.0)


def test_anti_skid_efficiency_and_the_dry_cap() -> None:
    """(c)(2): on-off 0.3, quasi-modulating 0.5, fully modulating 0.8 times (c)(1); never
    above the dry runway's coefficient ((b)(2)(i)); an unknown anti-skid kind is refused."""
    assert ANTI_SKID_EFFICIENCY == {
        "on_off": 0.30,
        "quasi_modulating": 0.50,
        "fully_modulating": 0.80,
    }
    assert anti_skid_efficiency("fully_modulating") == 0.80
    assert anti_skid_efficiency("on_off") == 0.30
    with pytest.raises(ValueError, match="anti_skid"):
        anti_skid_efficiency("abs")
    # 100 kt, 200 psi, fully modulating: 0.8 x 0.2529 (below the dry 0.45)
    assert wet_braking_mu(_kt(100.0), 200.0, 0.8) == pytest.approx(0.20232, abs=1e-9)
    assert wet_braking_mu(_kt(100.0), 200.0, 0.3) == pytest.approx(0.07587, abs=1e-9)
    # at rest 0.8 x 0.692 = 0.554 would exceed the dry runway's: held to it
    assert wet_braking_mu(0.0, 200.0, 0.8) == DRY_BRAKING_MU
    assert wet_braking_mu(0.0, 200.0, 0.5) == pytest.approx(0.346, abs=1e-12)


def test_the_environment_brakes_on_the_curve_when_wet_and_on_the_constant_when_dry() -> None:
    """Dry: the constant at every speed (as before). Wet: the curve of the type's tyre
    pressure (the Tu-204 gives none: 200 psi) and anti-skid, times the runway's scatter."""
    sc = _sc("table1_090t_comfortable.toml")
    dry = Environment.from_scenario(sc)
    assert dry.wet_braking is None and dry.braking_mu == 0.45
    assert dry.braking_mu_at(0.0) == dry.braking_mu_at(70.0) == 0.45
    wet = Environment.from_scenario(derive(sc, {"airfield.surface": "wet"}))
    assert wet.rolling_mu == 0.025
    for v in (0.0, 20.0, 45.0, 70.0):
        assert wet.braking_mu_at(v) == wet_braking_mu(v, 200.0, 0.8)
    slippery = Environment.from_scenario(
        derive(sc, {"airfield.surface": "wet", "airfield.friction_factor": 0.8})
    )
    assert slippery.braking_mu_at(60.0) == pytest.approx(0.8 * wet.braking_mu_at(60.0), 1e-12)


def test_a_wet_run_sets_the_braking_coefficient_of_its_ground_speed() -> None:
    """The takeoff loop sets the braked wheels' friction to the curve at the ground speed of
    each control step; a dry run keeps the constant."""
    for surface in ("wet", "dry"):
        sim = prepare(_sc("rejected_takeoff_90t.toml", {"airfield.surface": surface}))
        braked = [i for i in sim.model.i_main]
        seen = []
        while sim.advance(1):
            st = sim.state
            assert st is not None
            if st.gs_mps > 5.0:
                mu = sim.model.fdm[f"gear/unit[{braked[0]}]/static_friction_coeff"]
                seen.append((st.gs_mps, mu))
        assert len(seen) > 100
        for gs, mu in seen:  # wet: set again once the curve has moved WET_MU_STEP
            want = sim.env.braking_mu_at(gs) if surface == "wet" else 0.45
            assert abs(mu - want) < (WET_MU_STEP if surface == "wet" else 1e-12), (surface, gs)
        if surface == "wet":  # the coefficient does follow the speed
            mus = [mu for _, mu in seen]
            assert max(mus) - min(mus) > 0.1


# --- CS 25.105(d)(1): the wind the card is computed with ----------------------------------------


def test_the_factored_wind_components() -> None:
    """50 % of a headwind, 150 % of a tailwind, the crosswind as reported, any runway heading."""
    assert factored_headwind_mps(10.0) == 5.0
    assert factored_headwind_mps(-2.0) == -3.0
    assert factored_headwind_mps(0.0) == 0.0
    assert card_wind(10.0, 0.0, 0.0) == (5.0, 0.0, False)
    assert card_wind(2.0, 180.0, 0.0) == (3.0, 180.0, False)
    assert card_wind(8.0, 70.0, 250.0) == (12.0, 70.0, False)  # a tailwind on runway 250
    for speed, frm, rwy in ((10.0, 60.0, 0.0), (12.0, 200.0, 250.0), (6.0, 350.0, 20.0)):
        head, cross = wind_components_mps(speed, frm, rwy)
        s_f, from_f, held = card_wind(speed, frm, rwy)
        head_f, cross_f = wind_components_mps(s_f, from_f, rwy)
        assert not held and 0.0 <= from_f < 360.0
        assert head_f == pytest.approx(factored_headwind_mps(head), abs=1e-12)
        assert cross_f == pytest.approx(cross, abs=1e-12)
    # square across the runway: as reported, to the bit
    assert card_wind(15.0, 90.0, 0.0) == (15.0, 90.0, False)
    assert card_wind(0.0, 123.0, 40.0) == (0.0, 123.0, False)
    # a tailwind whose 150 % would pass the scenario's wind bound is held to it, said so
    s_f, from_f, held = card_wind(25.0, 180.0, 0.0, 30.0)
    assert held and s_f == 30.0 and from_f == 180.0


def test_a_10_mps_headwind_card_is_the_card_flown_with_5_mps() -> None:
    """The card's V1, TOD, ASD (and all else it says) with 10 m/s of headwind reported are
    those of the card flown in 5 m/s, to the bit; its climb-out (the monitor's prediction)
    flies the reported 10 m/s."""
    sc = _sc("table1_090t_energetic.toml")
    head10 = derive(sc, {"weather.wind_speed_mps": 10.0, "weather.wind_from_deg": 0.0})
    head5 = derive(sc, {"weather.wind_speed_mps": 5.0, "weather.wind_from_deg": 0.0})
    c10 = prepare_takeoff(effective_scenario(head10)).card
    flown5 = _card_flown_in_its_wind(head5)
    flown10 = _card_flown_in_its_wind(head10)
    assert c10 is not None
    assert c10.as_dict() == flown5.as_dict()
    assert c10.headwind_mps == 5.0
    assert c10.tod_aeo_m == flown5.tod_aeo_m and c10.asd_m == flown5.asd_m
    # longer than the card in the whole reported headwind (the one of the version before)
    assert c10.tod_m is not None and flown10.tod_m is not None
    assert c10.asd_m is not None and flown10.asd_m is not None
    assert c10.tod_m > flown10.tod_m + 50.0 and c10.asd_m > flown10.asd_m + 50.0
    # the climb-out is the one of the reported 10 m/s, not of the card's 5 m/s
    assert c10.climb == flown10.climb and c10.climb != flown5.climb


def test_a_2_mps_tailwind_card_is_the_card_flown_with_3_mps() -> None:
    """Tailwind 2 m/s on runway 270 (the wind from 090): the card is the one flown in a
    3 m/s tailwind; its climb-out flies the reported 2 m/s."""
    sc = _sc("table1_090t_comfortable.toml", {"airfield.runway_heading_deg": 270.0})
    tail2 = derive(sc, {"weather.wind_speed_mps": 2.0, "weather.wind_from_deg": 90.0})
    tail3 = derive(sc, {"weather.wind_speed_mps": 3.0, "weather.wind_from_deg": 90.0})
    c2 = prepare_takeoff(effective_scenario(tail2)).card
    assert c2 is not None
    assert c2.as_dict() == _card_flown_in_its_wind(tail3).as_dict()
    assert c2.headwind_mps == -3.0
    assert c2.climb == _card_flown_in_its_wind(tail2).climb


def test_calm_and_square_crosswind_cards_are_not_moved() -> None:
    """No along-runway wind, nothing to factor: the dry calm cards are the ones of the
    version before the factoring, to the millimetre the card is rounded to, and a 15 m/s
    wind square across the runway is flown as reported."""
    before = {  # measured on the commit before the CS 25 factors
        "table1_090t_comfortable.toml": (61.237, 1403.927, 1428.835, 3.49),
        "table1_105t_energetic.toml": (68.128, 1768.59, 1635.037, 3.487),
        "heldout/cross15_090t_comfortable.toml": (60.423, 1363.631, 1377.406, 3.465),
    }
    for name, (v1, tod, asd, decel) in before.items():
        c = _card(_sc(name))
        got = (c["v1_mps"], c["tod_m"], c["asd_m"], c["braking_decel_mps2"])
        assert got == (v1, tod, asd, decel), name
        assert c["headwind_mps"] == 0.0 and c["notes"] == []


# --- the reduced thrust checked against the card ---------------------------------------------


def test_a_reduced_thrust_the_card_refuses_is_given_up_for_full_thrust() -> None:
    """105 t comfortable on 2200 m in a 5 m/s tailwind: the book's reduced thrust (0.84)
    gives a card longer than TODA; the card is recomputed at full thrust, the run flies full
    thrust, and the takeoff data say so."""
    sc = _sc(
        "table1_105t_comfortable.toml",
        {
            "airfield.runway_length_m": 2200.0,
            "weather.wind_speed_mps": 5.0,
            "weather.wind_from_deg": 180.0,
        },
    )
    data = prepare_takeoff(effective_scenario(sc))
    assert data.thrust_fraction == 1.0
    assert data.notes[0].startswith("reduced thrust 0.84 not possible on this runway: full thrust")
    assert data.card is not None and data.card.feasible and data.verdict == "feasible"
    full = prepare_takeoff(effective_scenario(derive(sc, {"procedure.reduced_thrust": 1.0})))
    assert full.card == data.card and full.notes == ()
    sim = prepare(sc)
    assert sim.pilot.s.takeoff_throttle == 1.0
    # where the card allows it the reduced thrust stays, with nothing to say
    ok = prepare_takeoff(effective_scenario(_sc("table1_105t_comfortable.toml")))
    assert ok.thrust_fraction == 0.75 and ok.notes == () and ok.verdict == "feasible"


# --- a runway too short: shown, and flown ----------------------------------------------------


def test_a_runway_too_short_is_said_everywhere_and_flown() -> None:
    """105 t on a wet 1900 m runway: not feasible even at full thrust. The run still flies;
    its summary, the CLI's text, the API's run record and the panel say RUNWAY TOO SHORT."""
    sc = _sc(
        "table1_105t_comfortable.toml",
        {"airfield.runway_length_m": 1900.0, "airfield.surface": "wet"},
    )
    r = run_scenario(sc)
    s = r.summary
    assert s["outcome"] in ("cleared", "overrun", "obstacle_strike")
    assert s["card_verdict"] == "runway too short"
    assert s["data_card"]["feasible"] is False
    assert s["thrust_fraction"] == 1.0
    notes = s["takeoff_data_notes"]
    assert any(n.startswith("reduced thrust") for n in notes)
    assert any(n.startswith("runway too short") and "TODA 1900 m" in n for n in notes)
    text = format_summary(s)
    assert "data card: RUNWAY TOO SHORT" in text and "note: runway too short" in text
    rec = RunRecord("r1", sc.name, sc.content_hash(), "{}", status="done", summary=s)
    assert rec.public()["card_verdict"] == "runway too short"
    assert "RUNWAY TOO SHORT" in after_run_html(s, "si")
    live = readout_html(None, "si", "running", "8", card=("runway too short", tuple(notes)))
    assert 'id="ro-card"' in live and "RUNWAY TOO SHORT" in live
    pilot = card_block("runway too short", tuple(notes), "si", element_id="pilot-card")  # Pilot tab
    assert 'id="pilot-card"' in pilot and "TODA 1900 m" in pilot


def test_a_feasible_card_shows_no_warning() -> None:
    """A feasible card: the summary says so, the panel draws no card block, the CLI line
    carries the card's figures."""
    sim = prepare(_sc("table1_090t_energetic.toml"))
    sim.run()
    s = assess(sim).summary
    assert s["card_verdict"] == "feasible" and s["takeoff_data_notes"] == []
    assert "data card: feasible" in format_summary(s)
    assert 'id="ro-card"' not in readout_html(None, "si", "ready", "8")
    assert 'id="ro-card"' not in readout_html(
        None, "si", "ready", "8", card=(sim.data.verdict, sim.data.notes)
    )
    assert math.isfinite(s["data_card"]["tod_m"])


def test_the_card_verdict_in_words() -> None:
    """Feasible; the runway too short, with the distances; an engine-out run that reaches
    no 35 ft (climb-limited, whatever the runway): the engine-out takeoff not possible."""
    ok = DataCard(
        60.0, 63.0, 67.0, 51.3, "balanced", 1900.0, 1800.0, 1900.0, 1850.0, 2000.0, 2000.0,
        "balanced (TODA/ASDA)", 3.4, True,
    )  # fmt: skip
    assert (ok.verdict, ok.shortfall()) == ("feasible", "")
    short = replace(ok, tod_m=2100.0, asd_m=2050.0, feasible=False)
    assert short.verdict == "runway too short"
    assert short.shortfall() == "TOD 2100 m > TODA 2000 m, ASD 2050 m > ASDA 2000 m"
    climb = replace(ok, tod_m=None, asd_m=None, feasible=False)
    assert climb.verdict == "engine-out takeoff not possible"
    block = card_block(climb.verdict, (climb.shortfall(),), "si")
    assert "ENGINE-OUT TAKEOFF NOT POSSIBLE" in block and 'data-verdict="engine-out' in block
    assert card_block("feasible", (), "si") == "" and card_block("no card", (), "si") == ""
    assert 'id="ro-card"' in card_block("feasible", ("reduced thrust 0.84 not possible",), "si")
