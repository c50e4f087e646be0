"""A campaign's report to share: one self-contained HTML file with its plots and tables."""

from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Any

import plotly.graph_objects as go
from plotly.subplots import make_subplots

from services.output import write_file_atomic
from services.results import Campaign, ResultsDB
from services.series_campaign import claim_lines, series_claims, series_figure, series_table


def _table(rows: list[tuple[str, str]]) -> str:
    body = "".join(
        f"<tr><td>{html.escape(a)}</td><td style='text-align:right'>{html.escape(b)}</td></tr>"
        for a, b in rows
    )
    return f"<table border='1' cellpadding='4' style='border-collapse:collapse'>{body}</table>"


def report_html(db: ResultsDB, camp: Campaign, summary: dict[str, Any]) -> str:
    """The report's HTML: provenance, moments with intervals, density, CDF, zones, inputs."""
    rows = [r for r in db.trials(camp.id) if r["status"] == "ok"]
    err = [r["outputs"]["tvv_error_m"] for r in rows if r["outputs"].get("tvv_error_m") is not None]
    mass = [
        r["inputs"]["mass.gross_kg"] / 1000.0
        for r in rows
        if r["outputs"].get("tvv_error_m") is not None
    ]
    cg = [r["inputs"]["mass.cg_mac"] for r in rows if r["outputs"].get("tvv_error_m") is not None]
    fig = make_subplots(
        rows=2,
        cols=2,
        subplot_titles=(
            "probability density of the X_TVV error",
            "distribution function",
            "5-zone histogram",
            "error against the mass drawn",
        ),
    )
    h = summary["histogram"]
    if h["edges"]:
        pairs = list(zip(h["edges"][:-1], h["edges"][1:], strict=True))
        fig.add_trace(
            go.Bar(
                x=[(a + b) / 2 for a, b in pairs],
                y=h["density"],
                width=[b - a for a, b in pairs],
                name="histogram",
            ),
            row=1,
            col=1,
        )
    if summary["kde"]["x"]:
        fig.add_trace(
            go.Scatter(x=summary["kde"]["x"], y=summary["kde"]["density"], name="kernel estimate"),
            row=1,
            col=1,
        )
    fig.add_trace(go.Scatter(x=summary["cdf"]["x"], y=summary["cdf"]["F"], name="F"), row=1, col=2)
    z = summary["zones"]
    if z:
        fig.add_trace(go.Bar(x=z["labels"], y=z["counts"], name="zones"), row=2, col=1)
    fig.add_trace(
        go.Scatter(
            x=mass,
            y=err,
            mode="markers",
            marker={"size": 4, "color": cg, "colorscale": "Viridis", "showscale": True},
            name="trials (colour: CG)",
        ),
        row=2,
        col=2,
    )
    bins = (
        f" ({len(h['edges']) - 1} bins of {h['bin_width']:.3g} m, {h['rule']})"
        if h["edges"]
        else ""
    )
    fig.update_xaxes(title_text=f"error, m{bins}", row=1, col=1)
    fig.update_xaxes(title_text="error, m", row=1, col=2)
    fig.update_xaxes(title_text="mass, t", row=2, col=2)
    fig.update_yaxes(title_text="error, m", row=2, col=2)
    fig.update_layout(height=850, showlegend=False, title_text=f"campaign {camp.id}")
    moments = [
        (
            k,
            f"{_num(summary[k]['value'])} (95 % CI {_num(summary[k]['ci_low'])} to "
            f"{_num(summary[k]['ci_high'])})",
        )
        for k in ("mean", "std", "skewness", "kurtosis")
    ]
    prov = [
        ("campaign", camp.id),
        ("scenario", f"{camp.scenario_name} ({camp.scenario_hash[:12]})"),
        ("seed", str(camp.seed)),
        ("options", ", ".join(f"{k} = {v}" for k, v in sorted(camp.options.items()))),
        ("random factors", _random_factors(camp)),
        ("code version", camp.code_version),
        ("created", camp.created_utc),
        (
            "trials stored / scored / failed",
            f"{summary['stored']} / {summary['scored']} / {summary['failed']}",
        ),
        ("outcomes", ", ".join(f"{k} {v}" for k, v in sorted(summary["outcomes"].items()))),
    ]
    zones = (
        [
            (lab, f"{c} ({100 * f:.1f} %)")
            for lab, c, f in zip(z["labels"], z["counts"], z["fractions"], strict=True)
        ]
        if z
        else []
    )
    verdicts = "".join(f"<li>{html.escape(_verdict(summary, k))}</li>" for k in VERDICTS)
    zone_bounds = (
        f"around the mean at ±{z['sigma_bounds'][3]:g} and ±{z['sigma_bounds'][2]:g} "
        "standard deviations"
        if z
        else "none: fewer than 2 scored trials"
    )
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>campaign "
        f"{html.escape(camp.id)}</title></head><body style='font-family:sans-serif'>"
        f"<h1>Statistical test of the X_TVV prediction</h1>{_table(prov)}"
        "<h2>Moments of the error (m), bootstrap 95 % intervals</h2>"
        f"{_table(moments)}<ul>{verdicts}</ul><p>Excess kurtosis standard error of a normal "
        f"sample of this size: {_num(summary['kurtosis_se_normal'])}. "
        f"Paper: {html.escape(summary['paper']['note'])}.</p>"
        f"<h2>Zones ({zone_bounds})</h2>{_table(zones)}"
        + fig.to_html(full_html=False, include_plotlyjs=True)
        + "<p>The aircraft is a stand-in model built from public figures, not certified data.</p>"
        "</body></html>"
    )


VERDICTS = {
    "mean": (
        "mean error",
        "biased (beyond the true point)",
        "biased (short of the true point)",
        "no bias shown",
    ),
    "skewness": (
        "skewness",
        "skewed to the right",
        "skewed to the left",
        "not distinguishable from symmetric",
    ),
    "kurtosis": (
        "excess kurtosis",
        "differs from normal (heavier tails)",
        "differs from normal (lighter tails)",
        "not distinguishable from normal",
    ),
}
"""Per moment: its name, then the words for an interval above 0, below 0, including 0."""


def _num(v: Any) -> str:
    """A number to 3 decimals, or words when there is none."""
    return f"{v:.3f}" if isinstance(v, int | float) and math.isfinite(v) else "not defined"


def _verdict(summary: dict[str, Any], key: str) -> str:
    """A moment judged against 0 in words, as its bootstrap 95 % interval says it."""
    name, above, below, includes = VERDICTS[key]
    v = summary["verdicts"][key]
    if v == "undefined":
        return f"{name}: not judged (too few trials for an interval)"
    words = {"above": above, "below": below, "includes": includes}[v]
    m = summary[key]
    side = "includes" if v == "includes" else "excludes"
    return (
        f"{name}: {words}; its 95 % interval {_num(m['ci_low'])} to {_num(m['ci_high'])} {side} 0"
    )


def _random_factors(camp: Campaign) -> str:
    """The nominal scenario's [random] table as one line (beyond mass and CG)."""
    table = json.loads(camp.scenario_json).get("random") or {}
    parts = [f"{k}: sigma {v['sigma']:g} {v['kind']}" for k, v in sorted(table.items()) if v]
    return "; ".join(parts) or "none beyond mass and CG"


def series_report_html(db: ResultsDB, camp: Campaign) -> str:
    """A series campaign's report: provenance, the claims checked, the plot, every point."""
    rows = series_table(db, camp)
    claims = series_claims(rows)

    def f(v: Any) -> str:
        return "-" if v is None else f"{v:.0f}"

    head = "".join(
        f"<th>{html.escape(h)}</th>"
        for h in (
            "mass, t",
            "obstacle height, m",
            "past the end, m",
            "engine failed",
            "X_TVV, m",
            "X_V1, m",
            "lead, m",
            "reserve, m",
            "outcome",
        )
    )
    body = "".join(
        "<tr>"
        + "".join(
            f"<td>{html.escape(c)}</td>"
            for c in (
                f"{r['mass_kg'] / 1000:.1f}",
                f"{r['obstacle_height_m']:.0f}",
                f"{r['obstacle_distance_m']:.0f}",
                "yes" if r["engine_failed"] else "no",
                f(r["x_tvv_m"]),
                f(r["x_v1_m"]),
                f(r["lead_m"]),
                f(r["runway_reserve_m"]),
                str(r["outcome"] or r["status"]),
            )
        )
        + "</tr>"
        for r in rows
    )
    prov = [
        ("campaign", camp.id),
        ("scenario", f"{camp.scenario_name} ({camp.scenario_hash[:12]})"),
        ("options", ", ".join(f"{k} = {v}" for k, v in sorted(camp.options.items()))),
        ("code version", camp.code_version),
        ("created", camp.created_utc),
        ("points stored", f"{len(rows)} of {camp.trials}"),
    ]
    claims_html = "".join(f"<li>{html.escape(line)}</li>" for line in claim_lines(claims))
    return (
        "<!doctype html><html><head><meta charset='utf-8'><title>series "
        f"{html.escape(camp.id)}</title></head><body style='font-family:sans-serif'>"
        f"<h1>Series of takeoffs</h1>{_table(prov)}"
        f"<h2>The paper's claims, on the all-engine points</h2><ul>{claims_html}</ul>"
        + series_figure(rows).to_html(full_html=False, include_plotlyjs=True)
        + "<h2>Every point (X from brake release; reserve L_res: the obstacle's position "
        "minus the predicted energy point)</h2>"
        f"<table border='1' cellpadding='4' style='border-collapse:collapse'><tr>{head}</tr>"
        f"{body}</table>"
        "<p>The aircraft is a stand-in model built from public figures, not certified data.</p>"
        "</body></html>"
    )


def write_series_report(db: ResultsDB, camp: Campaign, out: Path) -> None:
    """Write a series campaign's report atomically."""
    write_file_atomic(out, series_report_html(db, camp))


def write_report(db: ResultsDB, camp: Campaign, summary: dict[str, Any], out: Path) -> None:
    """Write the report atomically (a failed write leaves no half file)."""
    write_file_atomic(out, report_html(db, camp, summary))
