"""The browser's cost to the stand, for `python -m app bench`: the live session headless, then
with one real (headless, Debian's) Chromium connected, and the indicator's update rate."""

from __future__ import annotations

import contextlib
import math
import os
import statistics
import sys
import threading
import time
from typing import Any

from app.bench_stand import run_bench
from dynamics.scenario import Scenario
from services.session import StandSession
from ui.browser import chromium_path, launch
from ui.stand import StandServer

BROWSER_KEYS = (
    "realtime_factor_session_headless",
    "realtime_factor_with_browser",
    "browser_cost_fraction",
    "browser_cost_vs_stand_fraction",
    "ui_updates_per_s",
    "ui_updates_per_s_x8",
    "display_updates_per_s_x1",
    "publish_ticks_per_s",
)
"""The figures `browser_bench` adds to `python -m app bench` (null, with a note, when skipped)."""

BROWSER_COST_LIMIT = 0.15
"""The issue's bound: the browser may cost the simulation at most this fraction of its speed."""
DISPLAY_RATE_BOUND_HZ = 28.0
"""The issue's bound: the cockpit display's median update rate at x1, counted in the page, Hz."""

PANEL_TIMEOUT_S = 60.0
PAGE_SETTLE_S = 1.0
RUN_TIMEOUT_S = 120.0

# counts the indicator updates the page actually shows: a change of the readout's time value
# (`#ro-t`, data-si in s with 3 decimals) between two DOM mutation batches, time-stamped with
# the wall clock (Date.now(), ms) so that Python can count them inside its own time windows.
_UI_COUNTER_JS = """() => {
  const c = { times: [], last: null };
  window.__standUpdates = c;
  const check = () => {
    const e = document.getElementById('ro-t');
    const v = e ? e.getAttribute('data-si') : null;
    if (v !== c.last) { c.last = v; if (v !== null) c.times.push(Date.now()); }
  };
  new MutationObserver(check).observe(document.body, {
    subtree: true, childList: true, characterData: true, attributes: true,
    attributeFilter: ['data-si'],
  });
  check();
}"""


class BrowserUnavailableError(RuntimeError):
    """No browser bench here: Playwright, the ui extra or the system Chromium is missing."""


def _cpu_seconds() -> tuple[float, dict[int, float], float] | None:
    """CPU time so far, s: (this process, each of its descendants (the browser), the machine).

    From /proc (Linux); None elsewhere.
    """
    try:
        tick = float(os.sysconf("SC_CLK_TCK"))
        with open("/proc/stat") as f:
            cpu = [float(x) for x in f.readline().split()[1:]]
        machine = (sum(cpu[:8]) - cpu[3] - cpu[4]) / tick  # all but idle and iowait
        me = os.getpid()
        parent: dict[int, int] = {}
        used: dict[int, float] = {}
        for name in os.listdir("/proc"):
            if not name.isdigit():
                continue
            try:
                with open(f"/proc/{name}/stat") as f:
                    st = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            pid = int(name)
            parent[pid] = int(st[1])
            used[pid] = (float(st[11]) + float(st[12])) / tick
    except (OSError, ValueError, IndexError):
        return None
    kids: dict[int, float] = {}
    for pid, u in used.items():
        p = parent.get(pid, 0)
        while p > 1 and p != me:
            p = parent.get(p, 0)
        if p == me and pid != me:
            kids[pid] = u
    return used.get(me, 0.0), kids, machine


def _browser_processes() -> int:
    """How many descendant processes (Playwright's driver, Chromium's) this process has."""
    c = _cpu_seconds()
    return len(c[1]) if c is not None else 0


def _thread_cpu_seconds() -> dict[str, float]:
    """CPU time so far of this process's live threads, s, summed by role (Linux; else empty).

    Roles: "sim" (the session's simulation thread), "publish" (the stand's publishing thread),
    "rest" (the main thread, viser's web server, Playwright's driver connection).
    """
    role = {
        t.native_id: (
            "sim" if t.name == "stand-sim" else "publish" if t.name == "stand-publish" else "rest"
        )
        for t in threading.enumerate()
        if t.native_id is not None
    }
    out = {"sim": 0.0, "publish": 0.0, "rest": 0.0}
    try:
        tick = float(os.sysconf("SC_CLK_TCK"))
        for name in os.listdir("/proc/self/task"):
            try:
                with open(f"/proc/self/task/{name}/stat") as f:
                    st = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            out[role.get(int(name), "rest")] += (float(st[11]) + float(st[12])) / tick
    except (OSError, ValueError, IndexError):
        return {}
    return out


class _CpuSpan:
    """CPU use over a span, in cores: the Python process (and its simulation and publishing
    threads), its browser, everything else on the machine.

    A browser process that ends inside the span has its last CPU counted as "other"; a thread
    that ends inside it is not counted in the thread figures.
    """

    def __init__(self) -> None:
        self.t0 = time.perf_counter()
        self.c0 = _cpu_seconds()
        self.th0 = _thread_cpu_seconds()

    def cores(self) -> dict[str, float] | None:
        c1 = _cpu_seconds()
        th1 = _thread_cpu_seconds()
        wall = time.perf_counter() - self.t0
        if self.c0 is None or c1 is None or wall <= 0:
            return None
        me = c1[0] - self.c0[0]
        kids = sum(u - self.c0[1].get(pid, 0.0) for pid, u in c1[1].items())
        machine = c1[2] - self.c0[2]
        out = {"python": me / wall}
        if th1 and self.th0:
            out["sim_thread"] = (th1["sim"] - self.th0["sim"]) / wall
            out["publish_thread"] = (th1["publish"] - self.th0["publish"]) / wall
        out.update({"browser": kids / wall, "other": (machine - me - kids) / wall})
        return out


def _timed_run(start: Any, session: Any) -> tuple[float, float, float, float]:
    """One takeoff at the session's acceleration: (sim s, wall s, wall-clock start and end, s).

    Timed from `start()` returning (the data card is built inside it, not timed) to the run's
    end, polled every 2 ms (about 1 % of a 0.2 s run).
    """
    start()
    t0, w0 = time.perf_counter(), time.time()
    while True:
        run = session.run
        if run is not None and run.done:
            break
        if time.perf_counter() - t0 > RUN_TIMEOUT_S:
            raise RuntimeError(f"a takeoff did not finish within {RUN_TIMEOUT_S:g} s")
        time.sleep(0.002)
    t1, w1 = time.perf_counter(), time.time()
    if run.error is not None:
        raise RuntimeError(f"the benchmark's takeoff failed: {run.error}")
    return run.t_s, t1 - t0, w0, w1


def _runs_for(start: Any, session: Any, seconds: float, least: int = 2) -> list[tuple[float, ...]]:
    """Takeoffs back to back until `seconds` of timed wall time (at least `least` runs)."""
    out: list[tuple[float, ...]] = []
    while len(out) < least or sum(r[1] for r in out) < seconds:
        out.append(_timed_run(start, session))
    return out


def _quiet_stdout() -> Any:
    """viser prints its banner on stdout; `bench --json` keeps stdout for the JSON object."""
    return contextlib.redirect_stdout(sys.stderr)


def per_second_rate(times_s: list[float], t0_s: float, t1_s: float) -> float:
    """The median count of events per whole second of wall clock between t0_s and t1_s, /s."""
    n = int(t1_s - t0_s)
    if n < 1:
        return math.nan
    counts = [0] * n
    for t in times_s:
        k = int(t - t0_s)
        if 0 <= k < n and t <= t1_s:
            counts[k] += 1
    return float(statistics.median(counts))


def browser_bench(
    sc: Scenario,
    seconds: float = 12.0,
    rounds: int = 4,
    x8_seconds: float = 1.5,
    x1_seconds: float = 3.0,
    stand_realtime_factor: float | None = None,
) -> dict[str, Any]:
    """The live session's speed headless and with one real browser connected, and the UI rate.

    `rounds` times, back to back: (a) takeoffs at full speed on a `StandSession` with no server
    and no browser, (b) a `StandServer` with one headless Chromium page connected: a takeoff
    at x8 (UI updates counted over `x8_seconds`), then takeoffs at full speed. Each of (a) and
    (b) runs about seconds / rounds of timed takeoffs. The browser page is closed and the
    server stopped before the next (a), so the headless figure carries no idle browser. The
    machine's speed drifts by tens of percent; the cost is the median of the rounds' paired
    ratios, the speeds are medians over the rounds.

    Raises BrowserUnavailableError when Playwright, viser or the system Chromium is missing.
    """
    try:
        from playwright.sync_api import sync_playwright  # a test tool: the dev extra
    except ImportError as exc:
        raise BrowserUnavailableError(
            f"playwright is not installed ({exc}): pip install -e '.[dev]'"
        ) from exc
    if chromium_path() is None:
        raise BrowserUnavailableError(
            "no system Chromium (apt-get install -y chromium, or set STAND_CHROMIUM)"
        )
    if stand_realtime_factor is None:
        stand_realtime_factor = float(run_bench(sc, repeats=3)["realtime_factor"])
    rounds = max(1, rounds)
    per_block = seconds / rounds
    warm = StandSession(sc)  # imports, the data card's caches, JSBSim's files: not timed
    try:
        warm.set_acceleration(math.inf)
        _timed_run(lambda: warm.start(sc), warm)
    finally:
        warm.close()

    rtf_h: list[float] = []
    rtf_b: list[float] = []
    ratios: list[float] = []
    ui_full: list[float] = []
    ui_x8: list[float] = []
    display_x1: list[float] = []
    ticks: list[float] = []
    cpu_h: list[dict[str, float]] = []
    cpu_b: list[dict[str, float]] = []
    sim_times: set[float] = set()
    connect_s: list[float] = []
    with sync_playwright() as pw:
        try:
            browser = launch(pw)
        except Exception as exc:  # RuntimeError when absent; Playwright's Error when it fails
            raise BrowserUnavailableError(f"Chromium could not be launched: {exc}") from exc
        try:
            for _ in range(rounds):
                # (a) headless: the session alone
                sess = StandSession(sc)
                try:
                    sess.set_acceleration(math.inf)
                    span = _CpuSpan()
                    runs = _runs_for(lambda s=sess: s.start(sc), sess, per_block)
                    c = span.cores()
                finally:
                    sess.close()
                if c is not None:
                    cpu_h.append(c)
                h = sum(r[0] for r in runs) / sum(r[1] for r in runs)
                sim_times.update(round(r[0], 3) for r in runs)
                # (b) the stand with one browser
                t_c = time.perf_counter()
                with _quiet_stdout():
                    srv = StandServer(sc, port=0)
                page = None
                try:
                    page = browser.new_page()
                    page.goto(srv.url)
                    page.get_by_text("Start takeoff").first.wait_for(timeout=PANEL_TIMEOUT_S * 1000)
                    while not srv.views and time.perf_counter() - t_c < PANEL_TIMEOUT_S:
                        time.sleep(0.01)
                    if len(srv.views) != 1:
                        raise RuntimeError(f"{len(srv.views)} browsers connected, expected 1")
                    page.evaluate(_UI_COUNTER_JS)
                    connect_s.append(time.perf_counter() - t_c)
                    time.sleep(PAGE_SETTLE_S)  # the page's first draws, as an operator waits
                    sess_b = srv.session

                    def start_b(srv: Any = srv) -> None:
                        msg = srv.start()
                        if msg:
                            raise RuntimeError(f"the stand refused to start: {msg}")

                    # x1: the cockpit display's rate, counted in the page, per second
                    sess_b.set_acceleration(1.0)
                    start_b()
                    time.sleep(0.5)
                    v0 = time.time()
                    time.sleep(x1_seconds)
                    v1 = time.time()
                    sess_b.set_acceleration(math.inf)
                    if not sess_b.wait_finished(RUN_TIMEOUT_S):
                        raise RuntimeError("the x1 takeoff did not finish")
                    shown = [t / 1000.0 for t in page.evaluate("window.__cockpit.updates")]
                    display_x1.append(per_second_rate(shown, v0, v1))
                    # x8: the UI rate at an acceleration the operator watches
                    sess_b.set_acceleration(8.0)
                    start_b()
                    time.sleep(0.5)  # past the first frames and the scene's rebuild
                    w0 = time.time()
                    time.sleep(x8_seconds)
                    w1 = time.time()
                    sess_b.set_acceleration(math.inf)
                    if not sess_b.wait_finished(RUN_TIMEOUT_S):
                        raise RuntimeError("the x8 takeoff did not finish")
                    # full speed, timed
                    p0, t0 = srv.published, time.perf_counter()
                    span = _CpuSpan()
                    runs_b = _runs_for(start_b, sess_b, per_block)
                    c = span.cores()
                    ticks.append((srv.published - p0) / (time.perf_counter() - t0))
                    if c is not None:
                        cpu_b.append(c)
                    times = [t / 1000.0 for t in page.evaluate("window.__standUpdates.times")]
                finally:
                    if page is not None:
                        n_proc = _browser_processes()
                        page.close()
                        t_close = time.perf_counter()  # let its renderer end before (a)
                        while (
                            _browser_processes() >= n_proc and time.perf_counter() - t_close < 2.0
                        ):
                            time.sleep(0.05)
                    with _quiet_stdout():
                        srv.close()
                b = sum(r[0] for r in runs_b) / sum(r[1] for r in runs_b)
                sim_times.update(round(r[0], 3) for r in runs_b)
                ui_x8.append(sum(w0 <= t <= w1 for t in times) / (w1 - w0))
                n_ui = sum(sum(r[2] <= t <= r[3] for t in times) for r in runs_b)
                ui_full.append(n_ui / sum(r[3] - r[2] for r in runs_b))
                rtf_h.append(h)
                rtf_b.append(b)
                ratios.append(b / h)
        finally:
            browser.close()
    if len(sim_times) != 1:  # the same takeoff every time, or the figures compare nothing
        raise RuntimeError(f"the benchmark's takeoffs differ: sim times {sorted(sim_times)} s")

    med = statistics.median
    with_b = med(rtf_b)

    def cores(spans: list[dict[str, float]]) -> dict[str, float] | None:
        if not spans:
            return None
        return {k: round(med([s[k] for s in spans]), 2) for k in spans[0]}

    return {
        "realtime_factor_session_headless": round(med(rtf_h), 1),
        "realtime_factor_with_browser": round(with_b, 1),
        "browser_cost_fraction": round(1.0 - med(ratios), 3),
        "browser_cost_vs_stand_fraction": round(1.0 - with_b / stand_realtime_factor, 3),
        "ui_updates_per_s": round(med(ui_full), 1),
        "ui_updates_per_s_x8": round(med(ui_x8), 1),
        "display_updates_per_s_x1": round(med(display_x1), 1),
        "display_rate_bound_hz": DISPLAY_RATE_BOUND_HZ,
        "publish_ticks_per_s": round(med(ticks), 1),
        "browser_cost_limit": BROWSER_COST_LIMIT,
        "browser_rounds": rounds,
        "browser_rounds_cost_fraction": [round(1.0 - r, 3) for r in ratios],
        "browser_connect_s": round(med(connect_s), 2),
        # CPU in cores over the timed spans (median of the rounds): python = this process,
        # browser = Chromium (its child processes), other = the rest of the machine
        "cpu_cores_headless": cores(cpu_h),
        "cpu_cores_with_browser": cores(cpu_b),
    }


def browser_figures(
    sc: Scenario, stand_realtime_factor: float, skip: bool, seconds: float = 12.0
) -> dict[str, Any]:
    """`browser_bench`'s figures for `python -m app bench`, or nulls with `browser_note`."""
    note = "skipped (--no-browser)" if skip else ""
    if not skip:
        try:
            out = browser_bench(sc, seconds=seconds, stand_realtime_factor=stand_realtime_factor)
        except BrowserUnavailableError as exc:
            note = str(exc)
        else:
            out["browser_note"] = None
            return out
    return {**dict.fromkeys(BROWSER_KEYS), "browser_note": note}
