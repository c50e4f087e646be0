"""Bad input: one message per problem (field, value given, what is allowed), exit 2, nothing written."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = "scenarios/b737_reference.toml"
B737 = ["--set", "aircraft=737", "--set", "mass.gross_kg=55000"]


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "app", *args], cwd=ROOT, capture_output=True, text=True, timeout=120
    )


def error_lines(stderr: str) -> list[str]:
    return [ln for ln in stderr.splitlines() if ln.startswith("error: ")]


def run_bad(out_dir: Path, *args: str) -> list[str]:
    """Run with an --out in an empty folder; assert exit 2, no summary, no traceback, nothing written."""
    out_dir.mkdir(exist_ok=True)
    assert list(out_dir.iterdir()) == []
    out = out_dir / "run.csv"
    p = run_cli("run", *args, "--out", str(out))
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert p.stdout == ""
    assert "Traceback" not in p.stderr
    assert "internal error" not in p.stderr
    assert list(out_dir.iterdir()) == [], "a bad-input run wrote something"
    lines = error_lines(p.stderr)
    assert lines, p.stderr
    # every line of stderr is an error message, nothing else
    assert len(lines) == len(p.stderr.strip().splitlines()), p.stderr
    return lines


def test_out_of_range_value(tmp_path: Path) -> None:
    lines = run_bad(tmp_path / "out", *B737, "--set", "mass.cg_mac=0.9")
    assert len(lines) == 1, lines
    (ln,) = lines
    assert ln.startswith("error: mass.cg_mac:")
    assert "0.9" in ln
    assert "0.1 to 0.5" in ln


def test_wrong_type(tmp_path: Path) -> None:
    lines = run_bad(tmp_path / "out", "--set", "aircraft=737", "--set", 'mass.gross_kg="heavy"')
    assert len(lines) == 1, lines
    (ln,) = lines
    assert ln.startswith("error: mass.gross_kg:")
    assert "'heavy'" in ln
    assert "number" in ln  # what is allowed: a number


def test_bare_word_is_a_string_value(tmp_path: Path) -> None:
    # an unquoted non-TOML value is taken as a bare string, then refused as a number
    lines = run_bad(tmp_path / "out", "--set", "aircraft=737", "--set", "mass.gross_kg=heavy")
    assert len(lines) == 1, lines
    assert lines[0].startswith("error: mass.gross_kg:")
    assert "'heavy'" in lines[0]


def test_unknown_key(tmp_path: Path) -> None:
    lines = run_bad(tmp_path / "out", *B737, "--set", "mass.cgg=0.3")
    assert len(lines) == 1, lines
    (ln,) = lines
    assert ln.startswith("error: mass.cgg:")
    assert "unknown" in ln
    assert "0.3" in ln
    assert "gross_kg" in ln and "cg_mac" in ln


def test_unknown_top_level_key(tmp_path: Path) -> None:
    lines = run_bad(tmp_path / "out", *B737, "--set", "masss.gross_kg=55000")
    assert len(lines) == 1, lines
    (ln,) = lines
    assert ln.startswith("error: masss:")
    assert "unknown" in ln
    for k in ("mass", "airfield", "weather", "obstacle", "procedure", "failure"):
        assert k in ln


def test_unknown_aircraft(tmp_path: Path) -> None:
    from dynamics.catalog import known_aircraft

    lines = run_bad(tmp_path / "out", "--set", "aircraft=a380x", "--set", "mass.gross_kg=55000")
    assert len(lines) == 1, lines
    (ln,) = lines
    assert ln.startswith("error: aircraft:")
    assert "unknown aircraft" in ln
    assert "'a380x'" in ln
    names = list(known_aircraft())
    assert "737" in names
    allowed = ln.split("allowed:", 1)[1]
    for n in names:
        assert n in allowed


def test_bad_enum(tmp_path: Path) -> None:
    lines = run_bad(tmp_path / "out", *B737, "--set", "procedure.style=fast")
    assert len(lines) == 1, lines
    (ln,) = lines
    assert ln.startswith("error: procedure.style:")
    assert "'fast'" in ln
    assert "comfortable" in ln and "energetic" in ln


def test_file_not_toml(tmp_path: Path) -> None:
    bad = tmp_path / "garbage.toml"
    bad.write_text("this is [[ not = = toml\n{{{\n", encoding="utf-8")
    lines = run_bad(tmp_path / "out", str(bad))
    assert len(lines) == 1, lines
    assert str(bad) in lines[0]
    assert "not valid TOML" in lines[0]


def test_file_not_text(tmp_path: Path) -> None:
    bad = tmp_path / "binary.toml"
    bad.write_bytes(b"\xff\xfe\x00\x81garbage\x00\xc3\x28")
    lines = run_bad(tmp_path / "out", str(bad))
    assert len(lines) == 1, lines
    assert str(bad) in lines[0]
    assert "UTF-8" in lines[0]


def test_missing_file(tmp_path: Path) -> None:
    missing = tmp_path / "no_such_scenario.toml"
    lines = run_bad(tmp_path / "out", str(missing))
    assert len(lines) == 1, lines
    assert str(missing) in lines[0]
    assert "no such file" in lines[0]


def test_bad_set_syntax(tmp_path: Path) -> None:
    lines = run_bad(tmp_path / "out", *B737, "--set", "mass")
    assert len(lines) == 1, lines
    assert "'mass'" in lines[0] and "KEY=VALUE" in lines[0]


def test_several_problems_several_messages(tmp_path: Path) -> None:
    lines = run_bad(
        tmp_path / "out",
        *B737,
        "--set",
        "mass.cg_mac=0.9",
        "--set",
        "mass.cgg=0.3",
        "--set",
        "procedure.style=fast",
        "--set",
        "weather.qnh_hpa=500",
    )
    assert len(lines) == 4, lines
    fields = sorted(ln.removeprefix("error: ").split(":", 1)[0] for ln in lines)
    assert fields == ["mass.cg_mac", "mass.cgg", "procedure.style", "weather.qnh_hpa"]
    qnh = next(ln for ln in lines if "weather.qnh_hpa" in ln)
    assert "500" in qnh and "940.0 to 1070.0" in qnh


@pytest.mark.parametrize(
    "extra",
    [
        ["--set", "mass.cg_mac=0.9"],  # a field error hides the type mass-range error
        [
            "--set",
            "failure.engine=3",
            "--set",
            "failure.at_v1=true",
        ],  # mass error hides the engine-count error
    ],
    ids=["field_plus_type_mass", "type_mass_plus_engine_count"],
)
def test_scenario_level_problems_reported_with_others(tmp_path: Path, extra: list[str]) -> None:
    lines = run_bad(
        tmp_path / "out", "--set", "aircraft=737", "--set", "mass.gross_kg=80000", *extra
    )
    assert len(lines) == 2, lines


@pytest.mark.parametrize("mass", ["80000", "41999", "70001"])
def test_mass_outside_type_range(tmp_path: Path, mass: str) -> None:
    lines = run_bad(tmp_path / "out", "--set", "aircraft=737", "--set", f"mass.gross_kg={mass}")
    assert len(lines) == 1, lines
    (ln,) = lines
    assert "mass.gross_kg" in ln
    assert mass in ln
    assert "42000 to 70000" in ln


@pytest.mark.parametrize("mass", [42000.0, 70000.0])
def test_mass_type_range_bounds_accepted(mass: float) -> None:
    from dynamics.scenario_input import scenario_from_dict

    sc = scenario_from_dict({"aircraft": "737", "mass": {"gross_kg": mass}})
    assert sc.mass.gross_kg == mass


def test_failure_without_trigger(tmp_path: Path) -> None:
    lines = run_bad(tmp_path / "out", *B737, "--set", "failure.engine=1")
    assert len(lines) == 1, lines
    (ln,) = lines
    assert "failure" in ln
    assert "trigger" in ln
    for t in ("at_time_s", "at_speed_kmh", "at_position_m", "at_v1"):
        assert t in ln


def test_failure_with_two_triggers(tmp_path: Path) -> None:
    lines = run_bad(
        tmp_path / "out",
        *B737,
        "--set",
        "failure.engine=1",
        "--set",
        "failure.at_v1=true",
        "--set",
        "failure.at_time_s=10",
    )
    assert len(lines) == 1, lines
    assert "exactly one trigger" in lines[0]


def test_failed_run_leaves_existing_out_file_unchanged(tmp_path: Path) -> None:
    out = tmp_path / "run.csv"
    original = b"# precious earlier result\nt_s,x_m\n0.0,0.0\n\x00\xff binary tail"
    out.write_bytes(original)
    p = run_cli("run", REFERENCE, "--set", "mass.cg_mac=0.9", "--out", str(out))
    assert p.returncode == 2, p.stderr
    assert p.stdout == ""
    assert out.read_bytes() == original
    assert sorted(x.name for x in tmp_path.iterdir()) == ["run.csv"]  # no stray temporary file


def test_bad_out_extension_refused(tmp_path: Path) -> None:
    out = tmp_path / "foo.txt"
    p = run_cli("run", REFERENCE, "--out", str(out))
    assert p.returncode == 2, p.stderr
    assert p.stdout == ""  # no summary: nothing was run
    lines = error_lines(p.stderr)
    assert len(lines) == 1, p.stderr
    assert "foo.txt" in lines[0] and ".csv or .parquet" in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_out_missing_folder_refused(tmp_path: Path) -> None:
    out = tmp_path / "nodir" / "run.csv"
    p = run_cli("run", REFERENCE, "--out", str(out))
    assert p.returncode == 2, p.stderr
    assert p.stdout == ""
    lines = error_lines(p.stderr)
    assert len(lines) == 1 and "does not exist" in lines[0], p.stderr
    assert list(tmp_path.iterdir()) == []


def test_bad_out_extension_refused_before_the_sim_is_built(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import app.run_commands
    from app.cli import main

    built: list[object] = []

    class NoSim:
        def __init__(self, sc: object) -> None:
            built.append(sc)
            raise RuntimeError("the simulation was built")

    monkeypatch.setattr(app.run_commands, "prepare", NoSim)
    rc = main(["run", str(ROOT / REFERENCE), "--out", str(tmp_path / "foo.txt")])
    err = capsys.readouterr().err
    assert built == []
    assert rc == 2, err
    assert ".csv or .parquet" in err
    assert list(tmp_path.iterdir()) == []


def test_argparse_error_is_exit_2() -> None:
    p = run_cli("run", REFERENCE, "--no-such-option")
    assert p.returncode == 2
    assert p.stdout == ""


def test_out_folder_refused_before_running_and_outputs_readable(tmp_path: Path) -> None:
    """--out naming a folder: exit 2 at once; a written file has ordinary permissions."""
    d = tmp_path / "d.csv"
    d.mkdir()
    p = run_cli("run", "b737_reference", "--out", str(d))
    assert p.returncode == 2 and "is a folder" in p.stderr
    f = tmp_path / "ok.csv"
    assert run_cli("run", "b737_reference", "--out", str(f)).returncode == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~umask


def test_plot_path_refused_before_running(tmp_path: Path) -> None:
    """transients --plot to a missing folder or a non-HTML name: exit 2 with a message."""
    for bad in (tmp_path / "missing" / "f.html", tmp_path / "f.png"):
        p = run_cli("transients", "--plot", str(bad))
        assert p.returncode == 2 and "--plot" in p.stderr


def test_calibrate_refuses_meaningless_sets() -> None:
    """A hold-out of another procedure, or leave-one-out on one run: exit 2, not a fake score."""
    one = "scenarios/calibration/cal_085t_comfortable.toml"
    p = run_cli("calibrate", one, "--correction", "fixed", "--holdout", "table1_090t_energetic")
    assert p.returncode == 2 and "match no fitting" in p.stderr
    p = run_cli("calibrate", one, "--correction", "fixed")
    assert p.returncode == 2 and "at least 2" in p.stderr


def test_correction_coefficients_are_typed_fields(tmp_path: Path) -> None:
    """A coefficient out of its range, not finite, unknown, or not the correction's: refused
    when the scenario is read, naming the field and what is allowed (the range is the box
    `calibrate` searches)."""
    lines = run_bad(tmp_path / "a", "--set", "prediction.coefficients.l1=9.0")
    assert len(lines) == 1 and lines[0].startswith("error: prediction.coefficients.l1:"), lines
    assert "-3.0 to 1.0" in lines[0]
    lines = run_bad(tmp_path / "b", "--set", "prediction.coefficients.beta=nan")
    assert lines[0].startswith("error: prediction.coefficients.beta:") and "finite" in lines[0]
    lines = run_bad(tmp_path / "c", "--set", "prediction.coefficients.zz=1.0")
    assert lines[0].startswith("error: prediction.coefficients.zz: unknown key"), lines
    assert "e_scale" in lines[0]
    lines = run_bad(
        tmp_path / "d",
        "--set",
        'prediction.correction="printed"',
        "--set",
        "prediction.coefficients.l1=0.5",
    )
    assert lines == [
        "error: prediction.coefficients.l1: not a coefficient of the 'printed' correction; "
        "given 0.5 (allowed: k0, k1)"
    ]
    # no correction named: the defaults file's (energy) decides, checked all the same
    lines = run_bad(tmp_path / "e", "--set", "prediction.coefficients.k1=1.5")
    assert lines == [
        "error: prediction.coefficients.k1: not a coefficient of the 'energy' correction; "
        "given 1.5 (allowed: l1, l2, beta, delta, delta_t, delta0, e_scale, delta_gear, e_gear, mu, "
        "gust_loss)"
    ]


def test_a_scenario_error_crosses_a_process_boundary_whole() -> None:
    """A ScenarioError raised in a worker reaches the parent with its list of problems (it was
    rebuilt from its one joined string, and then printed a letter per line)."""
    import pickle

    from dynamics.scenario_input import ScenarioError

    e = pickle.loads(pickle.dumps(ScenarioError(["a.b: bad", "c.d: worse"])))
    assert isinstance(e, ScenarioError) and e.problems == ["a.b: bad", "c.d: worse"]
