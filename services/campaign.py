"""Campaigns: many takeoffs drawn from one scenario, stored and resumable.

A campaign is a scenario, its options and a seed. Trial i draws its random inputs from its
own generator, seeded by (seed, i): the draws do not depend on which worker runs it, in
what order, or whether the campaign was interrupted. The results go to the results
database one row per trial; the same campaign started again runs only the missing trials.
The trials run on local processes or on a Dask cluster; this process is the one writer of
the database, and the one process running the campaign: a second one resuming it on the same
database is refused while this one runs (`services.campaign_lock`). The statistical test and the series of the paper build on this
(`services.stats_campaign`, `services.series_campaign`).

The local pool's workers die with the campaign's process, kill -9 included: each asks Linux
for SIGKILL when its parent dies (`prctl(PR_SET_PDEATHSIG)`), checks that its parent is still
the process that started it (a parent killed before the prctl), and elsewhere watches its
parent from a thread (`die_with_parent`). A Dask cluster's workers are the cluster's own and
outlive a campaign (none is started here): when its process dies, the scheduler releases its
client's tasks, by Dask's design (those in flight finish on their workers, not tested here).
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from pydantic import BaseModel, ValidationError

from dynamics.recording import FAILED_OUTCOMES
from dynamics.scenario import Scenario
from dynamics.scenario_fields import choices, field_range
from dynamics.scenario_input import derive, scenario_from_dict
from services.campaign_lock import campaign_lock
from services.output import parquet_bytes, write_file_atomic
from services.results import Campaign, ResultsDB
from services.takeoff_run import run_scenario

OUTPUT_KEYS = (
    "outcome",
    "outcome_reason",
    "x_tvv_m",
    "x_dp_true_m",
    "tvv_error_m",
    "tvv_scored",
    "possible_from_start",
    "x_v1_m",
    "x_vr_m",
    "lead_m",
    "runway_reserve_m",
    "obstacle_clearance_m",
    "d_v1_error_at_tvv_m",
    "d_vr_error_at_tvv_m",
    "d_v1_error_rms_m",
    "d_vr_error_rms_m",
    "cg_mac",
    "tvv_error_tas_m",
    "first_nogo_x_m",
    "false_nogo",
)
"""The summary figures stored per trial (later figures are missing in trials stored earlier)."""


def campaign_id(sc: Scenario, options: dict[str, Any], seed: int, kind: str) -> str:
    """The key of a campaign: its kind, scenario, options and seed."""
    blob = json.dumps(
        {"kind": kind, "scenario": sc.content_hash(), "options": options, "seed": seed},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


M = TypeVar("M", bound=BaseModel)


def checked_options(
    model: type[M], values: dict[str, Any], labels: dict[str, str]
) -> tuple[M | None, list[str]]:
    """A campaign's options validated by their model: the options, or None and one message per
    bad value, named as this entry point names it, with what is allowed."""
    try:
        return model(**values), []
    except ValidationError as err:
        out = []
        for e in err.errors():
            name = str(e["loc"][0]) if e["loc"] else "(options)"
            given = e.get("input")
            rng = field_range((name,), root=model)
            try:
                words = ", ".join(choices(name, root=model))
            except KeyError:
                words = ""
            allowed = f"{rng[0]} to {rng[1]}" if rng else words or e["msg"]
            shown = repr(given) if isinstance(given, str) else given
            out.append(f"{labels.get(name, name)}: {shown} (allowed: {allowed})")
        return None, out


def run_trial(
    scenario_json: str, changes: dict[str, Any], keep_series: bool = False
) -> dict[str, Any]:
    """One trial in a worker: its status, reason and the stored figures (never raises);
    with keep_series also its time series as Parquet bytes (written by the one DB writer)."""
    t0 = time.perf_counter()
    try:
        sc = derive(scenario_from_dict(json.loads(scenario_json)), changes)
        res = run_scenario(sc)
        s = res.summary
        status = "diverged" if s["outcome"] in FAILED_OUTCOMES else "ok"
        out = {
            "status": status,
            "reason": s["outcome_reason"] if status != "ok" else "",
            "outputs": {k: s.get(k) for k in OUTPUT_KEYS},
            "wall_s": time.perf_counter() - t0,
        }
        if keep_series:
            out["series_parquet"] = parquet_bytes(res.series, {"scenario_hash": sc.content_hash()})
        return out
    except Exception as exc:  # recorded with its reason; the campaign goes on
        return {
            "status": "error",
            "reason": f"{type(exc).__name__}: {exc}",
            "outputs": {},
            "wall_s": time.perf_counter() - t0,
        }


def series_dir(db_path: Path, campaign_id: str) -> Path:
    """Where a campaign's per-trial time series are kept: beside the database file."""
    return db_path.parent / f"{db_path.stem}.series" / campaign_id


def series_file(db_path: Path, campaign_id: str, idx: int) -> Path:
    """The Parquet file of trial idx's time series."""
    return series_dir(db_path, campaign_id) / f"{idx:06d}.parquet"


def read_trial_series(db_path: Path, campaign_id: str, idx: int) -> dict[str, np.ndarray] | None:
    """Trial idx's stored time series (SI columns), or None when it was not kept."""
    import pyarrow.parquet as pq

    path = series_file(db_path, campaign_id, idx)
    if not path.exists():
        return None
    t = pq.read_table(path)
    return {name: t.column(name).to_numpy() for name in t.column_names}


Progress = Callable[[int, int], None]

PR_SET_PDEATHSIG = 1
"""Linux prctl(2) option: the signal a process gets when its parent dies."""

PARENT_POLL_S = 0.5
"""How often a worker without PR_SET_PDEATHSIG looks at its parent, s."""


def die_with_parent(parent_pid: int) -> None:
    """A pool worker's initializer: the worker ends when the campaign's process (parent_pid)
    dies, kill -9 included (SIGKILL from Linux, else a thread polling the parent)."""
    armed = False
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent_pid:  # the parent died before the prctl: no signal will come
        os._exit(1)
    if not armed:
        threading.Thread(
            target=_watch_parent, args=(parent_pid,), name="parent-watch", daemon=True
        ).start()


def _watch_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(PARENT_POLL_S)
    os._exit(1)


def resume_note(db: ResultsDB, camp: Campaign) -> str:
    """A sentence when this campaign is new but the database holds one of the same kind,
    scenario name, options and seed: that one no longer matches and is not resumed ("" else)."""
    if db.done_indices(camp.id):
        return ""
    old = db.namesakes(camp)
    if not old:
        return ""
    o = old[-1]
    return (
        f"campaign {o.id} in {db.path.name} has the same scenario name, options and seed but "
        f"was made from another scenario (hash {o.scenario_hash}, code {o.code_version}; this "
        f"one's is {camp.scenario_hash}): it no longer matches and is not resumed; this is a "
        f"new campaign, {camp.id}"
    )


def execute(
    camp: Campaign,
    db: ResultsDB,
    draw: Callable[[int], dict[str, Any]],
    workers: int | None = None,
    progress: Progress | None = None,
    stop_after: int | None = None,
    dask_address: str | None = None,
    keep_series: bool = False,
) -> Campaign:
    """Run a stored campaign's missing trials (local processes, or a Dask cluster) and record
    each as it comes back; draw(i) gives trial i's scenario changes (with its sim.seed).
    With keep_series each trial's time series is written beside the database before its row
    (a trial killed between the two is run again and its file replaced).
    One process at a time: CampaignBusyError when another runs this campaign on this database."""
    with campaign_lock(db.path, camp.id):
        return _execute(camp, db, draw, workers, progress, stop_after, dask_address, keep_series)


def _execute(
    camp: Campaign,
    db: ResultsDB,
    draw: Callable[[int], dict[str, Any]],
    workers: int | None,
    progress: Progress | None,
    stop_after: int | None,
    dask_address: str | None,
    keep_series: bool,
) -> Campaign:
    have = db.done_indices(camp.id)
    todo = [i for i in range(camp.trials) if i not in have]
    done = camp.trials - len(todo)
    if stop_after is not None:
        todo = todo[:stop_after]
    if progress:
        progress(done, camp.trials)
    if not todo:
        return camp
    n_workers = max(1, workers or os.cpu_count() or 1)
    draws = {i: draw(i) for i in todo}

    def store(i: int, res: dict[str, Any]) -> None:
        nonlocal done
        blob = res.pop("series_parquet", None)
        if blob is not None:
            path = series_file(db.path, camp.id, i)
            path.parent.mkdir(parents=True, exist_ok=True)
            write_file_atomic(path, blob)
            res["outputs"]["series_file"] = str(path.relative_to(db.path.parent))
        row = {"seed": draws[i].get("sim.seed", 0), "inputs": draws[i], **res}
        if db.record(camp, i, row):
            done += 1
        if progress:
            progress(done, camp.trials)

    if dask_address is not None:
        _run_on_dask(dask_address, camp.scenario_json, todo, draws, store, keep_series)
        return camp
    if n_workers == 1:
        for i in todo:
            store(i, run_trial(camp.scenario_json, draws[i], keep_series))
        return camp
    with ProcessPoolExecutor(
        max_workers=n_workers, initializer=die_with_parent, initargs=(os.getpid(),)
    ) as ex:
        pending: dict[Future[dict[str, Any]], int] = {}
        it = iter(todo)
        for i in it:  # keep every worker busy with a small queue, no more
            pending[ex.submit(run_trial, camp.scenario_json, draws[i], keep_series)] = i
            if len(pending) >= 2 * n_workers:
                break
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                i = pending.pop(fut)
                store(i, fut.result())
                nxt = next(it, None)
                if nxt is not None:
                    pending[ex.submit(run_trial, camp.scenario_json, draws[nxt], keep_series)] = nxt
    return camp


def check_dask(address: str, timeout_s: float = 30.0) -> None:
    """Raise RuntimeError naming the address when no Dask scheduler answers there."""
    try:
        from distributed import Client
    except ImportError as exc:  # pragma: no cover - the message is the point
        raise RuntimeError(
            "--dask needs dask.distributed: pip install 'dask[distributed]'"
        ) from exc
    try:
        with Client(address, timeout=timeout_s):
            pass
    except (OSError, TimeoutError) as exc:
        raise RuntimeError(f"--dask {address}: no scheduler answers ({exc})") from None


def _run_on_dask(
    address: str,
    scenario_json: str,
    todo: list[int],
    draws: dict[int, dict[str, Any]],
    store: Callable[[int, dict[str, Any]], None],
    keep_series: bool = False,
) -> None:
    """Send the trials to a Dask cluster (dask.distributed), a bounded window at a time; the
    results come back to this process, the one writer of the database."""
    try:
        from distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover - the message is the point
        raise RuntimeError(
            "--dask needs dask.distributed: pip install 'dask[distributed]'"
        ) from exc
    with Client(address) as client:
        window = max(2, 2 * sum(client.nthreads().values()))
        it = iter(todo)
        first = [next(it) for _ in range(min(window, len(todo)))]
        futs = {
            client.submit(run_trial, scenario_json, draws[i], keep_series, pure=False): i
            for i in first
        }
        ac = as_completed(list(futs))
        for fut in ac:
            i = futs.pop(fut)
            store(i, fut.result())
            nxt = next(it, None)
            if nxt is not None:
                f2 = client.submit(run_trial, scenario_json, draws[nxt], keep_series, pure=False)
                futs[f2] = nxt
                ac.add(f2)


def tqdm_progress(total_hint: int) -> Progress:
    """A terminal progress bar (trials per second, time left) on stderr."""
    from tqdm import tqdm  # only for a terminal

    bar = tqdm(total=total_hint, unit="trial", file=sys.stderr, dynamic_ncols=True)

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()
        if done >= total:
            bar.close()

    return update
