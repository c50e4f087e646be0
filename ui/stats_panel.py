"""The browser stand's Statistics tab (the paper's Fig. 5 panel): set up and start a
statistical campaign on the draft scenario, follow its progress, read its plots and numbers,
and browse the earlier campaigns of the results database.

The numbers are `services.stats_campaign.stats_summary` of the stored trials, nothing
recomputed here; the campaign itself runs in a child process (`services.campaign_job`). One
`StatsController` per stand polls the campaign, the database and the summaries in a thread of
its own (4 Hz), never in the publish loop; one `StatsView` per browser shows them, as the HTML
blocks and plots of ui/stats_html.py. Setting up and starting is the operator's; choosing a
campaign to look at and the zone bounds are each browser's own. The controller sees the stand
through `StatsHost` (its draft scenario and its browsers' tabs); a view gets its browser's
client and a guard that lets only the operator's clicks through.
"""

from __future__ import annotations

import html
import math
import threading
import time
from collections.abc import Callable
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any, Protocol

import viser

from dynamics.scenario_fields import bounds, choices, field_range
from dynamics.scenario_input import derive
from services.campaign_job import CampaignJob, JobStatus
from services.limits import BROWSER_CAMPAIGN
from services.results import ResultsDatabaseError, ResultsDB
from services.series_campaign import series_claims, series_table
from services.stats_campaign import StatsOptions, stats_summary
from ui.fields import Draft, number_text, parse_number
from ui.stats_html import (
    PLOT_CONFIG,
    campaign_label,
    cdf_figure,
    density_figure,
    progress_html,
    series_html,
    summary_html,
    zones_figure,
)
from ui.stats_setup import check_setup, max_workers

POLL_HZ = 4.0
"""How often the controller reads the campaign's progress and refreshes the panels, per s."""
LIST_EVERY_S = 5.0
"""How often the campaign list is re-read from the database when no campaign runs, s."""
CHOOSE = "(choose a campaign)"
SUMMARY_CACHE = 16
PLOT_ASPECT = 0.28
"""A plot's height over its width in the plots window (viser draws height = width x aspect)."""
PLOTS_STYLE = """<style>
.mantine-Modal-root:has(#st-plots) .mantine-Modal-overlay { background: #fff; opacity: 1; }
.mantine-Modal-content:has(#st-plots) { flex: 0 0 96vw; max-width: 96vw; }
</style><div id="st-plots"></div>"""
"""The plots window over the whole page: 96 % of its width, on an opaque backdrop that hides
the 3D view (a stale takeoff) while the plots are shown. viser's modal has no size of its own
to set, so its content is widened by this rule, which applies only to the modal holding
#st-plots."""

Guard = Callable[[Any, Callable[[Any], None]], None]
"""guard(event, callback): calls callback(event) when the event's browser is the operator."""


class StatsHost(Protocol):
    """What the Statistics tab needs of the stand: its draft scenario and its browsers' tabs."""

    @property
    def lock(self) -> AbstractContextManager[Any]:
        """The stand's lock, held while the draft and its name are read together."""

    @property
    def draft(self) -> Draft:
        """The scenario being edited in the panel, which a new campaign runs on."""

    @property
    def loaded_name(self) -> str:
        """The draft's name (of the file it was loaded from, or as saved)."""

    def stats_views(self) -> list[StatsView]:
        """Every connected browser's Statistics tab."""


def _set(handle: Any, value: Any) -> None:
    """Set a GUI input's value from the server."""
    handle.value = value


def _hint(name: str, paper: float) -> str:
    """A campaign option's range as the panel states it, with the paper's value."""
    rng = field_range((name,), root=StatsOptions)
    lo, hi = rng if rng is not None else ("?", "?")
    return f"allowed {lo:g} to {hi:g} (the paper: {paper:g})"


class StatsController:
    """The stand's statistics: the campaign job, the database and the summaries (one thread)."""

    def __init__(self, host: StatsHost, db_path: Path) -> None:
        self.host = host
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
        try:
            self.db = ResultsDB(self.db_path)
            self.db_error = ""
        except ResultsDatabaseError as exc:  # names the file and what to do
            self.db, self.db_error = None, str(exc)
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
        with self.host.lock:
            d = self.host.draft
            if not d.valid or d.scenario is None:
                return "the draft scenario has problems (see the Scenario tab); no campaign started"
            sc = d.scenario
            name = self.host.loaded_name
        if setup.gust_mps > 0.0:  # a random factor of the campaign: the draft itself unchanged
            sc = derive(sc, {"random.gust_mps": {"sigma": setup.gust_mps, "kind": "normal"}})
        with self._lock:
            try:
                msg = self.job.start(
                    sc.model_dump_json(), name, setup.options, setup.seed, setup.workers
                )
            except Exception as exc:  # a bad draft or options: a message, not a crash
                msg = f"cannot start the campaign: {type(exc).__name__}: {exc}"
            if msg:
                return msg
            cid = self.job.status.campaign_id
        for v in self._views():
            v.follow(cid)
            v.set_running(True)
        self._push_progress(self.job.status)
        return ""

    def stop(self) -> str:
        """Ask the running campaign to stop after its trials in flight."""
        with self._lock:
            return self.job.stop()

    # --- the thread ------------------------------------------------------------------------
    def _views(self) -> list[StatsView]:
        return self.host.stats_views()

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
                    v.set_running(st.active)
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


def typed(text: Any) -> Any:
    """A number box's text as the number written ("1e3": 1000.0), else the text itself, for
    the campaign's check to refuse by its field ("abc", "12abc", "inf")."""
    v = parse_number(str(text))
    return v if v is not None else str(text)


class StatsView:
    """One browser's Statistics tab (built inside the tab's context)."""

    def __init__(self, ctrl: StatsController, client: viser.ClientHandle, guard: Guard) -> None:
        self.ctrl = ctrl
        self.client = client
        self.selected: str | None = None
        self.zones: tuple[float, float] = (1.0, 2.0)
        self.shown: tuple[Any, ...] | None = None
        self._plots: list[Any] = []
        self._modal: Any = None  # the plots window while it is open
        self._summary: dict[str, Any] | None = None  # the summary whose plots are offered
        self._plots_lock = threading.Lock()
        self._buttons_lock = threading.Lock()
        self._scenario_text = ""
        g = self.client.gui
        with g.add_folder("New campaign", expand_by_default=True):
            self.scenario_md = g.add_markdown("")
            paper = StatsOptions()  # the paper's test, and each option's range
            self.trials = g.add_text(
                "Trials",
                number_text(paper.trials),
                hint=f"allowed 1 to {BROWSER_CAMPAIGN.max_trials} (the paper: {paper.trials})",
            )
            self.mass = g.add_text(
                "Mass 3σ, % of nominal",
                number_text(paper.mass_3sigma_pct),
                hint=_hint("mass_3sigma_pct", paper.mass_3sigma_pct),
            )
            self.cg = g.add_text(
                "CG 3σ, % of nominal",
                number_text(paper.cg_3sigma_pct),
                hint=_hint("cg_3sigma_pct", paper.cg_3sigma_pct),
            )
            self.dist = g.add_dropdown(
                "Distribution", choices("dist", root=StatsOptions), initial_value=paper.dist
            )
            lo, hi = bounds("weather.gust_mps")
            self.gust = g.add_text(
                "Gusts σ, m/s",
                "0",
                hint=f"allowed {lo:g} to {hi:g}; each trial its own gust history (0: none)",
            )
            self.seed = g.add_text("Seed (empty: random)", "")
            self.workers = g.add_text(
                "Workers (processes)",
                "1",
                hint=f"allowed 1 to {max_workers()}; 1 keeps a live takeoff at its pace",
            )
            self.start_btn = g.add_button(
                "Start campaign", icon=viser.Icon.CHART_HISTOGRAM, color="green"
            )
            self.stop_btn = g.add_button(
                "Stop campaign", icon=viser.Icon.PLAYER_STOP, color="red", disabled=True
            )
            self.msg = g.add_markdown("")
        self.progress = g.add_html(ctrl.progress)
        with g.add_folder("Results", expand_by_default=True):
            self.pick = g.add_dropdown("Campaign", ctrl.labels, initial_value=CHOOSE)
            self.inner = g.add_text("Centre zone, ± σ", "1")
            self.outer = g.add_text("Outer zones from, ± σ", "2")
            self.zone_msg = g.add_markdown("", visible=False)
            self.result = g.add_html("")
            self.plots_btn = g.add_button(
                "Show plots", icon=viser.Icon.CHART_HISTOGRAM, visible=False
            )
        self.start_btn.on_click(lambda e: guard(e, self._on_start))
        self.stop_btn.on_click(lambda e: guard(e, self._on_stop))
        self.plots_btn.on_click(self._on_show_plots)
        self.pick.on_update(self._on_pick)
        self.inner.on_update(self._on_zones)
        self.outer.on_update(self._on_zones)
        self._editable = False  # the operator's panel (set through the gate below)
        self._running = ctrl.job.status.active
        self.operator_controls = [
            self.trials,
            self.mass,
            self.cg,
            self.dist,
            self.gust,
            self.seed,
            self.workers,
            _CampaignButtonsGate(self),
        ]
        self._apply_buttons()
        st = ctrl.job.status
        if st.campaign_id:
            self.follow(st.campaign_id)
        self.tick()

    # --- from the browser ----------------------------------------------------------------------
    def _on_start(self, e: Any) -> None:
        self.msg.content = "starting..."
        msg = self.ctrl.start(
            {
                "trials": typed(self.trials.value),
                "mass_3sigma_pct": typed(self.mass.value),
                "cg_3sigma_pct": typed(self.cg.value),
                "dist": self.dist.value,
                "seed": self.seed.value,
                "workers": typed(self.workers.value),
                "gust_mps": typed(self.gust.value),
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
        inner = parse_number(str(self.inner.value))
        outer = parse_number(str(self.outer.value))
        if inner is None or outer is None:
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
        d = self.ctrl.host.draft
        sc = d.scenario
        if not d.valid or sc is None:
            text = "&#x26A0; The draft scenario has problems (see the Scenario tab)."
        else:
            text = (
                f"On the draft scenario (Scenario tab): **{self.ctrl.host.loaded_name}**, "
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
        with self._plots_lock:
            self._summary = None
            self.result.content = text
            self.plots_btn.visible = False
            self._close_plots()

    def show_summary(self, text: str, summary: dict[str, Any], key: tuple[Any, ...]) -> None:
        """A statistical campaign's numbers, and its plots offered (redrawn if shown)."""
        self.shown = key
        with self._plots_lock:
            self._summary = summary
            with self.client.atomic():
                self.result.content = text
                self.plots_btn.visible = True
                if self._modal is not None:
                    for h, f in zip(self._plots, _figures(summary), strict=True):
                        h.figure = f

    def set_running(self, running: bool) -> None:
        """The campaign started or ended: Start and Stop follow it."""
        if running != self._running:
            self._running = running
            self._apply_buttons()

    def set_buttons_editable(self, on: bool) -> None:
        """The operator's panel (on) or a read-only one: Start and Stop follow it too."""
        self._editable = on
        self._apply_buttons()

    def _apply_buttons(self) -> None:
        """Start only when nothing runs, Stop only while a campaign runs; both the operator's."""
        with self._buttons_lock:  # the role's thread and the controller's both call it
            start_off = not (self._editable and not self._running)
            stop_off = not (self._editable and self._running)
            if self.start_btn.disabled != start_off:
                self.start_btn.disabled = start_off
            if self.stop_btn.disabled != stop_off:
                self.stop_btn.disabled = stop_off

    # --- the plots window ----------------------------------------------------------------------
    def _on_show_plots(self, e: Any) -> None:
        with self._plots_lock:
            s = self._summary
            if s is None or self._modal is not None:
                return
            g = self.client.gui
            # plotly's script (~3 MB) goes to a browser only when it first shows plots
            with self.client.atomic(), g.add_modal(_plots_title(s)) as modal:
                g.add_html(PLOTS_STYLE)
                close = g.add_button("Close plots", icon=viser.Icon.X)
                self._plots = [
                    g.add_plotly(f, aspect=PLOT_ASPECT, config=PLOT_CONFIG) for f in _figures(s)
                ]
            self._modal = modal
        close.on_click(self._on_close_plots)

    def _on_close_plots(self, e: Any) -> None:
        with self._plots_lock:
            self._close_plots()

    def _close_plots(self) -> None:
        """Close the plots window if open (the caller holds the plots lock)."""
        if self._modal is not None:
            self._modal.close()
            self._modal = None
            self._plots = []


class _CampaignButtonsGate:
    """Start and Stop in the client view's list of operator controls: the view sets `disabled`
    on each when the browser gains or loses control; here that becomes the tab's own state,
    which also holds whether a campaign runs."""

    def __init__(self, view: StatsView) -> None:
        self.view = view

    @property
    def disabled(self) -> bool:
        """Whether this browser's panel is read-only."""
        return not self.view._editable

    @disabled.setter
    def disabled(self, value: bool) -> None:
        self.view.set_buttons_editable(not value)


def _figures(summary: dict[str, Any]) -> list[Any]:
    """The tab's three plots of a statistical campaign."""
    return [density_figure(summary), cdf_figure(summary), zones_figure(summary)]


def _plots_title(summary: dict[str, Any]) -> str:
    """The plots window's title: which campaign, on which scenario, how many trials."""
    return (
        f"X_TVV error: campaign {summary['campaign'][:10]} ({summary['scenario']}), "
        f"{summary['scored']} scored trials"
    )
