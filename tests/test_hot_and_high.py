"""Hot and high: the atmosphere JSBSim flies is the one the data card and the monitor assume."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dynamics.atmosphere import R_AIR_JKGK
from dynamics.environment import Environment
from dynamics.scenario_input import derive, load_scenario
from dynamics.units import FT_M, G0_MPS2, PSF_PA
from services.takeoff_run import prepare, run_scenario

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "scenarios" / "table1_090t_comfortable.toml"
CONDITIONS = [(1500.0, 25.0), (2500.0, 15.0), (2000.0, -20.0), (0.0, 35.0)]


def _hot(elevation_m: float, isa_dev_c: float) -> dict[str, float]:
    return {"airfield.elevation_m": elevation_m, "weather.isa_dev_c": isa_dev_c}


@pytest.mark.parametrize(("elevation_m", "isa_dev_c"), CONDITIONS)
def test_the_model_meets_the_field_pressure_and_temperature_reported(
    elevation_m: float, isa_dev_c: float
) -> None:
    """JSBSim builds its air from a sea-level pressure through a column ISA + dT; the stand
    sets that pressure so the field's own is the reported one (QNH through the standard
    atmosphere). At the aircraft on the runway (its CG a few metres above the field) pressure
    and temperature agree with the scenario's environment to 0.01 % (a warm column gave
    +1.5 % at 1500 m ISA+25 before)."""
    sc = derive(load_scenario(CASE), _hot(elevation_m, isa_dev_c))
    env = Environment.from_scenario(sc)
    fdm = prepare(sc).model.fdm
    dz_m = fdm["position/h-sl-ft"] * FT_M - elevation_m
    p_at_cg = env.p_pa * math.exp(-G0_MPS2 * dz_m / (R_AIR_JKGK * env.t_k))
    assert fdm["atmosphere/P-psf"] * PSF_PA == pytest.approx(p_at_cg, rel=1e-4)
    assert fdm["atmosphere/T-R"] / 1.8 == pytest.approx(env.t_k - 0.0065 * dz_m, abs=0.01)


@pytest.mark.parametrize(("elevation_m", "isa_dev_c"), CONDITIONS[:3])
def test_the_crew_rotates_at_the_true_airspeed_the_monitor_expects(
    elevation_m: float, isa_dev_c: float
) -> None:
    """The card's VR is a calibrated airspeed; the monitor turns it into a true airspeed with
    the field's pressure and temperature. Flown, the true airspeed at the rotation is that one
    to 0.15 % (0.7 % off at 1500 m ISA+25 while the model's field pressure was another)."""
    r = run_scenario(derive(load_scenario(CASE), _hot(elevation_m, isa_dev_c)))
    t_vr = next(e["t_s"] for e in r.summary["events"] if e["name"] == "vr")
    i = int(np.searchsorted(r.series["t_s"], t_vr))
    assert r.series["tas_mps"][i] == pytest.approx(r.constants.vr_tas_mps, rel=1.5e-3)
