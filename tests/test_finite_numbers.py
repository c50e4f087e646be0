"""Issue 18, item 5: no infinite, NaN or absurd number anywhere in a scenario, by any way in.

Every float field of the scenario model (and of a campaign's statistical options) is walked:
inf, -inf, NaN and 1e308 are refused by the field's name with its allowed range, in a dict,
a `--set` override (a real CLI process, exit 2), an API request body (a real server) and the
panel's typed text.
"""

from __future__ import annotations

import math
import subprocess
import sys
import typing
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from pydantic import BaseModel, ValidationError

from api.app import create_app
from api.server import ApiServer
from dynamics.scenario import Scenario
from dynamics.scenario_fields import field_range
from dynamics.scenario_input import ScenarioError, scenario_from_dict
from dynamics.strict import Strict
from services.stats_campaign import StatsOptions
from ui.fields import Draft, panel_fields

ROOT = Path(__file__).resolve().parent.parent
BAD = (math.inf, -math.inf, math.nan, 1e308)


def number_fields(
    model: type[BaseModel], prefix: tuple[str, ...] = ()
) -> Iterator[tuple[str, ...]]:
    """Every float or int field of a model, through its tables (optional ones too)."""
    for name, info in model.model_fields.items():
        args = typing.get_args(info.annotation) or (info.annotation,)
        for a in args:
            if isinstance(a, type) and issubclass(a, BaseModel):
                yield from number_fields(a, (*prefix, name))
            elif a in (float, int):
                yield (*prefix, name)


FLOATS = list(number_fields(Scenario))


def nested(loc: tuple[str, ...], value: Any) -> dict[str, Any]:
    """A raw scenario dict setting one dotted field."""
    out: dict[str, Any] = {}
    cur = out
    for p in loc[:-1]:
        cur = cur.setdefault(p, {})
    cur[loc[-1]] = value
    return out


def test_the_walk_finds_the_tables() -> None:
    """The walk reaches the coefficients, the gains, the random factors and [expect]."""
    keys = {".".join(loc) for loc in FLOATS}
    for k in (
        "prediction.coefficients.mu",
        "prediction.coefficients.l1",
        "energy_control.kh",
        "random.wind_mps.sigma",
        "expect.x_tvv_m.max",
        "mass.gross_kg",
    ):
        assert k in keys
    assert len(keys) > 150


@pytest.mark.parametrize("loc", FLOATS, ids=".".join)
def test_every_number_field_has_a_finite_stated_range(loc: tuple[str, ...]) -> None:
    """Every number of the model states both finite ends of its range (what the message quotes;
    a seed's 2**31 - 1 is the largest)."""
    rng = field_range(loc)
    assert rng is not None, loc
    lo, hi = (float(str(v).lstrip("<>")) for v in rng)
    assert math.isfinite(lo) and math.isfinite(hi) and max(abs(lo), abs(hi)) <= 2**31 - 1, (
        loc,
        rng,
    )


@pytest.mark.parametrize("loc", FLOATS, ids=".".join)
def test_inf_nan_and_absurd_refused_by_name(loc: tuple[str, ...]) -> None:
    """inf, -inf, NaN and 1e308 in any number field: refused, the field named with its range."""
    key = ".".join(loc)
    for bad in BAD:
        with pytest.raises(ScenarioError) as exc:
            scenario_from_dict(nested(loc, bad))
        mine = [p for p in exc.value.problems if p.startswith(f"{key}:")]
        assert mine, (key, bad, exc.value.problems)
        assert "allowed:" in mine[0], mine


def test_strict_tables_refuse_non_finite_model_wide() -> None:
    """A float field with no declared range is still refused when infinite or NaN: the rule is
    the base model's, not each field's."""

    class Probe(Strict):
        x_m: float = 0.0

    for bad in (math.inf, math.nan):
        with pytest.raises(ValidationError):
            Probe(x_m=bad)


@pytest.mark.parametrize("name", ["mass_3sigma_pct", "cg_3sigma_pct"])
def test_campaign_options_refuse_non_finite(name: str) -> None:
    """The campaign's statistical options refuse inf and NaN by name."""
    for bad in BAD:
        with pytest.raises(ValidationError) as exc:
            StatsOptions.model_validate({name: bad})
        assert name in str(exc.value)


@pytest.mark.parametrize(
    "item",
    [
        "prediction.coefficients.mu=inf",
        "prediction.coefficients.l1=1e308",
        "prediction.coefficients.k0=nan",
        "energy_control.kh=-inf",
        "random.wind_mps.sigma=nan",
    ],
)
def test_a_set_override_is_refused_before_anything_runs(item: str, tmp_path: Path) -> None:
    """`run --set KEY=inf|nan|1e308`: exit 2, one line naming the key and its range, nothing
    written."""
    out = tmp_path / "out"
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "app",
            "run",
            "table1_070t_energetic",
            "--set",
            item,
            "--out",
            str(out),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2, (p.returncode, p.stderr)
    key = item.split("=")[0]
    assert f"error: {key}:" in p.stderr and "allowed:" in p.stderr, p.stderr
    assert not out.exists()


def test_the_api_refuses_non_finite_in_a_body(tmp_path: Path) -> None:
    """A request body with Infinity/NaN (JSON's extension tokens, which Python reads) or
    1e308 in a scenario or an override: 422 naming the field, no run queued."""
    srv = ApiServer(create_app(tmp_path / "results.sqlite"), "127.0.0.1", 0)
    srv.start()
    try:
        with httpx.Client(base_url=f"http://127.0.0.1:{srv.port}", timeout=30.0) as c:
            bodies = [
                (
                    '{"overrides": {"prediction.coefficients.mu": Infinity}}',
                    "prediction.coefficients.mu",
                ),
                (
                    '{"overrides": {"prediction.coefficients.k0": NaN}}',
                    "prediction.coefficients.k0",
                ),
                (
                    '{"overrides": {"prediction.coefficients.l1": 1e308}}',
                    "prediction.coefficients.l1",
                ),
                ('{"scenario": {"energy_control": {"kv": -Infinity}}}', "energy_control.kv"),
                ('{"scenario": {"random": {"wind_mps": {"sigma": NaN}}}}', "random.wind_mps.sigma"),
            ]
            for body, field in bodies:
                r = c.post("/runs", content=body, headers={"content-type": "application/json"})
                assert r.status_code == 422, (body, r.status_code, r.text)
                assert field in r.text, (body, r.text)
            r = c.post(
                "/campaigns",
                content='{"trials": 2, "mass_3sigma_pct": NaN}',
                headers={"content-type": "application/json"},
            )
            assert r.status_code == 422 and "mass_3sigma_pct" in r.text, r.text
    finally:
        srv.stop()


@pytest.mark.parametrize("text", ["inf", "-inf", "nan", "NaN", "1e999", "Infinity"])
def test_the_panel_refuses_non_finite_text(text: str) -> None:
    """The panel's number boxes refuse inf and NaN in any spelling: a message naming the field
    with its range, the draft's value kept."""
    specs = panel_fields(["tu204"], ["mu", "l1"])
    draft = Draft.of(Scenario(prediction={"correction": "energy"}))  # type: ignore[arg-type]
    for key in ("prediction.coefficients.mu", "mass.gross_kg", "energy_control.kh"):
        spec = next((s for s in specs if s.key == key), None)
        if spec is None:
            continue
        before = spec.value(draft.data, draft.scenario)
        assert not draft.edit(spec, text)
        (msg,) = draft.problems_for(spec)
        assert msg.startswith(f"{key}:") and "allowed" in msg, msg
        assert spec.value(draft.data, draft.scenario) == before


def test_the_panel_refuses_an_absurd_coefficient() -> None:
    """1e308 typed as a coefficient: refused by the model with the coefficient's range."""
    specs = panel_fields(["tu204"], ["l1"])
    spec = next(s for s in specs if s.key == "prediction.coefficients.l1")
    draft = Draft.of(Scenario(prediction={"correction": "energy"}))  # type: ignore[arg-type]
    assert not draft.edit(spec, "1e308")
    msgs = draft.problems_for(spec)
    assert msgs and "prediction.coefficients.l1" in msgs[0] and "-3.0 to 1.0" in msgs[0], msgs
