"""A statistical campaign run in a child process: the one job of the browser stand and the API.

The campaign runs `services.stats_campaign.run_stats_campaign` in a process of its own
(`python -m services.campaign_job`, not forked from the server's threads), so its trials
never take the server's interpreter lock: a live takeoff keeps its pace, the API answers,
the publish loop is never blocked. With one worker the child runs the trials itself; with
more it keeps its own pool. Progress comes back through a pipe; a stop request (SIGTERM) is
a flag the child checks at every trial (the trials in flight finish and are stored, the
campaign can be resumed with the same seed). A failure of the campaign, or of the child
process itself, becomes a message, never an exception in the server.
"""

from __future__ import annotations

import contextlib
import json
import os
import queue
import secrets
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from dynamics.scenario_input import scenario_from_dict
from services.campaign import campaign_id
from services.library import ROOT
from services.results import ResultsDB, utc_now
from services.stats_campaign import StatsOptions, run_stats_campaign

State = Literal["idle", "starting", "running", "done", "stopped", "failed"]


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
    started_utc: str = ""

    @property
    def active(self) -> bool:
        """True while the campaign is being set up or runs."""
        return self.state in ("starting", "running")


def child_main() -> int:
    """The child process (`python -m services.campaign_job`): read the job as one JSON line on stdin,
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
            on_note=lambda text: say("note", text),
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
        self._note = ""  # the campaign's resume note, shown while it runs
        self.status = JobStatus()

    def start(
        self,
        scenario_json: str,
        scenario_name: str,
        options: StatsOptions,
        seed: int | None,
        workers: int,
    ) -> str:
        """Start the campaign (seed None: one is drawn); "" when started, else why not."""
        if self.status.active:
            return "a campaign is running; stop it or wait for its end"
        drawn = seed is None
        seed = secrets.randbelow(2**31 - 1) if seed is None else seed
        opts = options.model_dump()
        nominal = scenario_from_dict(json.loads(scenario_json))  # as the child will see it
        cid = campaign_id(nominal, opts, seed, "stats")
        self._t0 = time.monotonic()
        self._first = None
        self._stopping = False
        self._note = ""
        self._lines = queue.Queue()
        self.status = JobStatus(
            state="starting",
            campaign_id=cid,
            scenario=scenario_name,
            seed=seed,
            seed_drawn=drawn,
            workers=workers,
            total=options.trials,
            options=opts,
            message="starting the campaign process...",
            started_utc=utc_now(),
        )
        job = {
            "scenario_json": scenario_json,
            "options": opts,
            "seed": seed,
            "workers": workers,
            "db_path": str(self.db_path),
        }
        root = str(ROOT)
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH", "")) if p)
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "services.campaign_job"],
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
                    message=st.message if self._stopping else self._note,
                )
            elif msg[0] == "note":
                self._note = str(msg[1])
                st = replace(st, message=st.message if self._stopping else self._note)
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
                    message=self._note,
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
