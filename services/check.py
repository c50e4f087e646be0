"""Scenario checks: run scenario files headless and hold each summary to its [expect] table.

`python -m app check [PATH ...] [--junit FILE]` (see `app/run_commands.py`): every scenario under the
paths, in parallel processes, one line each, JUnit XML for CI. A file's `[expect]` table
(`dynamics.expect.Expect`) names the outcome, flags and bounds on summary figures; a file
without one passes when its run completes without diverging. A file that does not validate,
or a run that raises, is a failure with its message, never a crash of the command.
"""

from __future__ import annotations

import io
import math
import time
import types
import typing
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from dynamics.expect import Bound, Expect
from dynamics.recording import FAILED_OUTCOMES
from dynamics.scenario_input import ScenarioError, load_scenario_dict, scenario_from_dict
from services.output import write_file_atomic
from services.takeoff_run import effective_scenario, run_scenario


def _kind_of(annotation: Any) -> str:
    args = typing.get_args(annotation) if isinstance(annotation, types.UnionType) else ()
    if Bound in args:
        return "figure"
    if bool in args:
        return "flag"
    return "other"


FIGURES: tuple[str, ...] = tuple(
    n for n, f in Expect.model_fields.items() if _kind_of(f.annotation) == "figure"
)
"""Summary figures an [expect] table may bound (numbers, SI as named)."""
FLAGS: tuple[str, ...] = tuple(
    n for n, f in Expect.model_fields.items() if _kind_of(f.annotation) == "flag"
)
"""Summary flags an [expect] table may require true or false."""


def _fmt(v: Any) -> str:
    """A summary value as the check prints it: null, true/false, 6 significant digits, 'text'."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | float):
        return f"{v:.6g}"
    return repr(v)


def bound_text(b: Bound) -> str:
    """A bound as text, e.g. 'min 20, max 300'."""
    parts = [f"{k} {_fmt(v)}" for k, v in (("min", b.min), ("max", b.max)) if v is not None]
    return ", ".join(parts)


@dataclass(frozen=True)
class Miss:
    """One expectation a summary does not meet: the figure, its value, what was required."""

    figure: str
    value: Any
    required: str

    @property
    def message(self) -> str:
        """E.g. 'obstacle_clearance_m = 12.3, below min 20'."""
        return f"{self.figure} = {_fmt(self.value)}, {self.required}"


def evaluate(expect: Expect | None, summary: Mapping[str, Any]) -> list[Miss]:
    """What a run's summary misses of an expectation, in the table's order (empty: it passes)."""
    out: list[Miss] = []
    outcome = summary.get("outcome")
    reason = summary.get("outcome_reason") or ""
    why = f" ({reason})" if reason else ""
    if expect is not None and expect.outcome is not None:
        if outcome != expect.outcome:
            out.append(Miss("outcome", outcome, f"expected {expect.outcome!r}{why}"))
    elif outcome in FAILED_OUTCOMES or outcome is None:
        out.append(Miss("outcome", outcome, f"expected a run that does not diverge{why}"))
    if expect is None:
        return out
    for name in FLAGS:
        want = getattr(expect, name)
        if want is not None and summary.get(name) is not want:
            out.append(Miss(name, summary.get(name), f"expected {_fmt(want)}"))
    for name in FIGURES:
        b: Bound | None = getattr(expect, name)
        if b is None:
            continue
        v = summary.get(name)
        if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
            out.append(Miss(name, v, f"not a finite number; bound {bound_text(b)}"))
        elif b.min is not None and v < b.min:
            out.append(Miss(name, v, f"below min {_fmt(b.min)}"))
        elif b.max is not None and v > b.max:
            out.append(Miss(name, v, f"above max {_fmt(b.max)}"))
    return out


Status = Literal["pass", "fail"]
FailKind = Literal["", "expectation", "invalid", "error"]


@dataclass
class CaseResult:
    """One scenario file checked: pass or fail, why, and how long it took (wall, s)."""

    path: str
    status: Status
    kind: FailKind = ""
    messages: list[str] = field(default_factory=list)
    time_s: float = 0.0
    outcome: str | None = None
    checked: dict[str, Any] = field(default_factory=dict)  # the figures the table bounds
    summary: dict[str, Any] | None = None

    @property
    def passed(self) -> bool:
        """True when every expectation held."""
        return self.status == "pass"

    @property
    def name(self) -> str:
        """The file name without its .toml suffix."""
        return Path(self.path).stem

    def line(self) -> str:
        """The one line the command prints for this scenario."""
        head = f"{'PASS' if self.passed else 'FAIL'}  {self.path}  ({self.time_s:.1f} s)"
        if self.passed:
            return head
        what = {"invalid": "invalid: ", "error": "error: "}.get(self.kind, "")
        return f"{head}: {what}{'; '.join(self.messages)}"


def check_file(path: str) -> CaseResult:
    """Validate, run and judge one scenario file (never raises; a worker's job)."""
    t0 = time.perf_counter()

    def done(**kw: Any) -> CaseResult:
        return CaseResult(path=path, time_s=time.perf_counter() - t0, **kw)

    try:
        sc = scenario_from_dict(load_scenario_dict(Path(path)))
        effective_scenario(sc)  # its coefficients against the defaults file's correction
    except ScenarioError as exc:
        return done(status="fail", kind="invalid", messages=list(exc.problems))
    try:
        summary = run_scenario(sc).summary
    except Exception as exc:  # a run that raises is this scenario's failure, not the command's
        return done(status="fail", kind="error", messages=[f"{type(exc).__name__}: {exc}"])
    misses = evaluate(sc.expect, summary)
    bounded = [n for n in (*FLAGS, *FIGURES) if sc.expect and getattr(sc.expect, n) is not None]
    return done(
        status="fail" if misses else "pass",
        kind="expectation" if misses else "",
        messages=[m.message for m in misses],
        outcome=summary.get("outcome"),
        checked={n: summary.get(n) for n in bounded},
        summary=summary,
    )


class CheckUsageError(Exception):
    """The command itself is misused (a path that does not exist, no scenario found)."""


def discover(paths: Iterable[Path], skip_dirs: Iterable[Path] = ()) -> list[Path]:
    """Scenario files under the paths (files as given, folders recursively: *.toml), each once.

    A folder in skip_dirs is left out of a walk from above it; named itself (or a path in it),
    it is checked. Hidden files and folders are left out of a walk; a *.toml that is not a
    regular file (a FIFO, a device, a symlink out of its folder) is kept, so that its own
    check fails naming it.
    """
    skips = [s.resolve() for s in skip_dirs]
    out: list[Path] = []
    seen: set[Path] = set()
    for p in paths:
        if not p.exists():
            raise CheckUsageError(f"{p}: no such file or folder")
        if p.is_dir():
            root = p.resolve()
            walk_skips = [s for s in skips if s != root and not root.is_relative_to(s)]
            files = []
            for f in sorted(p.rglob("*.toml")):
                rel = f.relative_to(p)
                if any(part.startswith(".") for part in rel.parts) or f.is_dir():
                    continue
                if any(f.resolve().is_relative_to(s) for s in walk_skips):
                    continue
                files.append(f)
            if not files:
                raise CheckUsageError(f"{p}: no scenario (*.toml) in this folder")
        else:
            files = [p]
        for f in files:
            key = f.resolve()
            if key not in seen:
                seen.add(key)
                out.append(f)
    if not out:
        raise CheckUsageError("no scenario to check")
    return out


def run_checks(
    files: list[Path], jobs: int, report: Callable[[CaseResult], None] | None = None
) -> list[CaseResult]:
    """Check the files on `jobs` processes; results in file order, reported in that order."""
    paths = [str(f) for f in files]
    results: list[CaseResult | None] = [None] * len(paths)
    nxt = 0

    def put(i: int, r: CaseResult) -> None:
        nonlocal nxt
        results[i] = r
        while nxt < len(results) and (ready := results[nxt]) is not None:
            if report is not None:
                report(ready)
            nxt += 1

    if jobs <= 1 or len(paths) == 1:
        for i, p in enumerate(paths):
            put(i, check_file(p))
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(paths))) as ex:
            futs: dict[Future[CaseResult], int] = {
                ex.submit(check_file, p): i for i, p in enumerate(paths)
            }
            for fut in as_completed(futs):
                i = futs[fut]
                try:
                    r = fut.result()
                except Exception as exc:  # the worker process died (a crash in the model)
                    r = CaseResult(
                        paths[i], "fail", "error", [f"worker failed: {type(exc).__name__}: {exc}"]
                    )
                put(i, r)
    return [r for r in results if r is not None]


def junit_tree(results: list[CaseResult], total_time_s: float) -> ET.ElementTree:
    """The results as a JUnit XML document: one testcase per scenario, a failure for each fail."""
    n_fail = sum(not r.passed for r in results)
    root = ET.Element(
        "testsuites",
        name="app check",
        tests=str(len(results)),
        failures=str(n_fail),
        errors="0",
        time=f"{total_time_s:.3f}",
    )
    suite = ET.SubElement(
        root,
        "testsuite",
        name="scenario checks",
        tests=str(len(results)),
        failures=str(n_fail),
        errors="0",
        skipped="0",
        time=f"{total_time_s:.3f}",
        timestamp=time.strftime("%Y-%m-%dT%H:%M:%S"),
    )
    for r in results:
        parent = Path(r.path).parent.as_posix().strip("./").replace("/", ".")
        case = ET.SubElement(
            suite,
            "testcase",
            classname=parent or "scenarios",
            name=r.name,
            file=r.path,
            time=f"{r.time_s:.3f}",
        )
        if not r.passed:
            fail = ET.SubElement(case, "failure", message="; ".join(r.messages), type=r.kind)
            fail.text = "\n".join(r.messages)
        out = [f"outcome: {r.outcome}"] if r.outcome is not None else []
        out += [f"{k} = {_fmt(v)}" for k, v in r.checked.items()]
        if out:
            ET.SubElement(case, "system-out").text = "\n".join(out)
    ET.indent(root)
    return ET.ElementTree(root)


def write_junit(results: list[CaseResult], path: Path, total_time_s: float) -> None:
    """Write the JUnit XML file atomically (its folder created if missing)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    junit_tree(results, total_time_s).write(buf, encoding="utf-8", xml_declaration=True)
    write_file_atomic(path, buf.getvalue())  # readable by a CI uploader
