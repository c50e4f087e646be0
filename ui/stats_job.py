"""A statistical campaign started from the browser stand, run in a child process.

The campaign runs `app.campaign.run_stats_campaign` in a process of its own
(`python -m ui.stats_job`, not forked from the stand's threads), so the trials never take the stand's interpreter lock: a
live takeoff keeps its pace and the publish loop is never blocked. With one worker the child
runs the trials itself; with more it keeps its own pool. Progress comes back through a
pipe; a stop request (SIGTERM) is a flag the child checks at every trial (the trials in flight finish
and are stored, the campaign can be resumed with the same seed). A failure of the campaign,
or of the child process itself, becomes a message, never an exception in the stand.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import queue
import secrets
import signal
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

MAX_TRIALS = 5000
"""Most trials the browser starts in one campaign (the command line takes more)."""
SEED_MAX = 2**31 - 2
"""Largest seed accepted (the campaign's own draw is below 2**31 - 1)."""

State = Literal["idle", "starting", "running", "done", "stopped", "failed"]


@dataclass(frozen=True)
class Setup:
    """What the operator set for a campaign, checked (`check_setup` builds it)."""

    trials: int
    mass_3sigma_pct: float
    cg_3sigma_pct: float
    dist: Literal["normal", "uniform"]
    seed: int | None
    workers: int


def max_workers() -> int:
    """Most worker processes the panel offers: the machine's cores."""
    return max(1, os.cpu_count() or 1)


def _number(label: str, raw: Any) -> float:
    try:
        v = float(raw)
    except (TypeError, ValueError):
        raise ValueError(f"{label}: {raw!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{label}: {raw!r} is not a finite number")
    return v


def check_setup(
    trials: Any, mass_3sigma_pct: Any, cg_3sigma_pct: Any, dist: Any, seed: Any, workers: Any
) -> tuple[Setup | None, list[str]]:
    """The panel's raw values checked: a Setup, or None and one message per bad field."""
    from app.campaign import StatsOptions

    problems: list[str] = []
    vals: dict[str, Any] = {}
    for key, label, raw, lo, hi, integer in (
        ("trials", "Trials", trials, 1, MAX_TRIALS, True),
        ("workers", "Workers", workers, 1, max_workers(), True),
    ):
        try:
            v = _number(label, raw)
            if integer and v != round(v):
                raise ValueError(f"{label}: {raw} is not a whole number (allowed: {lo} to {hi})")
            if not lo <= v <= hi:
                raise ValueError(f"{label}: {v:g} (allowed: {lo} to {hi})")
            vals[key] = round(v)
        except ValueError as exc:
            problems.append(str(exc))
    for key, label, raw in (
        ("mass_3sigma_pct", "Mass 3σ, %", mass_3sigma_pct),
        ("cg_3sigma_pct", "CG 3σ, %", cg_3sigma_pct),
    ):
        try:
            vals[key] = _number(label, raw)
        except ValueError as exc:
            problems.append(str(exc))
    if dist not in ("normal", "uniform"):
        problems.append(f"Distribution: {dist!r} (allowed: normal, uniform)")
    text = str(seed or "").strip()
    seed_v: int | None = None
    if text:
        try:
            seed_v = int(text)
        except ValueError:
            problems.append(
                f"Seed: {text!r} is not a whole number (allowed: empty or 0 to {SEED_MAX})"
            )
        else:
            if not 0 <= seed_v <= SEED_MAX:
                problems.append(f"Seed: {seed_v} (allowed: empty or 0 to {SEED_MAX})")
    if "mass_3sigma_pct" in vals and "cg_3sigma_pct" in vals:
        # the campaign's own limits, with the panel's names for its fields
        opt = StatsOptions(
            trials=1, mass_3sigma_pct=vals["mass_3sigma_pct"], cg_3sigma_pct=vals["cg_3sigma_pct"]
        )
        names = {"--mass-3sigma-pct": "Mass 3σ, %", "--cg-3sigma-pct": "CG 3σ, %"}
        for p in opt.check():
            for flag, label in names.items():
                p = p.replace(flag, label)
            problems.append(p)
    if problems:
        return None, problems
    return (
        Setup(
            trials=vals["trials"],
            mass_3sigma_pct=vals["mass_3sigma_pct"],
            cg_3sigma_pct=vals["cg_3sigma_pct"],
            dist=dist,
            seed=seed_v,
            workers=vals["workers"],
        ),
        [],
    )


@dataclass(frozen=True)
class JobStatus:
    """The campaign's progress as the panel shows it."""

    state: State = "idle"
    campaign_id: str = ""
    scenario: str = ""
    seed: int | None = None
    seed_drawn: bool = False
    workers: int = 1
    done: int = 0
    total: int = 0
    failures: int = 0
    trials_per_s: float | None = None
    time_left_s: float | None = None
    elapsed_s: float = 0.0
    message: str = ""
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def active(self) -> bool:
        """True while the campaign is being set up or runs."""
        return self.state in ("starting", "running")


def child_main() -> int:
    """The child process (`python -m ui.stats_job`): read the job as one JSON line on stdin,
    run the campaign, report on a private copy of stdout (JSON lines), end with one final line.

    SIGTERM asks it to stop after the trials in flight; a closed pipe (the stand gone) too.
    """
    out = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")
    os.dup2(2, 1)  # anything else printed (the flight model's banners) goes to stderr
    stop = {"asked": False}

    def ask_stop(signum: int, frame: Any) -> None:
        stop["asked"] = True

    signal.signal(signal.SIGTERM, ask_stop)

    class StoppedError(Exception):
        pass

    def say(*msg: Any) -> None:
        try:
            out.write(json.dumps(msg) + "\n")
        except (BrokenPipeError, OSError, ValueError):
            stop["asked"] = True

    try:
        job = json.loads(sys.stdin.readline())
        from app.campaign import StatsOptions, run_stats_campaign
        from app.results import ResultsDB
        from dynamics.scenario import scenario_from_dict

        nominal = scenario_from_dict(json.loads(job["scenario_json"]))
        opt = StatsOptions(**job["options"])

        def progress(done: int, total: int) -> None:
            say("progress", done, total, time.monotonic())
            if stop["asked"]:
                raise StoppedError

        camp = run_stats_campaign(
            nominal,
            opt,
            ResultsDB(Path(job["db_path"])),
            seed=int(job["seed"]),
            workers=int(job["workers"]),
            progress=progress,
        )
        say("done", camp.id)
    except StoppedError:
        say("stopped", "")
    except BaseException as exc:  # the stand shows it; the child ends
        say("failed", f"{type(exc).__name__}: {exc}")
    return 0


class CampaignJob:
    """One statistical campaign at a time, in a child process; `poll()` gives its status."""

    def __init__(self, db_path: Path) -> None:
        self.db_path = db_path
        self._proc: subprocess.Popen[str] | None = None
        self._lines: queue.Queue[list[Any] | None] = queue.Queue()
        self._t0 = 0.0
        self._first: tuple[int, float] | None = None  # (done, time) of the first report
        self._last_fail_poll = 0.0
        self._stopping = False
        self.status = JobStatus()

    def start(self, scenario_json: str, scenario_name: str, setup: Setup) -> str:
        """Start the campaign; "" when started, else the reason it cannot start."""
        if self.status.active:
            return "a campaign is running; stop it or wait for its end"
        from app.campaign import StatsOptions, campaign_id
        from dynamics.scenario import scenario_from_dict

        drawn = setup.seed is None
        seed = secrets.randbelow(2**31 - 1) if setup.seed is None else setup.seed
        opt = StatsOptions(
            trials=setup.trials,
            mass_3sigma_pct=setup.mass_3sigma_pct,
            cg_3sigma_pct=setup.cg_3sigma_pct,
            dist=setup.dist,
        )
        options = asdict(opt)
        nominal = scenario_from_dict(json.loads(scenario_json))  # as the child will see it
        cid = campaign_id(nominal, options, seed, "stats")
        self._t0 = time.monotonic()
        self._first = None
        self._stopping = False
        self._lines = queue.Queue()
        self.status = JobStatus(
            state="starting",
            campaign_id=cid,
            scenario=scenario_name,
            seed=seed,
            seed_drawn=drawn,
            workers=setup.workers,
            total=setup.trials,
            options=options,
            message="starting the campaign process...",
        )
        job = {
            "scenario_json": scenario_json,
            "options": options,
            "seed": seed,
            "workers": setup.workers,
            "db_path": str(self.db_path),
        }
        root = str(Path(__file__).resolve().parent.parent)
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH", "")) if p)
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "ui.stats_job"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
                encoding="utf-8",
                env=env,
                cwd=root,
            )
            assert self._proc.stdin is not None
            self._proc.stdin.write(json.dumps(job) + "\n")
            self._proc.stdin.close()
        except OSError as exc:
            self.status = replace(
                self.status, state="failed", message=f"cannot start the campaign process: {exc}"
            )
            return self.status.message
        threading.Thread(
            target=self._read,
            args=(self._proc, self._lines),
            name="stand-campaign-read",
            daemon=True,
        ).start()
        return ""

    @staticmethod
    def _read(proc: subprocess.Popen[str], lines: queue.Queue[list[Any] | None]) -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            with contextlib.suppress(ValueError):
                lines.put(json.loads(line))
        lines.put(None)  # the pipe closed: the child has ended

    def stop(self) -> str:
        """Ask the running campaign to stop after the trials in flight; "" when asked."""
        if not self.status.active or self._proc is None:
            return "no campaign is running"
        self._stopping = True
        with contextlib.suppress(OSError):
            self._proc.send_signal(signal.SIGTERM)
        self.status = replace(self.status, message="stopping after the trials in flight...")
        return ""

    def poll(self) -> JobStatus:
        """Read the child's reports (never blocks) and return the status."""
        st = self.status
        if not st.active:
            return st
        now = time.monotonic()
        final: list[Any] | None = None
        ended = False
        while True:
            try:
                msg = self._lines.get_nowait()
            except queue.Empty:
                break
            if msg is None:
                ended = True
                break
            if msg[0] == "progress":
                _, done, total, t = msg
                if self._first is None:
                    self._first = (done, t)
                d0, t0 = self._first
                rate = (done - d0) / (t - t0) if done > d0 and t > t0 else None
                st = replace(
                    st,
                    state="running",
                    done=done,
                    total=total,
                    trials_per_s=rate,
                    time_left_s=(total - done) / rate if rate else None,
                    message=st.message if self._stopping else "",
                )
            else:
                final = msg
        if ended and final is None:
            code = self._proc.wait(timeout=5.0) if self._proc is not None else None
            final = ["failed", f"the campaign process ended unexpectedly (exit code {code})"]
        st = replace(st, elapsed_s=now - self._t0)
        if final is not None or now - self._last_fail_poll > 1.0:
            self._last_fail_poll = now
            st = replace(st, failures=self.failures(st.campaign_id))
        if final is not None:
            kind, text = str(final[0]), str(final[1])
            resume = f"start it again with seed {st.seed} to resume"
            if kind == "done":
                st = replace(
                    st,
                    state="done",
                    campaign_id=text or st.campaign_id,
                    done=st.total,
                    time_left_s=0.0,
                    message="",
                )
            elif kind == "stopped":
                st = replace(st, state="stopped", time_left_s=None, message=f"stopped: {resume}")
            else:
                st = replace(
                    st,
                    state="failed",
                    time_left_s=None,
                    message=f"campaign failed: {text}; {resume}",
                )
            if self._proc is not None:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    self._proc.wait(timeout=5.0)
        self.status = st
        return st

    def failures(self, cid: str) -> int:
        """Stored trials of the campaign that did not end well (diverged or raised)."""
        from app.results import ResultsDB

        try:
            for c in ResultsDB(self.db_path).campaigns():
                if c["id"] == cid:
                    return int(c["done"]) - int(c["ok"])
        except Exception:  # the file is being created: keep the last count
            return self.status.failures
        return 0

    def close(self, timeout_s: float = 10.0) -> None:
        """Stop the child (asked first, then killed) and wait for it."""
        p = self._proc
        if p is None:
            return
        if p.poll() is None:
            with contextlib.suppress(OSError):
                p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=5.0)
        self._proc = None


if __name__ == "__main__":
    sys.exit(child_main())
