"""The airborne energy control system: closed-loop responses on the JSBSim model, a
thrust-limited climb, 10 Hz and NaN robustness, engine failure, and the law's own state."""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any

import pytest

from dynamics.energy_control import EnergyController, EnergyGains
from dynamics.scenario_input import derive, load_scenario
from dynamics.units import KT_MPS
from services.energy_tuning import fly

ROOT = Path(__file__).resolve().parent.parent


@functools.cache
def _fly(name: str, changes: tuple[tuple[str, Any], ...] = ()) -> dict[str, Any]:
    sc = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    return fly(derive(sc, dict(changes)))


def _ok(f: dict[str, Any], overshoot_pct: float = 10.0) -> None:
    """The issue's 'must show' on one flown takeoff."""
    assert f["outcome"] == "cleared", f
    assert f["obstacle_clearance_m"] > 20.0
    assert f["min_speed_margin_over_v2_mps"] >= -2.0 * KT_MPS
    assert f["altitude_overshoot_pct"] < overshoot_pct
    assert f["altitude_overshoots"] <= 1
    assert f["speed_overshoots"] <= 1
    assert f["settling_time_s"] is not None


@pytest.mark.parametrize("mass_t", [70, 90, 105])
@pytest.mark.parametrize("style", ["comfortable", "energetic"])
def test_altitude_setpoint_transition(mass_t: int, style: str) -> None:
    """The climb to the altitude setpoint over the obstacle: cleared with margin, speed
    never under V2 - 2 kt, overshoot under 10 % of the change, at most one overshoot."""
    _ok(_fly(f"table1_{mass_t:03d}t_{style}"))


def test_speed_setpoint_step() -> None:
    """A higher climb speed (V2 + 25 kt): the law settles on it with at most one overshoot."""
    f = _fly("table1_090t_comfortable", (("procedure.climb_speed_increment_kt", 25.0),))
    _ok(f)
    base = _fly("table1_090t_comfortable")
    assert f["v_cmd_mps"] == pytest.approx(base["v_cmd_mps"] + 15.0 * KT_MPS, abs=1e-3)


def test_thrust_limited_climb_holds_speed_over_height() -> None:
    """An engine out at V1: thrust saturated at full, the pitch holds V2, height comes with
    what energy is left (well below the setpoint while the speed stays within 2 kt)."""
    f = _fly("engine_failure_v1_90t")
    assert f["outcome"] == "cleared"
    assert f["min_speed_margin_over_v2_mps"] >= -2.0 * KT_MPS
    tr = f["trace"]
    climbing = [
        (h, v)
        for x, h, v in zip(tr["x_m"], tr["h_m"], tr["cas_mps"], strict=True)
        if 60.0 < h < f["h_final_m"] - 60.0
    ]
    assert len(climbing) > 20
    assert max(abs(v - f["v_cmd_mps"]) for _, v in climbing) < 2.0 * KT_MPS


def test_engine_failure_too_heavy_is_reported() -> None:
    """Where the one-engine gradient does not allow it, the stand says so: an obstacle strike."""
    f = _fly("engine_failure_v1_105t")
    assert f["outcome"] == "obstacle_strike"
    assert f["obstacle_clearance_m"] < 0


@pytest.mark.parametrize(
    "changes",
    [
        (("sim.control_every", 12), ("sim.record_every", 12)),  # the law at 10 Hz
        (("energy_control.nan_every_s", 1.0),),  # one NaN input sample a second
    ],
    ids=["10Hz", "nan_each_second"],
)
@pytest.mark.parametrize("mass_t", [70, 105])
def test_robust_at_10hz_and_to_nan(changes: tuple[tuple[str, Any], ...], mass_t: int) -> None:
    """Stable and within limits with the controller at 10 Hz, and with a NaN each second."""
    _ok(_fly(f"table1_{mass_t:03d}t_comfortable", changes))


def test_nan_sample_holds_the_commands_and_freezes_the_integrators() -> None:
    """A non-finite input changes nothing: same commands out, integrators untouched."""
    ec = EnergyController(EnergyGains(), lever_top=0.9)
    ec.engage(8.0, 0.9)
    for _ in range(20):
        ec.update(0.1, 50.0, 200.0, 70.0, 72.0, 6.0, 0.12)
    state = (ec.theta_cmd_deg, ec.lever, ec._i_t, ec._i_d_deg)
    for bad in range(6):
        args = [0.1, 50.0, 200.0, 70.0, 72.0, 6.0, 0.12]
        args[bad + 1] = math.nan
        assert ec.update(*args) == (state[0], state[1])
    assert (ec.theta_cmd_deg, ec.lever, ec._i_t, ec._i_d_deg) == state


def test_engagement_is_bumpless_and_limits_hold() -> None:
    """At engagement the commands are the present pitch and lever; the limits always hold."""
    g = EnergyGains()
    ec = EnergyController(g, lever_top=0.8, alpha_max_deg=16.0)
    ec.engage(9.0, 0.8)
    th, lev = ec.update(0.0667, 5.0, 300.0, 68.0, 68.0, 3.0, 0.18)
    assert abs(th - 9.0) <= g.pitch_rate_dps * 0.0667 + 1e-9
    assert lev == pytest.approx(0.8)  # below the reduction height: take-off thrust held
    for _ in range(600):  # a huge height error for a minute: commands stay within limits
        th, lev = ec.update(0.0667, 5.0, 3000.0, 60.0, 80.0, 0.0, 0.0)
        assert g.pitch_min_deg - 1e-9 <= th <= g.pitch_max_deg + 1e-9
        assert 0.0 <= lev <= 0.8


def test_transients_command_writes_a_self_contained_plot(tmp_path: Path) -> None:
    """`python -m app transients --json --plot F`: rows for 70/90/105 t, an HTML that loads nothing."""
    import json
    import subprocess
    import sys

    plot = tmp_path / "fig4.html"
    p = subprocess.run(
        [sys.executable, "-m", "app", "transients", "--json", "--plot", str(plot)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    rows = json.loads(p.stdout)
    assert [r["mass_t"] for r in rows] == [70.0, 90.0, 105.0]
    for r in rows:
        for k in (
            "obstacle_clearance_m",
            "min_speed_margin_over_v2_mps",
            "altitude_overshoot_pct",
            "speed_overshoot_mps",
            "settling_time_s",
            "throttle_activity_per_s",
            "pitch_activity_dps",
        ):
            assert r[k] is not None, k
    html = plot.read_text()
    assert "plotly" in html and '<script src="http' not in html
