"""The Statistics tab's HTML blocks and plotly figures, built from a campaign's numbers.

Pure builders: the progress of the running campaign, the statistical module's table (moments
with bootstrap intervals, zones, the verdicts of the mean, skewness and kurtosis against 0, each
the one its interval gives), a series campaign's claims, and the density (bins by the rule the
summary states), distribution-function and 5-zone plots, their titles below plotly's toolbar. They take `services.campaign_job.JobStatus`
and `services.stats_campaign.stats_summary` as they are, nothing recomputed; the element ids
and data attributes are what the browser tests read. The tab itself is ui/stats_panel.py.
"""

from __future__ import annotations

import html
import itertools
import math
from typing import Any

import plotly.graph_objects as go

from services.campaign_job import JobStatus


def _f(v: Any, nd: int = 2) -> str:
    """A number for the table (a dash when missing or not finite)."""
    if v is None or not isinstance(v, int | float) or not math.isfinite(v):
        return "&#x2014;"
    return f"{v:.{nd}f}"


def _duration(s: float | None) -> str:
    if s is None or not math.isfinite(s):
        return "&#x2014;"
    s = max(0.0, s)
    m, sec = divmod(round(s), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"


def campaign_label(c: dict[str, Any]) -> str:
    """A campaign as the browse list shows it: id, kind, trials, date, scenario."""
    date = str(c["created_utc"]).replace("T", " ")[:16]
    return f"{c['id'][:10]} · {c['kind']} · {c['trials']} trials · {date} UTC · {c['scenario']}"


def progress_html(st: JobStatus) -> str:
    """The running (or last) campaign's progress: done/total, trials per second, time left."""
    if st.state == "idle":
        return (
            '<div id="st-progress" data-state="idle" data-done="0" data-total="0" '
            'style="padding:0 0.75em">'
            "No campaign started from this stand yet.</div>"
        )
    pct = 100.0 * st.done / st.total if st.total else 0.0
    colour = {"failed": "#c62828", "stopped": "#ef6c00", "done": "#2e7d32"}.get(st.state, "#1565c0")
    word = {
        "starting": "STARTING",
        "running": "RUNNING",
        "done": "DONE",
        "stopped": "STOPPED",
        "failed": "FAILED",
    }[st.state]
    seed = f"seed {st.seed}" + (" (drawn)" if st.seed_drawn else "")
    rate = f"{st.trials_per_s:.1f} trials/s" if st.trials_per_s else "&#x2014; trials/s"
    left = f"{_duration(st.time_left_s)} left" if st.active else f"took {_duration(st.elapsed_s)}"
    o = st.options
    opts = (
        f"mass 3σ {o.get('mass_3sigma_pct')} %, CG 3σ {o.get('cg_3sigma_pct')} %, "
        f"{o.get('dist')}, {st.workers} worker{'s' if st.workers != 1 else ''}"
    )
    msg = (
        f'<div id="st-progress-msg" style="color:{colour}">&#x26A0; {html.escape(st.message)}</div>'
        if st.message
        else ""
    )
    return (
        f'<div id="st-progress" data-state="{st.state}" data-done="{st.done}" '
        f'data-total="{st.total}" data-failures="{st.failures}" data-campaign="{st.campaign_id}" '
        f'data-seed="{st.seed}" style="padding:0 0.75em">'
        f"<div><b>{word}</b> campaign {html.escape(st.campaign_id[:10])} on "
        f"{html.escape(st.scenario)}, {seed}</div>"
        f'<div style="background:#e0e0e0;height:12px;border-radius:3px;margin:3px 0">'
        f'<div style="width:{pct:.1f}%;background:{colour};height:12px;border-radius:3px"></div></div>'
        f'<div><span id="st-done">{st.done} / {st.total}</span> trials ({pct:.0f} %) · '
        f'<span id="st-rate">{rate}</span> · <span id="st-left">{left}</span> · '
        f'<span id="st-failures">{st.failures} failed</span></div>'
        f'<div style="color:#555;font-size:0.9em">{html.escape(opts)}</div>{msg}</div>'
    )


def summary_html(summary: dict[str, Any], partial_note: str = "") -> str:
    """The statistical module's table: moments with bootstrap 95 % intervals, zones, verdicts."""
    rows = []
    names = {
        "mean": ("mean", "m"),
        "std": ("std", "m"),
        "skewness": ("skewness", ""),
        "kurtosis": ("excess kurtosis", ""),
    }
    for key, (label, unit) in names.items():
        m = summary[key]
        rows.append(
            f'<tr><td style="padding:1px 6px 1px 0">{label}</td>'
            f'<td id="st-{key}" data-value="{m["value"]!r}" style="font-weight:600;'
            f'text-align:right">{_f(m["value"])}{" " + unit if unit else ""}</td>'
            f'<td style="padding-left:6px;color:#555">{_f(m["ci_low"])} to {_f(m["ci_high"])}</td></tr>'
        )
    verdict = "".join(verdict_html(summary, key) for key in ("mean", "skewness", "kurtosis"))
    z = summary.get("zones")
    zone_rows = ""
    if z:
        b = z["bounds"]
        spans = [
            f"&lt; {b[0]:.1f}",
            f"{b[0]:.1f} to {b[1]:.1f}",
            f"{b[1]:.1f} to {b[2]:.1f}",
            f"{b[2]:.1f} to {b[3]:.1f}",
            f"&gt; {b[3]:.1f}",
        ]
        zone_rows = "".join(
            f"<tr><td>{html.escape(lab)}</td><td>{span} m</td>"
            f'<td style="text-align:right">{c}</td><td style="text-align:right">{100 * fr:.1f} %</td></tr>'
            for lab, span, c, fr in zip(
                z["labels"], spans, z["counts"], z["fractions"], strict=True
            )
        )
        sb = z["sigma_bounds"]
        zone_rows = (
            f'<div style="margin-top:4px">Zones around the mean at ±{sb[3]:g} σ and ±{sb[2]:g} σ:</div>'
            f'<table id="st-zones" style="font-size:0.9em">{zone_rows}</table>'
        )
    outcomes = ", ".join(f"{k} {v}" for k, v in sorted(summary["outcomes"].items()))
    note = (
        f'<div style="color:#ef6c00">&#x26A0; {html.escape(partial_note)}</div>'
        if partial_note
        else ""
    )
    return (
        f'<div id="st-summary" data-campaign="{html.escape(summary["campaign"])}">'
        f"<div><b>X_TVV error</b>, campaign {html.escape(summary['campaign'][:10])} "
        f"({html.escape(str(summary['scenario']))}, seed {summary['seed']})</div>{note}"
        f'<div id="st-counts">{summary["scored"]} scored of {summary["stored"]} stored, '
        f"{summary['failed']} failed; {html.escape(outcomes)}</div>"
        '<table style="border-collapse:collapse"><tr><td></td><td style="text-align:right">'
        'value</td><td style="padding-left:6px">bootstrap 95 % CI</td></tr>'
        f"{''.join(rows)}</table>{verdict}"
        f'<div style="color:#555;font-size:0.9em">Paper: {html.escape(summary["paper"]["note"])}</div>'
        f"{zone_rows}</div>"
    )


VERDICT_WORDS = {
    "mean": (
        "Mean error",
        "<b>biased</b>: the predicted point lies on average beyond the true one",
        "<b>biased</b>: the predicted point lies on average short of the true one",
        "<b>no bias</b> shown",
        " m",
    ),
    "skewness": (
        "Skewness",
        "<b>skewed</b> to the right (a longer tail beyond the mean)",
        "<b>skewed</b> to the left (a longer tail short of the mean)",
        "<b>not distinguishable</b> from a symmetric distribution",
        "",
    ),
    "kurtosis": (
        "Excess kurtosis",
        "<b>differs</b> from a normal distribution (heavier tails)",
        "<b>differs</b> from a normal distribution (lighter tails)",
        "<b>not distinguishable</b> from a normal distribution",
        "",
    ),
}
"""Per moment: its name, then the words for an interval above 0, below 0, including 0, unit."""


def verdict_html(summary: dict[str, Any], key: str) -> str:
    """One moment's verdict against 0, in words, as its bootstrap 95 % interval says it."""
    name, above, below, includes, unit = VERDICT_WORDS[key]
    m = summary[key]
    v = summary["verdicts"][key]  # predictors.statistics.interval_verdict of the interval shown
    if v == "undefined":
        words, why = "not judged", "too few trials for an interval"
    else:
        words = {"above": above, "below": below, "includes": includes}[v]
        why = (
            f"its 95 % interval {_f(m['ci_low'])} to {_f(m['ci_high'])}{unit} "
            f"{'includes' if v == 'includes' else 'excludes'} 0"
        )
    eid = "st-kurt-normal" if key == "kurtosis" else f"st-verdict-{key}"
    differs = "true" if v in ("above", "below") else "false"
    return (
        f'<div id="{eid}" data-verdict="{v}" data-differs="{differs}">{name}: {words} '
        f"({why}).</div>"
    )


def series_html(camp_id: str, claims: dict[str, Any], rows: int) -> str:
    """A series campaign: the paper's claims checked on its points (plots: the report)."""
    names = {
        "beyond_1500_m_energy_before_vr": "obstacle beyond 1500 m: energy sufficient before VR",
        "beyond_2000_m_from_the_start": "obstacle beyond 2000 m: practically from the start",
    }
    body = "".join(
        f"<tr><td>{html.escape(names.get(k, k))}</td><td style='text-align:right'>"
        f"{c['held']} / {c['points']}</td><td><b>{'holds' if c['holds'] else 'does not hold'}</b>"
        "</td></tr>"
        for k, c in claims.items()
    )
    return (
        f'<div id="st-series" data-campaign="{html.escape(camp_id)}"><b>Series</b> {html.escape(camp_id[:10])}, '
        f"{rows} points stored. The paper's claims on the all-engine points:"
        f"<table>{body}</table><div style='color:#555'>series: see report "
        f"(<code>python -m app campaign series --plot FILE.html</code>).</div></div>"
    )


def density_figure(summary: dict[str, Any]) -> Any:
    """Histogram of the X_TVV error (probability density) with its kernel estimate."""
    fig = go.Figure()
    h = summary["histogram"]
    if h["edges"]:
        e = h["edges"]
        centres = [(a + b) / 2 for a, b in itertools.pairwise(e)]
        fig.add_trace(
            go.Bar(
                x=centres,
                y=h["density"],
                width=[b - a for a, b in itertools.pairwise(e)],
                name="histogram",
                marker_color="#90caf9",
            )
        )
    if summary["kde"]["x"]:
        fig.add_trace(
            go.Scatter(
                x=summary["kde"]["x"],
                y=summary["kde"]["density"],
                name="kernel density",
                line={"color": "#0d47a1", "width": 2},
            )
        )
    x_title = "error, m"
    if h["edges"]:
        x_title += f" · {len(h['edges']) - 1} bins of {h['bin_width']:.3g} m, by {h['rule']}"
    return _layout(fig, "Probability density of the X_TVV error", x_title, "density, 1/m")


def cdf_figure(summary: dict[str, Any]) -> Any:
    """The empirical distribution function of the X_TVV error."""
    fig = go.Figure(
        go.Scatter(
            x=summary["cdf"]["x"],
            y=summary["cdf"]["F"],
            mode="lines",
            line={"shape": "hv", "color": "#1b5e20", "width": 2},
            name="F",
        )
    )
    return _layout(fig, "Distribution function", "error, m", "F")


def zones_figure(summary: dict[str, Any]) -> Any:
    """The paper's 5-zone histogram: counts below, in and above the centre zone."""
    z = summary.get("zones") or {"labels": [], "counts": []}
    fig = go.Figure(
        go.Bar(
            x=z["labels"],
            y=z["counts"],
            text=z["counts"],
            marker_color=["#ef9a9a", "#ffcc80", "#a5d6a7", "#ffcc80", "#ef9a9a"][
                : len(z["labels"])
            ],
        )
    )
    return _layout(fig, "5-zone histogram", "zone", "trials")


PLOT_CONFIG = {"displaylogo": False, "displayModeBar": True}
"""plotly's options for the tab's plots: the toolbar always shown, above the title."""
TOP_MARGIN_PX = 78
"""Room above the plot area: plotly's toolbar (about 30 px) on top, the title below it."""


def _layout(fig: Any, title: str, x: str, y: str) -> Any:
    """The tab's plot style: the title just above the plot area, clear of the toolbar above it."""
    fig.update_layout(
        title={
            "text": title,
            "font": {"size": 15},
            "x": 0.0,
            "xref": "paper",
            "xanchor": "left",
            "y": 1.0,
            "yref": "paper",
            "yanchor": "bottom",
            "pad": {"b": 10},
        },
        margin={"l": 60, "r": 20, "t": TOP_MARGIN_PX, "b": 56},
        showlegend=False,
        template="plotly_white",
        bargap=0.05,
    )
    fig.update_xaxes(title_text=x)
    fig.update_yaxes(title_text=y)
    return fig
