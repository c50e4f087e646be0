"""Scenario checks: the [expect] table, its evaluation, discovery, the command and JUnit XML."""

from __future__ import annotations

import subprocess
import sys
import typing
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

from app.cli import main
from dynamics.expect import Expect
from dynamics.recording import OUTCOMES
from dynamics.scenario import Scenario
from dynamics.scenario_input import ScenarioError, load_scenario, scenario_from_dict
from services.check import (
    FIGURES,
    FLAGS,
    CaseResult,
    CheckUsageError,
    check_file,
    discover,
    evaluate,
    write_junit,
)
from services.library import ScenarioLibrary, scenario_toml
from ui.fields import Draft

ROOT = Path(__file__).resolve().parent.parent

# the fastest shipped kind of run: full thrust from a standing start, energy reached early
FAST = """name = "{name}"
aircraft = "tu204"
[mass]
gross_kg = 70000.0
[procedure]
style = "energetic"
"""


def expect(table: dict[str, Any]) -> Expect:
    """An Expect validated as a scenario file's table is."""
    sc = scenario_from_dict({"expect": table})
    assert sc.expect is not None
    return sc.expect


def messages(table: dict[str, Any], summary: dict[str, Any]) -> list[str]:
    """The miss messages of a table against a summary."""
    return [m.message for m in evaluate(expect(table), summary)]


# --- the expectations, exactly -----------------------------------------------------------------

S = {
    "outcome": "cleared",
    "outcome_reason": "obstacle passed",
    "obstacle_clearance_m": 25.0,
    "tvv_error_m": -3.5,
    "x_tvv_m": None,
    "tail_strike": False,
}


def test_min_max_both() -> None:
    assert messages({"obstacle_clearance_m": {"min": 20}}, S) == []
    assert messages({"obstacle_clearance_m": {"min": 25}}, S) == []  # inclusive
    assert messages({"obstacle_clearance_m": {"min": 25.5}}, S) == [
        "obstacle_clearance_m = 25, below min 25.5"
    ]
    assert messages({"obstacle_clearance_m": {"max": 25}}, S) == []
    assert messages({"obstacle_clearance_m": {"max": 24.9}}, S) == [
        "obstacle_clearance_m = 25, above max 24.9"
    ]
    both = {"tvv_error_m": {"min": -10, "max": 10}}
    assert messages(both, S) == []
    assert messages(both, {**S, "tvv_error_m": 10.25}) == ["tvv_error_m = 10.25, above max 10"]
    assert messages(both, {**S, "tvv_error_m": -10.25}) == ["tvv_error_m = -10.25, below min -10"]


def test_null_figure_fails_naming_it() -> None:
    assert messages({"x_tvv_m": {"min": 0}}, S) == [
        "x_tvv_m = null, not a finite number; bound min 0"
    ]
    assert messages({"lead_m": {"min": -5, "max": 5}}, S) == [
        "lead_m = null, not a finite number; bound min -5, max 5"
    ]  # a figure missing from the summary altogether counts as null
    assert messages({"x_tvv_m": {"max": 1}}, {**S, "x_tvv_m": float("inf")}) == [
        "x_tvv_m = inf, not a finite number; bound max 1"
    ]


def test_outcome_and_flags() -> None:
    assert messages({"outcome": "cleared"}, S) == []
    assert messages({"outcome": "rejected_stopped"}, S) == [
        "outcome = 'cleared', expected 'rejected_stopped' (obstacle passed)"
    ]
    assert messages({"tail_strike": False}, S) == []
    assert messages({"tail_strike": True}, S) == ["tail_strike = false, expected true"]
    assert messages({"tail_strike": False}, {**S, "tail_strike": True}) == [
        "tail_strike = true, expected false"
    ]
    # every miss is reported, outcome first, then flags, then figures
    assert messages(
        {"obstacle_clearance_m": {"min": 30}, "outcome": "overrun", "tail_strike": True}, S
    ) == [
        "outcome = 'cleared', expected 'overrun' (obstacle passed)",
        "tail_strike = false, expected true",
        "obstacle_clearance_m = 25, below min 30",
    ]


def test_no_expect_passes_unless_diverged() -> None:
    assert evaluate(None, S) == []
    div = {**S, "outcome": "diverged", "outcome_reason": "JSBSim stopped"}
    assert [m.message for m in evaluate(None, div)] == [
        "outcome = 'diverged', expected a run that does not diverge (JSBSim stopped)"
    ]
    # a table without an outcome still fails a divergence; one that names it passes it
    assert len(evaluate(expect({"tail_strike": False}), div)) == 1
    assert evaluate(expect({"outcome": "diverged"}), div) == []
    assert evaluate(None, {**S, "outcome": "obstacle_strike"}) == []


# --- the [expect] table as part of the scenario model --------------------------------------------


@pytest.mark.parametrize(
    ("table", "problem"),
    [
        ({"x_tv_m": {"min": 1}}, "expect: unknown key 'x_tv_m' (allowed keys here: outcome, "),
        ({"x_tvv_m": {"mn": 1}}, "expect.x_tvv_m: unknown key 'mn' (allowed keys here: min, max)"),
        ({"x_tvv_m": {"min": 5, "max": 1}}, "expect.x_tvv_m: min 5 is above max 1"),
        ({"x_tvv_m": {}}, "expect.x_tvv_m: a bound needs min, max or both"),
        ({"outcome": "clear"}, "expect.outcome: Input should be 'cleared', 'obstacle_strike'"),
        ({"x_tvv_m": {"min": float("nan")}}, "expect.x_tvv_m.min: Input should be a finite number"),
    ],
)
def test_bad_expect_tables_are_refused(table: dict[str, Any], problem: str) -> None:
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict({"expect": table})
    assert len(exc.value.problems) == 1
    assert exc.value.problems[0].startswith(problem), exc.value.problems


def test_unknown_key_message_lists_every_figure() -> None:
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict({"expect": {"nope": 1}})
    for name in ("outcome", *FLAGS, *FIGURES):
        assert name in exc.value.problems[0]
    assert "wall_time_s" not in exc.value.problems[0]  # machine-dependent: not checkable


def test_outcomes_are_the_simulations() -> None:
    ann = Expect.model_fields["outcome"].annotation
    lit = next(a for a in typing.get_args(ann) if a is not type(None))
    assert typing.get_args(lit) == OUTCOMES


def test_expect_survives_save_reload_draft_schema_and_hash(tmp_path: Path) -> None:
    sc = load_scenario(ROOT / "scenarios" / "table1_105t_comfortable.toml")
    assert sc.expect is not None and sc.expect.tvv_error_m is not None
    assert "[expect]" in scenario_toml(sc)
    lib = ScenarioLibrary(ROOT / "scenarios", tmp_path)
    saved = load_scenario(lib.save(sc, "mine"))
    assert saved.expect == sc.expect
    draft = Draft.of(sc)  # the panel edits other fields and keeps the table
    draft.data["mass"]["gross_kg"] = 100_000.0
    assert draft.validate() and draft.scenario is not None
    assert draft.scenario.expect == sc.expect
    schema = Scenario.model_json_schema()
    assert "expect" in schema["properties"]
    assert set(schema["$defs"]["Expect"]["properties"]) == {"outcome", *FLAGS, *FIGURES}
    # the expectations do not change the run: not in the scenario's hash (campaign ids)
    assert sc.model_copy(update={"expect": None}).content_hash() == sc.content_hash()


def test_campaign_trial_of_a_scenario_with_expect() -> None:
    from services.campaign import run_trial
    from services.stats_campaign import StatsOptions, trial_scenario

    nominal = load_scenario(ROOT / "scenarios" / "table1_070t_energetic.toml")
    assert nominal.expect is not None
    base = trial_scenario(nominal, StatsOptions(trials=1))
    assert base.expect == nominal.expect
    res = run_trial(base.model_dump_json(), {"mass.gross_kg": 71_000.0, "sim.seed": 1})
    assert res["status"] == "ok", res
    assert res["outputs"]["outcome"] == "cleared"


# --- discovery ------------------------------------------------------------------------------------


def test_discover(tmp_path: Path) -> None:
    top = tmp_path / "sc"
    for rel in ("b.toml", "a.toml", "sub/c.toml", "user/u.toml", ".hidden/h.toml", "x.txt"):
        (top / rel).parent.mkdir(parents=True, exist_ok=True)
        (top / rel).write_text("")
    user = top / "user"
    rel = lambda fs: [f.relative_to(top).as_posix() for f in fs]  # noqa: E731
    assert rel(discover([top], [user])) == ["a.toml", "b.toml", "sub/c.toml"]
    assert rel(discover([top], [])) == ["a.toml", "b.toml", "sub/c.toml", "user/u.toml"]
    assert rel(discover([user], [user])) == ["user/u.toml"]  # named: checked
    assert rel(discover([user / "u.toml", top / "a.toml", top], [user])) == [
        "user/u.toml",
        "a.toml",
        "b.toml",
        "sub/c.toml",
    ]  # each once, in the order named
    with pytest.raises(CheckUsageError, match="no such file"):
        discover([top / "missing"])
    (top / "empty").mkdir()
    with pytest.raises(CheckUsageError, match="no scenario"):
        discover([top / "empty"])


def test_invalid_files_fail_without_a_run(tmp_path: Path) -> None:
    cases = {
        "not_toml.toml": ("mass = [", "not valid TOML"),
        "bad_field.toml": ("[mass]\ngross_kg = 1.0\n", "mass.gross_kg:"),
        "bad_expect.toml": ("[expect]\nx_tvv = { min = 1 }\n", "expect: unknown key 'x_tvv'"),
        "min_max.toml": ("[expect]\nlead_m = { min = 3, max = 2 }\n", "min 3 is above max 2"),
        "coefficient.toml": (
            "[prediction.coefficients]\nk1 = 1.5\n",
            "not a coefficient of the 'energy' correction",  # the defaults file's correction
        ),
    }
    for name, (text, want) in cases.items():
        p = tmp_path / name
        p.write_text(text)
        r = check_file(str(p))
        assert not r.passed and r.kind == "invalid", r
        assert any(want in m for m in r.messages), r.messages
        assert r.time_s < 2.0 and r.summary is None
        assert r.line().startswith(f"FAIL  {p}  (") and "invalid: " in r.line()


def test_shipped_scenario_passes_and_figures_match_the_summary() -> None:
    r = check_file(str(ROOT / "scenarios" / "table1_070t_energetic.toml"))
    assert r.passed, r.messages
    assert r.outcome == "cleared" and r.checked["possible_from_start"] is True
    s = r.summary
    assert s is not None
    numbers = {
        k
        for k, v in s.items()
        if isinstance(v, int | float | type(None)) and not isinstance(v, bool)
    }
    flags = {k for k, v in s.items() if isinstance(v, bool)}
    # every number of the summary (but the machine's wall time) can be bounded, every flag required
    assert set(FIGURES) == numbers - {"wall_time_s", "data_card"}
    assert set(FLAGS) == flags


# --- the command and JUnit XML --------------------------------------------------------------------


def test_junit_is_well_formed_with_awkward_text(tmp_path: Path) -> None:
    res = [
        CaseResult("scenarios/a.toml", "pass", time_s=1.25, outcome="cleared"),
        CaseResult("x/b.toml", "fail", "invalid", ['name: <&> "quoted"', "second"], 0.5),
    ]
    out = tmp_path / "deep" / "junit.xml"  # the folder is made
    write_junit(res, out, 1.75)
    root = ET.parse(out).getroot()
    suite = root.find("testsuite")
    assert suite is not None and suite.get("tests") == "2" and suite.get("failures") == "1"
    cases = suite.findall("testcase")
    assert [c.get("name") for c in cases] == ["a", "b"]
    assert [c.get("time") for c in cases] == ["1.250", "0.500"]
    f = cases[1].find("failure")
    assert f is not None and f.get("message") == 'name: <&> "quoted"; second'
    assert f.get("type") == "invalid" and f.text == 'name: <&> "quoted"\nsecond'
    assert not list(tmp_path.glob("deep/.*.tmp"))


def test_check_command_pass_fail_invalid(tmp_path: Path) -> None:
    folder = tmp_path / "cases"
    folder.mkdir()
    (folder / "a_pass.toml").write_text(
        FAST.format(name="a_pass")
        + '[expect]\noutcome = "cleared"\nobstacle_clearance_m = { min = 10.7 }\n'
    )
    (folder / "b_impossible.toml").write_text(
        FAST.format(name="b_impossible") + "[expect]\nobstacle_clearance_m = { min = 5000 }\n"
    )
    (folder / "c_invalid.toml").write_text(
        FAST.format(name="c_invalid").replace("70000.0", '"heavy"')
    )
    junit = tmp_path / "check.xml"
    p = subprocess.run(
        [sys.executable, "-m", "app", "check", str(folder), "--junit", str(junit), "-j", "2"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert p.returncode == 1, p.stdout + p.stderr
    lines = p.stdout.splitlines()
    assert len(lines) == 4, p.stdout  # one per scenario, in file order, then the tally
    assert lines[0].startswith(f"PASS  {folder / 'a_pass.toml'}  (")
    assert lines[1].startswith(f"FAIL  {folder / 'b_impossible.toml'}  (")
    assert "obstacle_clearance_m = " in lines[1] and ", below min 5000" in lines[1]
    assert lines[2].startswith(f"FAIL  {folder / 'c_invalid.toml'}  (")
    assert "invalid: mass.gross_kg: Input should be a valid number" in lines[2]
    assert lines[3].startswith("3 scenarios: 1 passed, 2 failed (")
    root = ET.parse(junit).getroot()
    cases = root.findall("./testsuite/testcase")
    assert [c.get("name") for c in cases] == ["a_pass", "b_impossible", "c_invalid"]
    fails = {c.get("name"): c.find("failure") for c in cases if c.find("failure") is not None}
    assert set(fails) == {"b_impossible", "c_invalid"}
    msg = fails["b_impossible"].get("message")  # type: ignore[union-attr]
    value = float(msg.split(" = ")[1].split(",")[0])
    assert msg == f"obstacle_clearance_m = {value:.6g}, below min 5000" and 100 < value < 400
    times = [float(c.get("time") or "nan") for c in cases]
    assert times[0] > 0.1 and times[1] > 0.1 and 0.0 <= times[2] < 1.0  # runs, then no run
    assert root.get("tests") == "3" and root.get("failures") == "2"


def test_check_command_misuse(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(tmp_path / "missing")]) == 2
    assert "no such file or folder" in capsys.readouterr().err
    assert main(["check", str(tmp_path)]) == 2  # an empty folder: nothing to check
    assert "no scenario" in capsys.readouterr().err
    (tmp_path / "a.toml").write_text("")
    assert main(["check", str(tmp_path), "--jobs", "0"]) == 2
    assert "--jobs: 0 (allowed: 1 or more)" in capsys.readouterr().err
    assert main(["check", str(tmp_path), "--junit", str(tmp_path)]) == 2
    capsys.readouterr()
    (tmp_path / "plain").write_text("")  # --junit in a "folder" that is a file: before any run
    assert main(["check", str(tmp_path / "a.toml"), "--junit", str(tmp_path / "plain" / "x")]) == 2
    err = capsys.readouterr()
    assert "--junit: cannot make its folder" in err.err and "FAIL" not in err.out
    assert main(["check", "--bogus"]) == 2


def test_check_takes_a_scenario_name_as_run_does(capsys: pytest.CaptureFixture[str]) -> None:
    """`check table1_070t_energetic` finds the shipped file, as `run` would."""
    assert main(["check", "table1_070t_energetic"]) == 0
    assert "PASS" in capsys.readouterr().out


def test_default_is_the_shipped_folder() -> None:
    """The command's default walk: scenarios/ with its subfolders, the operator's scenarios/user/
    (git-ignored) left out unless named."""
    from services import library

    files = discover([library.SCENARIOS_DIR], [library.USER_SCENARIOS_DIR])
    names = {f.relative_to(library.SCENARIOS_DIR).as_posix() for f in files}
    assert {"table1_090t_comfortable.toml", "rejected_takeoff_90t.toml"} <= names
    assert any(n.startswith("calibration/") for n in names)
    assert not any(n.startswith("user/") for n in names)
