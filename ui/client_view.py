"""One browser's panel in the stand: its controls in tabs, their callbacks, and what it shows.

The tabs are Run (start, time acceleration, readout, run control, charts, replay), Scenario
(the draft's fields with their messages, the coefficient searches), Pilot (pilot mode),
Files (the scenario library) and Statistics (ui/stats_panel.py). Every browser has its own
panel, units and indicator (ui/indicator_view.py); only the operator's panel is editable
(ui/operator_role.py), and the operator's actions go to the stand, seen here through `Stand`.

Each browser's page gets ui/page.py's fixes (the tab bar on one row, every label linked to
its input). The Scenario tab's numbers are text boxes read by `ui.fields` (viser's number box
reads "1e12" as 112).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import viser

from dynamics.scenario_input import ScenarioError, load_scenario
from services.session import LiveRun
from ui.fields import FieldSpec, number_text, shows
from ui.indicator_view import IndicatorView
from ui.page import PAGE_STYLE, link_labels
from ui.readout import pilot_html, readout_html, static_html
from ui.snapshot import Snapshot
from ui.stand_api import Stand
from ui.stats_panel import StatsView
from ui.units import SYSTEM_LABELS, System

ACCELERATIONS = ("1", "2", "4", "8", "16", "32", "64", "128", "max")
FULL_SPEED_EVERY = 4
"""At full speed the panel and the cockpit display are drawn every this many publish ticks
(about 7 a second), a run's start and end at once."""


class ClientView:
    """One browser's panel and indicator."""

    def __init__(self, app: Stand, client: viser.ClientHandle) -> None:
        self.app = app
        self.client = client
        self.system: System = "si"
        self._last_html = ""
        self._editable: list[Any] = []
        self._last_static = ""
        self._last_pilot_html = ""
        self._acc_seen = 8.0
        self._tick = 0
        self._drawn_key: tuple[int, bool] = (-1, False)
        self._operator_only: list[Any] = []
        self._hints: dict[str, str] = {}  # the hint each Scenario control shows, by key
        link_labels(client)  # viser's page leaves a text box's or a slider's label unlinked
        self.indicator = IndicatorView(client)  # the 3D view, the charts, the camera
        self._build_gui()
        self.indicator.init_camera(None, app.draft.scenario)

    # --- layout -----------------------------------------------------------------------------
    def _build_gui(self) -> None:
        g = self.client.gui
        self.control_md = g.add_markdown("")
        self.take_btn = g.add_button("Take control", icon=viser.Icon.HAND_STOP)
        self.release_btn = g.add_button("Release control", visible=False)
        self.take_btn.on_click(self._on_take)
        self.release_btn.on_click(self._on_release)
        # beyond loopback "Take control" asks for the operator token: this browser's own
        # field, masked in the page, emptied as soon as it is read
        self.token_box = g.add_text("Operator token", "", visible=False)
        self.token_btn = g.add_button("Submit token", icon=viser.Icon.KEY, visible=False)
        self.token_btn.on_click(self._on_token)
        uid = self.token_box._impl.uuid  # its label's `for` in viser's page: mask the row's input
        self.token_mask = g.add_html(
            f'<style>*:has(> * > * > label[for="{uid}"]) input '
            "{-webkit-text-security: disc; text-security: disc}" + PAGE_STYLE + "</style>"
        )
        self.units = g.add_dropdown(
            "Units", [SYSTEM_LABELS[k] for k in ("si", "pilot")], initial_value=SYSTEM_LABELS["si"]
        )
        self.units.on_update(self._on_units)
        self.follow_cb = g.add_checkbox("Display follows the aircraft", True)
        self.follow_cb.on_update(self._on_follow)
        self.view_3d_cb = g.add_checkbox(
            "3D view", False, hint="the perspective 3D view in place of the cockpit display"
        )
        self.view_3d_cb.on_update(self._on_3d)
        tabs = g.add_tab_group()
        run_tab = tabs.add_tab("Run", viser.Icon.PLAYER_PLAY)
        sc_tab = tabs.add_tab("Scenario", viser.Icon.ADJUSTMENTS)
        pilot_tab = tabs.add_tab("Pilot", viser.Icon.PLANE)
        files_tab = tabs.add_tab("Files", viser.Icon.FILE)
        stats_tab = tabs.add_tab("Statistics", viser.Icon.CHART_HISTOGRAM)
        with run_tab:
            self.start_btn = g.add_button(
                "Start takeoff", icon=viser.Icon.PLAYER_PLAY, color="green"
            )
            self.start_btn.on_click(lambda e: self._guard(e, self._on_start))
            self.start_msg = g.add_markdown("")
            self.problems_md = g.add_markdown("", visible=False)
            self.accel = g.add_dropdown("Time acceleration", ACCELERATIONS, initial_value="8")
            self.accel.on_update(lambda e: self._guard(e, self._on_accel))
            self.readout = g.add_html(readout_html(None, self.system, "ready", "8"))
            self.readout_static = g.add_html(static_html(None, self.system))
            with g.add_folder("Run control", expand_by_default=True):
                self._row("Time", ("Pause", "Resume", "Step", "Reset"), self._on_run_control)
                self._row("Fail now", ("Engine 1", "Engine 2"), self._on_fail_now)
            self.indicator.add_charts()
            with g.add_folder("Replay the last run", expand_by_default=False):
                self.replay_slider = g.add_slider("Replay at, s", 0.0, 1.0, 0.1, 0.0)
                self.replay_slider.on_update(lambda e: self._guard(e, self._on_scrub))
                self._row("Replay", ("Play", "Hold", "Live"), self._on_replay)
        with sc_tab:
            g.add_markdown(
                "Changes apply to the next start. Each value is checked as in a scenario file."
            )
            self.field_handles: list[tuple[FieldSpec, Any, Any]] = []
            group = None
            folder: Any = None
            for spec in self.app.fields:
                if spec.group != group:
                    group = spec.group
                    folder = g.add_folder(
                        group, expand_by_default=group in ("Aircraft", "Obstacle")
                    )
                with folder:
                    h = self._add_field(spec)
                    msg = g.add_markdown("", visible=False)
                self.field_handles.append((spec, h, msg))
                self._editable.append(h)
            with g.add_folder("Coefficient searches", expand_by_default=False):
                self._buttons(
                    ("Search Kh, Kv (tune-energy)", "Fit the correction (calibrate)"),
                    self._on_search,
                )
                self.job_md = g.add_markdown("")
        with pilot_tab:
            g.add_markdown(
                "Fly the takeoff yourself at x1: set the throttle to release the brakes, "
                "rotate at VR, or reject. The indicator guides you; a debrief follows."
            )
            self.pilot_start = g.add_button("Start pilot mode (x1)", icon=viser.Icon.STEERING_WHEEL)
            self.pilot_start.on_click(lambda e: self._guard(e, self._on_pilot_start))
            self.throttle = g.add_slider("Throttle, % of takeoff thrust", 0.0, 100.0, 5.0, 0.0)
            self.throttle.on_update(lambda e: self._guard(e, self._on_throttle))
            self._row("Trainee", ("Rotate", "Reject"), self._on_pilot_action)
            self.pilot_readout = g.add_html(pilot_html(None, self.system, None))
            self.debrief_md = g.add_markdown("")
        with files_tab:
            labels = self._library_labels()
            self.file_dd = g.add_dropdown("Scenario", labels or ["(none)"])
            self._row("File", ("Load", "Duplicate"), self._on_file)
            self.save_name = g.add_text("Save as", self.app.loaded_name)
            self.overwrite = g.add_checkbox("Overwrite my file of that name", False)
            self.save_btn = g.add_button("Save to my scenarios", icon=viser.Icon.DEVICE_FLOPPY)
            self.save_btn.on_click(lambda e: self._guard(e, self._on_save))
            self.file_md = g.add_markdown("")
        with stats_tab:
            self.stats = StatsView(self.app.stats, self.client, self._guard)
        self._editable += self.stats.operator_controls
        self._editable += [
            self.start_btn,
            self.accel,
            self.replay_slider,
            self.pilot_start,
            self.throttle,
            self.file_dd,
            self.save_name,
            self.overwrite,
            self.save_btn,
        ]
        self.sync_values()

    def _buttons(self, labels: tuple[str, ...], handler: Any) -> list[Any]:
        """One operator button per label; a click calls handler(label) for the operator only."""
        out = []
        for label in labels:
            b = self.client.gui.add_button(label)

            def click(e: Any, label: str = label) -> None:
                self._guard(e, lambda _e: handler(label))

            b.on_click(click)
            out.append(b)
        self._editable.extend(out)
        return out

    def _row(self, label: str, options: tuple[str, ...], handler: Any) -> Any:
        """A row of operator buttons (hidden in a read-only panel: button groups cannot be disabled)."""
        row = self.client.gui.add_button_group(label, options)

        def click(e: Any) -> None:
            self._guard(e, lambda _e: handler(row.value))

        row.on_click(click)
        self._operator_only.append(row)
        return row

    def _add_field(self, spec: FieldSpec) -> Any:
        g = self.client.gui
        d = self.app.draft
        v = spec.value(d.data, d.scenario)
        hint = self._hints[spec.key] = spec.hint_text(d.data)
        if spec.kind == "dropdown":
            opts = list(spec.options)
            if v is not None and str(v) not in opts:
                opts.append(str(v))
            h: Any = g.add_dropdown(spec.label, opts, initial_value=str(v), hint=hint or None)
        elif spec.kind == "checkbox":
            h = g.add_checkbox(spec.label, bool(v), hint=hint or None)
        else:  # a number typed as text, read by the draft (ui.fields.parse_number)
            h = g.add_text(spec.label, number_text(v), hint=hint or None)

        def changed(e: Any, spec: FieldSpec = spec, h: Any = h) -> None:
            if e.client is None:
                return  # set by the server (another browser's edit, a load)
            if not self.app.role.is_operator(e.client_id):
                self.sync_values()
                return
            self.app.edit(spec, str(h.value) if spec.kind in ("number", "optional") else h.value)

        h.on_update(changed)
        return h

    # --- state pushed from the stand ---------------------------------------------------------
    def set_editable(self, on: bool) -> None:
        """Operator's panel (on) or a read-only one."""
        for h in self._editable:
            h.disabled = not on
        for h in self._operator_only:
            h.visible = on
        op = self.app.role.holder
        access = self.app.role.access
        self.take_btn.visible = not on
        self.take_btn.disabled = access.read_only
        self.release_btn.visible = on
        if on:
            self.control_md.content = "**You are the operator.**"
            self._hide_token()
        elif access.read_only:
            self.control_md.content = f"**Read-only:** {access.describe()}."
        elif op is None:
            how = "take control" if access.open else "take control with the operator token"
            self.control_md.content = f"**Read-only.** Nobody operates: {how} to operate."
        else:
            self.control_md.content = "**Read-only:** another browser is the operator."

    def sync_values(self) -> None:
        """Show the draft's values and its messages beside the controls."""
        d = self.app.draft
        for spec, h, msg in self.field_handles:
            v = spec.value(d.data, d.scenario)
            try:
                if spec.kind == "dropdown":
                    if v is not None and str(v) not in h.options:
                        h.options = [*h.options, str(v)]
                    if h.value != str(v):
                        h.value = str(v)
                elif spec.kind == "checkbox":
                    if h.value != bool(v):
                        h.value = bool(v)
                elif spec.key not in d.refused and not shows(str(h.value), v):
                    h.value = number_text(v)  # what is being typed stays unless it differs
            except Exception:  # a value the control cannot show: the message says why
                pass
            hint = spec.hint_text(d.data)  # the mass's range follows the aircraft
            if self._hints.get(spec.key) != hint:
                self._hints[spec.key] = hint
                h.hint = hint or None
            probs = d.problems_for(spec)
            msg.content = "\n\n".join(
                f"<span style='color:#b71c1c'>&#x26A0; {p}</span>" for p in probs
            )
            msg.visible = bool(probs)
        rest = d.unplaced([s for s, _, _ in self.field_handles])
        self.problems_md.content = "\n\n".join(f"&#x26A0; {p}" for p in rest)
        self.problems_md.visible = bool(rest)
        if d.valid and self.start_msg.content.startswith("&#x26A0; the scenario"):
            self.start_msg.content = ""
        self.job_md.content = self.app.job_text
        self.debrief_md.content = self._debrief_text()

    def show_file_list(self) -> None:
        """Show the library's present files in the Files tab's list."""
        labels = self._library_labels()
        if labels:
            self.file_dd.options = labels

    def render(self, snap: Snapshot) -> None:
        """Draw one publish tick: the panel and the cockpit display together, the 3D view and
        charts less often. At full speed (a takeoff in a fraction of a second) the panel and
        the display every FULL_SPEED_EVERY ticks, the run's start and end always: the page
        draws what a reader can follow and lets the simulation have the machine.

        The panel goes in a batch of its own: viser applies a panel-only batch at once, while
        a batch with scene changes waits for the next 3D frame (software-rendered here).
        """
        app = self.app
        f = snap.frame
        self._tick += 1
        full_speed = math.isinf(app.session.acceleration)
        key = (snap.generation, snap.summary is None)
        if full_speed and key == self._drawn_key and self._tick % FULL_SPEED_EVERY:
            return
        self._drawn_key = key
        with self.client.atomic():
            acc = app.session.acceleration
            acc_text = "max" if math.isinf(acc) else f"{acc:g}"
            if acc != self._acc_seen:  # changed elsewhere too (pilot mode, another panel)
                self._acc_seen = acc
                if self.accel.value != acc_text and acc_text in ACCELERATIONS:
                    set_value(self.accel, acc_text)
            speeds = None
            card: tuple[str, tuple[str, ...]] = ("no card", ())
            if snap.run is not None:
                sp = snap.run.sim.speeds
                speeds = {"v1": sp.v1_mps, "vr": sp.vr_mps, "v2": sp.v2_mps}
                card = (snap.run.sim.data.verdict, snap.run.sim.data.notes)
            end = snap.run.end if snap.run is not None and snap.summary is not None else None
            html_text = readout_html(
                f, self.system, snap.state, acc_text, speeds, snap.replay, card, end
            )
            if html_text != self._last_html:
                self.readout.content = html_text
                self._last_html = html_text
            static_text = static_html(snap.summary, self.system, end)
            if static_text != self._last_static:
                self.readout_static.content = static_text
                self._last_static = static_text
            manual = snap.run is not None and snap.run.manual
            pilot_text = pilot_html(f if manual else None, self.system, speeds, card, end)
            if pilot_text != self._last_pilot_html:
                self.pilot_readout.content = pilot_text
                self._last_pilot_html = pilot_text
            if snap.run is not None and snap.run.done and snap.run.frames:
                t_end = round(snap.run.frames[-1].t_s, 1)
                if abs(self.replay_slider.max - t_end) > 1e-6:
                    self.replay_slider.max = t_end
            if app.replay_playing and app.replay_t is not None:
                set_value(self.replay_slider, min(round(app.replay_t, 1), self.replay_slider.max))
            if self.job_md.content != app.job_text:
                self.job_md.content = app.job_text
            deb = self._debrief_text()
            if self.debrief_md.content != deb:
                self.debrief_md.content = deb
            self.indicator.draw_display(snap, app.draft.scenario, self.system)
        self.indicator.draw(snap, app.draft.scenario, self.system, full_speed)

    # --- callbacks ----------------------------------------------------------------------------
    def _guard(self, e: Any, fn: Callable[[Any], None]) -> None:
        if e.client is None:
            return
        role = self.app.role
        if not role.is_operator(e.client_id):
            if role.access.read_only:
                why = f"{role.access.describe()}."
            elif role.holder is None:
                why = "Nobody operates; take control first."
            else:
                why = "Another browser is the operator; take control first."
            self.client.add_notification("Read-only", why, auto_close_seconds=4.0)
            return
        fn(e)

    def _debrief_text(self) -> str:
        """The pilot-mode debrief as a markdown list, in this browser's units."""
        return "\n".join(f"- {line}" for line in self.app.debrief_lines(self.system))

    def _on_take(self, e: Any) -> None:
        access = self.app.role.access
        if not access.open and not access.read_only:  # the token first, in this page only
            self.token_box.visible = True
            self.token_btn.visible = True
            self.control_md.content = "Enter the operator token, then **Submit token**."
            return
        msg = self.app.role.take(self.client.client_id)
        if msg:
            self.client.add_notification("Control", msg, auto_close_seconds=5.0)
            if access.read_only:
                self.control_md.content = f"**Read-only:** {access.describe()}."

    def _on_token(self, e: Any) -> None:
        token = str(self.token_box.value or "")
        set_value(self.token_box, "")  # never kept in the field once read
        msg = self.app.role.take(self.client.client_id, token)
        del token
        if msg:
            self.control_md.content = f"&#x26A0; {msg}"
            self.client.add_notification("Control", msg, auto_close_seconds=5.0)
        else:
            self._hide_token()

    def _hide_token(self) -> None:
        if self.token_box.value:
            set_value(self.token_box, "")
        self.token_box.visible = False
        self.token_btn.visible = False

    def _on_release(self, e: Any) -> None:
        self.app.role.release(self.client.client_id)

    def _on_units(self, e: Any) -> None:
        self.system = "pilot" if self.units.value == SYSTEM_LABELS["pilot"] else "si"
        self._last_html = ""

    def _on_follow(self, e: Any) -> None:
        self.indicator.follow = bool(self.follow_cb.value)
        if not self.indicator.follow:
            self.indicator.init_camera(None, self.app.draft.scenario)

    def _on_3d(self, e: Any) -> None:
        self.indicator.set_3d(bool(self.view_3d_cb.value))
        if self.indicator.show_3d:
            self.indicator.init_camera(None, self.app.draft.scenario)

    def _on_start(self, e: Any) -> None:
        self.start_msg.content = "starting..."
        msg = self.app.start()
        self.start_msg.content = f"&#x26A0; {msg}" if msg else ""

    def _on_accel(self, e: Any) -> None:
        v = self.accel.value
        self.app.session.set_acceleration(math.inf if v == "max" else float(v))

    def _on_run_control(self, v: str) -> None:
        s = self.app.session
        if v == "Pause":
            s.pause()
        elif v == "Resume":
            s.resume()
        elif v == "Step":
            s.pause()
            s.step(1)
        elif v == "Reset":
            s.reset()
            self.app.replay_t = None

    def _on_fail_now(self, v: str) -> None:
        engine = 1 if "1" in v else 2
        run = self.app.session.run
        if run is None or run.done:
            msg = "no run in progress"
        elif run.sim.engine_failed:
            msg = "an engine has already failed in this run: the stand models one failure per run"
        elif engine > run.sim.at.engines:
            msg = f"the {run.sim.at.name} has {run.sim.at.engines} engines"
        else:
            self.app.session.fail_engine_now(engine)
            if run.sim.sc.failure.engine:
                msg = f"engine {engine} failed now; the scenario's planned failure will not come"
            else:
                msg = ""
        if msg:
            self.client.add_notification("Fail now", msg, auto_close_seconds=5.0)

    def _on_scrub(self, e: Any) -> None:
        if self.app.replay_run() is None:
            return
        self.app.replay_playing = False
        self.app.replay_t = float(self.replay_slider.value)

    def _on_replay(self, v: str) -> None:
        app = self.app
        if v == "Live":
            app.replay_t, app.replay_playing = None, False
        elif v == "Hold":
            app.replay_playing = False
        elif app.replay_run() is not None:
            if app.replay_t is None or app.replay_t >= self.replay_slider.max - 0.05:
                app.replay_t = 0.0
            app.replay_playing = True

    def _on_pilot_start(self, e: Any) -> None:
        set_value(self.accel, "1")
        msg = self.app.start(manual=True)
        self.start_msg.content = f"&#x26A0; {msg}" if msg else "pilot mode: set the throttle"
        for v in self.app.views.values():
            set_value(v.throttle, 0.0)

    def _on_throttle(self, e: Any) -> None:
        frac = float(self.throttle.value) / 100.0
        for v in list(self.app.views.values()):
            if v is not self and v.throttle.value != self.throttle.value:
                set_value(v.throttle, self.throttle.value)
        self.app.session.command(lambda r: _trainee(r, "throttle", frac))

    def _on_pilot_action(self, v: str) -> None:
        what = "rotate" if v == "Rotate" else "reject"
        self.app.session.command(lambda r: _trainee(r, what, 0.0))

    def _library_labels(self) -> list[str]:
        lib = self.app.library
        return [x.label for x in lib.entries(subfolders=False)] if lib is not None else []

    def _on_file(self, v: str) -> None:
        lib = self.app.library
        if lib is None:
            return
        try:
            if v == "Load":
                entry = lib.by_label(self.file_dd.value)
                self.app.set_draft(load_scenario(entry.path), entry.name)
                set_value(
                    self.save_name,
                    (entry.name if not entry.shipped else lib.free_name(entry.name + "_my")),
                )
                self.file_md.content = f"loaded {entry.label}"
            else:
                d = self.app.draft
                if d.scenario is None or not d.valid:
                    raise ScenarioError(["the scenario has problems; fix them before duplicating"])
                name = lib.free_name(f"{self.app.loaded_name}_copy")
                path = lib.save(d.scenario, name)
                self.app.set_draft(load_scenario(path), name)
                set_value(self.save_name, name)
                self.file_md.content = f"duplicated as {name} ({path})"
                self.app.refresh_file_lists()
        except ScenarioError as exc:
            self.file_md.content = "\n\n".join(f"&#x26A0; {p}" for p in exc.problems)

    def _on_save(self, e: Any) -> None:
        lib = self.app.library
        if lib is None:
            self.file_md.content = "&#x26A0; no user scenarios folder"
            return
        d = self.app.draft
        try:
            if d.scenario is None or not d.valid:
                raise ScenarioError(["the scenario has problems; fix them before saving"])
            path = lib.save(d.scenario, self.save_name.value, overwrite=bool(self.overwrite.value))
            self.app.loaded_name = path.stem
            self.file_md.content = f"saved {path}; run it with `python -m app run {path}`"
            set_value(self.overwrite, False)
            self.app.refresh_file_lists()
        except ScenarioError as exc:
            self.file_md.content = "\n\n".join(f"&#x26A0; {p}" for p in exc.problems)

    def _on_search(self, v: str) -> None:
        self.app.start_search("energy" if v.startswith("Search Kh") else "correction")


def set_value(handle: Any, value: Any) -> None:
    """Set a GUI input's value from the server (its callbacks see no client)."""
    handle.value = value


def _trainee(run: LiveRun, what: str, value: float) -> None:
    """Pass the trainee's control to the simulation (pilot mode only)."""
    sim: Any = run.sim
    if not run.manual:
        return
    if what == "throttle":
        sim.trainee_throttle(value)
    elif what == "rotate":
        sim.trainee_rotate()
    elif what == "reject":
        sim.trainee_reject()
