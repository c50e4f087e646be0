"""ISA, airspeed conversions and wind components: analytic cases, exact to rounding."""

from __future__ import annotations

import math

import pytest
from scipy.integrate import quad

from dynamics.atmosphere import (
    P0_PA,
    RHO0_KGM3,
    T0_K,
    cas_from_eas_mps,
    cas_from_tas_mps,
    density_kgm3,
    field_pressure_pa,
    geopotential_altitude_m,
    isa_pressure_pa,
    isa_temperature_k,
    pressure_altitude_m,
    sea_level_pressure_for_field_pa,
    tas_from_cas_mps,
    tas_from_eas_mps,
)
from dynamics.environment import wind_components_mps

H_HOT = 1500.0
T_HOT_K = 288.15 - 0.0065 * H_HOT + 15.0  # ISA+15 at 1500 m = 293.4 K


def test_isa_sea_level() -> None:
    assert isa_pressure_pa(0.0) == pytest.approx(101325.0, abs=1e-9)
    assert isa_temperature_k(0.0) == pytest.approx(288.15, abs=1e-12)
    assert P0_PA == 101325.0
    assert T0_K == 288.15
    assert pytest.approx(1.225, abs=1e-3) == RHO0_KGM3
    assert density_kgm3(isa_pressure_pa(0.0), isa_temperature_k(0.0)) == pytest.approx(
        1.225, abs=1e-3
    )


def test_isa_tropopause() -> None:
    assert isa_pressure_pa(11000.0) == pytest.approx(22632.0, abs=1.0)
    assert isa_temperature_k(11000.0) == pytest.approx(216.65, abs=1e-9)


def test_isa_1500m() -> None:
    # standard table: 1500 m -> 84 556 Pa, 278.4 K
    assert isa_pressure_pa(1500.0) == pytest.approx(84556.0, abs=2.0)
    assert isa_temperature_k(1500.0) == pytest.approx(278.4, abs=1e-9)


@pytest.mark.parametrize("h", [-300.0, 0.0, 850.0, 3000.0, 11000.0])
def test_pressure_altitude_inverts_isa_pressure(h: float) -> None:
    assert pressure_altitude_m(isa_pressure_pa(h)) == pytest.approx(h, abs=1e-6)


@pytest.mark.parametrize("v", [10.0, 60.0, 85.0, 150.0])
def test_cas_equals_tas_at_sea_level_isa(v: float) -> None:
    p, t = isa_pressure_pa(0.0), isa_temperature_k(0.0)
    assert cas_from_tas_mps(v, p, t) == pytest.approx(v, abs=1e-9)
    assert tas_from_cas_mps(v, p, t) == pytest.approx(v, abs=1e-9)
    # EAS = TAS at sea-level density too
    assert tas_from_eas_mps(v, RHO0_KGM3) == pytest.approx(v, abs=1e-9)


@pytest.mark.parametrize("cas", [40.0, 75.0, 82.0, 120.0])
def test_cas_tas_inverse_hot_and_high(cas: float) -> None:
    p, t = isa_pressure_pa(H_HOT), T_HOT_K
    tas = tas_from_cas_mps(cas, p, t)
    assert cas_from_tas_mps(tas, p, t) == pytest.approx(cas, abs=1e-9)
    assert tas_from_cas_mps(cas_from_tas_mps(cas, p, t), p, t) == pytest.approx(cas, abs=1e-9)
    # METHOD.md: at 1500 m and ISA+15 TAS and CAS differ by about 10 %
    assert 1.09 <= tas / cas <= 1.11
    # and at low Mach TAS/CAS tends to sqrt(rho0 / rho)
    sqrt_sigma_inv = math.sqrt(RHO0_KGM3 / density_kgm3(p, t))
    assert tas / cas == pytest.approx(sqrt_sigma_inv, rel=5e-3)


def test_cas_from_eas_at_sea_level_is_identity() -> None:
    p, t = isa_pressure_pa(0.0), isa_temperature_k(0.0)
    assert cas_from_eas_mps(80.0, p, t) == pytest.approx(80.0, abs=1e-9)


def test_eas_to_tas_density_ratio() -> None:
    rho = RHO0_KGM3 / 4.0
    assert tas_from_eas_mps(50.0, rho) == pytest.approx(100.0, abs=1e-9)


@pytest.mark.parametrize("h", [0.0, 300.0, 1500.0, 3000.0])
def test_field_pressure_standard_qnh_is_isa(h: float) -> None:
    assert field_pressure_pa(h, 101325.0) == pytest.approx(isa_pressure_pa(h), rel=1e-12)


@pytest.mark.parametrize("qnh_pa", [95000.0, 100000.0, 103000.0])
def test_field_pressure_at_sea_level_is_qnh(qnh_pa: float) -> None:
    assert field_pressure_pa(0.0, qnh_pa) == pytest.approx(qnh_pa, rel=1e-12)


@pytest.mark.parametrize("h", [0.0, 1500.0])
def test_low_qnh_lowers_field_pressure(h: float) -> None:
    std = field_pressure_pa(h, 101325.0)
    low = field_pressure_pa(h, 100000.0)
    high = field_pressure_pa(h, 102500.0)
    assert low < std < high
    # 13.25 hPa lower QNH gives about 13.25 hPa lower field pressure, scaled by p/p0
    # (exactly at sea level, within a few % at 1500 m)
    assert std - low == pytest.approx(1325.0 * std / 101325.0, rel=0.05)


SPEED = 10.0


@pytest.mark.parametrize("rwy", [0.0, 90.0, 247.0, 359.0])
def test_wind_down_the_runway_is_pure_headwind(rwy: float) -> None:
    head, cross = wind_components_mps(SPEED, rwy, rwy)
    assert head == pytest.approx(SPEED, abs=1e-12)
    assert cross == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("rwy", [0.0, 90.0, 300.0])
def test_wind_from_the_right_is_positive_crosswind(rwy: float) -> None:
    head, cross = wind_components_mps(SPEED, (rwy + 90.0) % 360.0, rwy)
    assert head == pytest.approx(0.0, abs=1e-9)
    assert cross == pytest.approx(SPEED, abs=1e-9)


@pytest.mark.parametrize("rwy", [0.0, 90.0, 45.0])
def test_wind_from_the_left_is_negative_crosswind(rwy: float) -> None:
    head, cross = wind_components_mps(SPEED, (rwy - 90.0) % 360.0, rwy)
    assert head == pytest.approx(0.0, abs=1e-9)
    assert cross == pytest.approx(-SPEED, abs=1e-9)


@pytest.mark.parametrize("rwy", [0.0, 120.0, 270.0])
def test_tailwind_is_negative_headwind(rwy: float) -> None:
    head, cross = wind_components_mps(SPEED, (rwy + 180.0) % 360.0, rwy)
    assert head == pytest.approx(-SPEED, abs=1e-9)
    assert cross == pytest.approx(0.0, abs=1e-9)


def test_wind_quartering_across_north() -> None:
    # runway 350, wind from 020: 30 deg from the right
    head, cross = wind_components_mps(SPEED, 20.0, 350.0)
    assert head == pytest.approx(SPEED * math.cos(math.radians(30.0)), abs=1e-9)
    assert cross == pytest.approx(SPEED * 0.5, abs=1e-9)


def test_environment_wind_and_ambient_from_scenario() -> None:
    from dynamics.environment import Environment
    from dynamics.scenario_input import scenario_from_dict

    sc = scenario_from_dict(
        {
            "aircraft": "737",
            "mass": {"gross_kg": 55000.0},
            "airfield": {"elevation_m": H_HOT, "runway_heading_deg": 90.0},
            "weather": {
                "isa_dev_c": 15.0,
                "qnh_hpa": 1013.25,
                "wind_speed_mps": 8.0,
                "wind_from_deg": 180.0,
            },
        }
    )
    env = Environment.from_scenario(sc)
    assert env.p_pa == pytest.approx(isa_pressure_pa(H_HOT), rel=1e-12)
    assert env.t_k == pytest.approx(T_HOT_K, abs=1e-9)
    assert env.rho_kgm3 == pytest.approx(density_kgm3(env.p_pa, env.t_k), rel=1e-12)
    # runway 090, wind from 180: from the right, pure crosswind
    assert env.headwind_mps == pytest.approx(0.0, abs=1e-9)
    assert env.crosswind_mps == pytest.approx(8.0, abs=1e-9)
    # air from the south moves north
    assert env.wind_north_mps == pytest.approx(8.0, abs=1e-9)
    assert env.wind_east_mps == pytest.approx(0.0, abs=1e-9)


def test_environment_oat_overrides_isa_dev() -> None:
    from dynamics.environment import Environment
    from dynamics.scenario_input import scenario_from_dict

    sc = scenario_from_dict(
        {
            "aircraft": "737",
            "mass": {"gross_kg": 55000.0},
            "airfield": {"elevation_m": 1000.0},
            "weather": {"isa_dev_c": -20.0, "oat_c": 30.0},
        }
    )
    env = Environment.from_scenario(sc)
    assert env.t_k == pytest.approx(303.15, abs=1e-9)
    assert env.isa_dev_c == pytest.approx(303.15 - (288.15 - 6.5), abs=1e-9)


@pytest.mark.parametrize("h", [0.0, 1500.0, 2500.0])
def test_sea_level_pressure_of_a_standard_column_is_qnh(h: float) -> None:
    """In ISA the sea-level pressure that gives a field its standard pressure is 1013.25 hPa."""
    p_field = isa_pressure_pa(geopotential_altitude_m(h))
    assert sea_level_pressure_for_field_pa(p_field, h, 0.0) == pytest.approx(P0_PA, rel=1e-12)


@pytest.mark.parametrize(("h", "dt_c"), [(1500.0, 25.0), (2500.0, 15.0), (2000.0, -20.0)])
def test_sea_level_pressure_of_a_warm_or_cold_column_integrates_hydrostatics(
    h: float, dt_c: float
) -> None:
    """dp/p = -g dz / (R T(z)) with T = ISA + dt_c over the geopotential height: the field's
    pressure over the sea-level pressure, integrated numerically; a warm column is thicker,
    so the same field pressure needs a lower sea-level pressure."""
    z = geopotential_altitude_m(h)
    integral, _ = quad(lambda zz: 9.80665 / (287.05287 * (T0_K + dt_c - 0.0065 * zz)), 0.0, z)
    p_field = 84000.0
    p_sl = sea_level_pressure_for_field_pa(p_field, h, dt_c)
    assert p_field / p_sl == pytest.approx(math.exp(-integral), rel=1e-10)
    std = sea_level_pressure_for_field_pa(p_field, h, 0.0)
    assert (p_sl < std) if dt_c > 0 else (p_sl > std)
