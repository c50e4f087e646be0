"""The browser stand's Statistics tab (the paper's Fig. 5 panel): set up and start a
statistical campaign on the draft scenario, follow its progress, read its plots and numbers,
and browse the earlier campaigns of the results database.

The numbers are `app.campaign.stats_summary` of the stored trials, nothing recomputed here;
the campaign itself runs in a child process (`ui.stats_job`). One `StatsController` per stand
polls the campaign, the database and the summaries in a thread of its own (4 Hz), never in
the publish loop; one `StatsView` per browser shows them. Setting up and starting is the
operator's; choosing a campaign to look at and the zone bounds are each browser's own.
"""

from __future__ import annotations

import html
import itertools
import math
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import viser

from ui.stats_job import MAX_TRIALS, CampaignJob, JobStatus, check_setup, max_workers

if TYPE_CHECKING:
    from ui.stand import ClientView, StandServer

POLL_HZ = 4.0
"""How often the controller reads the campaign's progress and refreshes the panels, per s."""
LIST_EVERY_S = 5.0
"""How often the campaign list is re-read from the database when no campaign runs, s."""
CHOOSE = "(choose a campaign)"
SUMMARY_CACHE = 16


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
    differs = summary["kurtosis_differs_from_normal"]
    se = summary["kurtosis_se_normal"]
    verdict = (
        f'<div id="st-kurt-normal" data-differs="{str(bool(differs)).lower()}">Excess kurtosis '
        f"{'<b>differs</b> from' if differs else 'is <b>not distinguishable</b> from'} a normal "
        f"distribution (|{_f(summary['kurtosis']['value'])}| against 1.96 × its standard error "
        f"{_f(se, 3)} for {summary['trials']} normal samples).</div>"
    )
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
    import plotly.graph_objects as go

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
    return _layout(fig, "Probability density of the X_TVV error", "error, m", "density, 1/m")


def cdf_figure(summary: dict[str, Any]) -> Any:
    """The empirical distribution function of the X_TVV error."""
    import plotly.graph_objects as go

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
    import plotly.graph_objects as go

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


def _layout(fig: Any, title: str, x: str, y: str) -> Any:
    fig.update_layout(
        title={"text": title, "font": {"size": 13}},
        margin={"l": 50, "r": 10, "t": 36, "b": 40},
        height=250,
        showlegend=False,
        template="plotly_white",
        bargap=0.05,
    )
    fig.update_xaxes(title_text=x)
    fig.update_yaxes(title_text=y)
    return fig


def _set(handle: Any, value: Any) -> None:
    """Set a GUI input's value from the server."""
    handle.value = value


class StatsController:
    """The stand's statistics: the campaign job, the database and the summaries (one thread)."""

    def __init__(self, app: StandServer, db_path: Path) -> None:
        self.app = app
        self.db_path = db_path
        self.job = CampaignJob(db_path)
        self.db: Any = None
        self.db_error = ""
        self.campaigns: list[dict[str, Any]] = []
        self.labels: list[str] = [CHOOSE]
        self.by_label: dict[str, str] = {}
        self._summaries: dict[tuple[Any, ...], tuple[str, dict[str, Any] | None]] = {}
        self._progress = progress_html(self.job.status)
        self._list_at = 0.0
        self._stop = threading.Event()
        self._lock = threading.RLock()
        if db_path.exists():  # otherwise created by the first campaign, not by looking
            self._open_db()
        self._refresh_list()
        self._thread = threading.Thread(target=self._loop, name="stand-stats", daemon=True)
        self._thread.start()

    def _open_db(self) -> None:
        from app.results import ResultsDB

        try:
            self.db = ResultsDB(self.db_path)
            self.db_error = ""
        except Exception as exc:
            self.db, self.db_error = None, f"results database {self.db_path}: {exc}"

    def close(self) -> None:
        """Stop the polling thread and any running campaign."""
        self._stop.set()
        self._thread.join(timeout=5.0)
        self.job.close()

    @property
    def progress(self) -> str:
        """The progress block every browser shows."""
        return self._progress

    # --- operator actions -----------------------------------------------------------------
    def start(self, values: dict[str, Any]) -> str:
        """Start a campaign on the draft scenario; "" when started, else why not."""
        if self.db is None:
            self._open_db()
            if self.db is None:
                return self.db_error
        setup, problems = check_setup(**values)
        if setup is None:
            return "; ".join(problems)
        with self.app.lock:
            d = self.app.draft
            if not d.valid or d.scenario is None:
                return "the draft scenario has problems (see the Scenario tab); no campaign started"
            sc = d.scenario
            name = self.app.loaded_name
        with self._lock:
            try:
                msg = self.job.start(sc.model_dump_json(), name, setup)
            except Exception as exc:  # a bad draft or options: a message, not a crash
                msg = f"cannot start the campaign: {type(exc).__name__}: {exc}"
            if msg:
                return msg
            cid = self.job.status.campaign_id
        for v in self._views():
            v.follow(cid)
        self._push_progress(self.job.status)
        return ""

    def stop(self) -> str:
        """Ask the running campaign to stop after its trials in flight."""
        with self._lock:
            return self.job.stop()

    # --- the thread ------------------------------------------------------------------------
    def _views(self) -> list[StatsView]:
        return [v.stats for v in list(self.app.views.values()) if getattr(v, "stats", None)]

    def _loop(self) -> None:
        period = 1.0 / POLL_HZ
        was_active = False
        while not self._stop.wait(period):
            try:
                with self._lock:
                    st = self.job.poll()
                self._push_progress(st)
                now = time.monotonic()
                ended = was_active and not st.active
                was_active = st.active
                if ended or now - self._list_at > (1.0 if st.active else LIST_EVERY_S):
                    self._refresh_list()
                for v in self._views():
                    v.tick()
                    self._serve(v, st)
            except Exception as exc:  # shown, never fatal to the stand
                print(f"stand: statistics error: {type(exc).__name__}: {exc}")

    def _push_progress(self, st: JobStatus) -> None:
        text = progress_html(st)
        if text != self._progress:
            self._progress = text
            for v in self._views():
                v.show_progress(text)

    def _refresh_list(self) -> None:
        self._list_at = time.monotonic()
        if self.db is None and self.db_path.exists():  # another program made it meanwhile
            self._open_db()
        if self.db is None:
            return
        try:
            camps = self.db.campaigns()
        except Exception as exc:
            self.db_error = f"results database {self.db_path}: {exc}"
            return
        labels = [CHOOSE] + [campaign_label(c) for c in camps]
        self.campaigns = camps
        self.by_label = {campaign_label(c): c["id"] for c in camps}
        if labels != self.labels:
            self.labels = labels
            for v in self._views():
                v.set_options(labels)

    def label_of(self, cid: str) -> str | None:
        """The browse list's entry of a campaign id, if listed."""
        for label, i in self.by_label.items():
            if i == cid:
                return label
        return None

    def _serve(self, v: StatsView, st: JobStatus) -> None:
        """Give a browser what it asks to see (its campaign, its zone bounds)."""
        cid = v.selected
        if cid is None:
            key: tuple[Any, ...] = ("none",)
            if key != v.shown:
                v.show_text("", key)
            return
        if st.active and cid == st.campaign_id:
            key = ("running", cid)
            if key != v.shown:
                v.show_text("The campaign is running: its plots and numbers come at its end.", key)
            return
        row = next((c for c in self.campaigns if c["id"] == cid), None)
        stored = row["done"] if row is not None else -1
        key = ("summary", cid, stored, v.zones)
        if key == v.shown:
            return
        text, summary = self.summary(cid, stored, v.zones, row)
        if summary is None:
            v.show_text(text, key)
        else:
            v.show_summary(text, summary, key)

    def summary(
        self, cid: str, stored: int, zones: tuple[float, float], row: dict[str, Any] | None
    ) -> tuple[str, dict[str, Any] | None]:
        """A campaign's HTML block and, for a statistical one, its summary (cached)."""
        key = (cid, stored, zones)
        if key in self._summaries:
            return self._summaries[key]
        out: tuple[str, dict[str, Any] | None]
        try:
            from app.campaign import series_claims, series_table, stats_summary

            camp = self.db.campaign(cid) if self.db is not None else None
            if camp is None:
                out = (f"&#x26A0; campaign {html.escape(cid)} is not in {self.db_path}", None)
            elif camp.kind == "series":
                rows = series_table(self.db, camp)
                out = (series_html(camp.id, series_claims(rows), len(rows)), None)
            elif camp.kind != "stats":
                out = (f"campaign {html.escape(camp.id)}: kind {html.escape(camp.kind)}", None)
            else:
                s = stats_summary(self.db, camp, zones=zones)
                if s["scored"] == 0:
                    out = (
                        f"campaign {html.escape(camp.id[:10])}: no scored trials yet "
                        f"({s['stored']} stored, {s['failed']} failed)",
                        None,
                    )
                else:
                    part = (
                        f"partial: {s['stored']} of {camp.trials} trials stored (start it again "
                        f"with seed {camp.seed} to complete it)"
                        if s["stored"] < camp.trials
                        else ""
                    )
                    out = (summary_html(s, part), s)
        except Exception as exc:  # a broken campaign shows its reason
            out = (
                f"&#x26A0; cannot summarise {html.escape(cid)}: {type(exc).__name__}: {exc}",
                None,
            )
        self._summaries[key] = out
        while len(self._summaries) > SUMMARY_CACHE:
            self._summaries.pop(next(iter(self._summaries)))
        return out


class StatsView:
    """One browser's Statistics tab (built inside the tab's context)."""

    def __init__(self, ctrl: StatsController, view: ClientView) -> None:
        self.ctrl = ctrl
        self.view = view
        self.client = view.client
        self.selected: str | None = None
        self.zones: tuple[float, float] = (1.0, 2.0)
        self.shown: tuple[Any, ...] | None = None
        self._plots: list[Any] = []
        self._scenario_text = ""
        g = self.client.gui
        with g.add_folder("New campaign", expand_by_default=True):
            self.scenario_md = g.add_markdown("")
            self.trials = g.add_number(
                "Trials", 1000, step=1, hint=f"allowed 1 to {MAX_TRIALS} (the paper: 1000)"
            )
            self.mass = g.add_number(
                "Mass 3σ, % of nominal", 5.0, step=0.5, hint="allowed 0 to 30 (the paper: 5)"
            )
            self.cg = g.add_number(
                "CG 3σ, % of nominal", 10.0, step=0.5, hint="allowed 0 to 60 (the paper: 10)"
            )
            self.dist = g.add_dropdown(
                "Distribution", ("normal", "uniform"), initial_value="normal"
            )
            self.seed = g.add_text("Seed (empty: random)", "")
            self.workers = g.add_number(
                "Workers (processes)",
                1,
                step=1,
                hint=f"allowed 1 to {max_workers()}; 1 keeps a live takeoff at its pace",
            )
            self.start_btn = g.add_button(
                "Start campaign", icon=viser.Icon.CHART_HISTOGRAM, color="green"
            )
            self.stop_btn = g.add_button("Stop campaign", icon=viser.Icon.PLAYER_STOP)
            self.msg = g.add_markdown("")
        self.progress = g.add_html(ctrl.progress)
        with g.add_folder("Results", expand_by_default=True):
            self.pick = g.add_dropdown("Campaign", ctrl.labels, initial_value=CHOOSE)
            self.inner = g.add_number("Centre zone, ± σ", 1.0, step=0.1)
            self.outer = g.add_number("Outer zones from, ± σ", 2.0, step=0.1)
            self.zone_msg = g.add_markdown("", visible=False)
            self.result = g.add_html("")
            self.plot_folder = g.add_folder("Plots", expand_by_default=True, visible=False)
        self.start_btn.on_click(lambda e: view._guard(e, self._on_start))
        self.stop_btn.on_click(lambda e: view._guard(e, self._on_stop))
        self.pick.on_update(self._on_pick)
        self.inner.on_update(self._on_zones)
        self.outer.on_update(self._on_zones)
        self.operator_controls = [
            self.trials,
            self.mass,
            self.cg,
            self.dist,
            self.seed,
            self.workers,
            self.start_btn,
            self.stop_btn,
        ]
        st = ctrl.job.status
        if st.campaign_id:
            self.follow(st.campaign_id)
        self.tick()

    # --- from the browser ----------------------------------------------------------------------
    def _on_start(self, e: Any) -> None:
        self.msg.content = "starting..."
        msg = self.ctrl.start(
            {
                "trials": self.trials.value,
                "mass_3sigma_pct": self.mass.value,
                "cg_3sigma_pct": self.cg.value,
                "dist": self.dist.value,
                "seed": self.seed.value,
                "workers": self.workers.value,
            }
        )
        self.msg.content = "\n\n".join(f"&#x26A0; {p}" for p in msg.split("; ")) if msg else ""

    def _on_stop(self, e: Any) -> None:
        msg = self.ctrl.stop()
        self.msg.content = f"&#x26A0; {msg}" if msg else ""

    def _on_pick(self, e: Any) -> None:
        label = self.pick.value
        self.selected = self.ctrl.by_label.get(label) if label != CHOOSE else None

    def _on_zones(self, e: Any) -> None:
        try:
            inner, outer = float(self.inner.value), float(self.outer.value)
        except (TypeError, ValueError):
            inner, outer = math.nan, math.nan
        if not (0.0 < inner < outer <= 10.0):
            self.zone_msg.content = (
                f"&#x26A0; zones: centre ± {self.inner.value} σ, outer from ± {self.outer.value} σ "
                "(allowed: 0 < centre < outer ≤ 10)"
            )
            self.zone_msg.visible = True
            return
        self.zone_msg.visible = False
        self.zones = (inner, outer)

    # --- from the controller -------------------------------------------------------------------
    def follow(self, cid: str) -> None:
        """Show this campaign (a new one started in the stand)."""
        self.selected = cid
        label = self.ctrl.label_of(cid)
        if label is not None and self.pick.value != label:
            _set(self.pick, label)

    def set_options(self, labels: list[str]) -> None:
        """The browse list changed (a new campaign, another program's)."""
        keep = self.pick.value
        self.pick.options = labels
        want = self.ctrl.label_of(self.selected) if self.selected else None
        value = want or (keep if keep in labels else CHOOSE)
        if self.pick.value != value:
            _set(self.pick, value)

    def tick(self) -> None:
        """Refresh the line about the draft scenario the next campaign would use."""
        d = self.ctrl.app.draft
        sc = d.scenario
        if not d.valid or sc is None:
            text = "&#x26A0; The draft scenario has problems (see the Scenario tab)."
        else:
            text = (
                f"On the draft scenario (Scenario tab): **{self.ctrl.app.loaded_name}**, "
                f"{sc.mass.gross_kg / 1000:.1f} t, CG {sc.mass.cg_mac:.3f} MAC, "
                f"{sc.procedure.style}."
            )
        if self.ctrl.db_error:
            text += f"\n\n&#x26A0; {self.ctrl.db_error}"
        if text != self._scenario_text:
            self._scenario_text = text
            self.scenario_md.content = text

    def show_progress(self, text: str) -> None:
        """The campaign's progress block."""
        self.progress.content = text

    def show_text(self, text: str, key: tuple[Any, ...]) -> None:
        """A campaign without plots (running, a series, a problem)."""
        self.shown = key
        self.result.content = text
        self.plot_folder.visible = False

    def show_summary(self, text: str, summary: dict[str, Any], key: tuple[Any, ...]) -> None:
        """A statistical campaign's numbers and plots."""
        self.shown = key
        figs = [density_figure(summary), cdf_figure(summary), zones_figure(summary)]
        with self.client.atomic():
            self.result.content = text
            if not self._plots:  # plotly's script (~3 MB) goes to a browser only when needed
                with self.plot_folder:
                    self._plots = [
                        self.client.gui.add_plotly(f, aspect=1.5, config={"displaylogo": False})
                        for f in figs
                    ]
            else:
                for h, f in zip(self._plots, figs, strict=True):
                    h.figure = f
            self.plot_folder.visible = True
