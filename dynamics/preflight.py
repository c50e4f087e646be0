"""Preflight: the takeoff data of a scenario, and the simulation built with them.

The book data (speeds, thrust) need no flight; a balanced-field V1 needs the data card,
which flies the model (`dynamics.datacard`) from outside the simulation it prepares.
"""

from __future__ import annotations

from dynamics.datacard import data_card
from dynamics.scenario import Scenario
from dynamics.scenario_input import derive
from dynamics.takeoff import TakeoffResult, TakeoffSim
from dynamics.takeoff_data import TakeoffData, book_data, needs_card


def prepare_takeoff(sc: Scenario) -> TakeoffData:
    """The takeoff data a crew takes for a scenario: the book speeds, the thrust setting and,
    for a balanced-field V1, the card flown for the mass the crew computes with."""
    data = book_data(sc)
    if not needs_card(sc):
        return data
    m_for = sc.procedure.speeds_for_mass_kg or sc.mass.gross_kg
    card_sc = sc if m_for == sc.mass.gross_kg else derive(sc, {"mass.gross_kg": m_for})
    sp = data.speeds
    return data.with_card(data_card(card_sc, sp.vr_mps, sp.v2_mps, sp.vmcg_mps))


def new_takeoff(sc: Scenario) -> TakeoffSim:
    """A takeoff ready to run, with the scenario's takeoff data."""
    return TakeoffSim(sc, prepare_takeoff(sc))


def run_takeoff(sc: Scenario) -> TakeoffResult:
    """Run one takeoff headless from a scenario."""
    return new_takeoff(sc).run()
