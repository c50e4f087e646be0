"""Issue 18, items 9 and 10: scenario files that are nested, huge, a FIFO, a device or a symlink
out of their folder are refused naming the file, within 1 s and bounded memory.

Real files, FIFOs and symlinks in tmp folders; `run` and `check` as real processes; the
library's listing (the Files tab's and the API's) holds only regular files inside its folder.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from pathlib import Path

import pytest

from dynamics.scenario_input import (
    MAX_SCENARIO_BYTES,
    MAX_SCENARIO_DEPTH,
    MAX_SCENARIO_ITEMS,
    ScenarioError,
    load_scenario,
)
from services.library import ScenarioLibrary

ROOT = Path(__file__).resolve().parent.parent
GOOD = (ROOT / "scenarios" / "table1_070t_energetic.toml").read_text()


def nested_arrays(p: Path) -> None:
    p.write_text("description = " + "[" * 100_000 + "]" * 100_000 + "\n")


def nested_tables(p: Path) -> None:
    p.write_text("description = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n")


def dotted_key(p: Path) -> None:
    p.write_text("a" + ".a" * 20_000 + " = 1\n")


def huge(p: Path) -> None:
    with p.open("w") as f:
        f.write("# padding\n" * (MAX_SCENARIO_BYTES // 10 + 10))


def many_keys(p: Path) -> None:
    p.write_text("".join(f"k{i} = 1\n" for i in range(90_000)))  # under the size limit


def long_array(p: Path) -> None:
    p.write_text("description = [" + "1," * 400_000 + "]\n")


def fifo(p: Path) -> None:
    os.mkfifo(p)


def device(p: Path) -> None:
    p.symlink_to("/dev/zero")


def symlink_out(p: Path) -> None:
    p.symlink_to("/etc/passwd")


def symlink_loop(p: Path) -> None:
    p.symlink_to(p)


BAD: dict[str, tuple[Callable[[Path], None], str]] = {
    "nested_arrays": (nested_arrays, "nested too deeply"),
    "nested_tables": (nested_tables, "nested too deeply"),
    "dotted_key": (dotted_key, "nested too deeply"),
    "huge": (huge, f"at most {MAX_SCENARIO_BYTES} bytes"),
    "many_keys": (many_keys, f"at most {MAX_SCENARIO_ITEMS}"),
    "long_array": (long_array, f"at most {MAX_SCENARIO_ITEMS}"),
    "fifo": (fifo, "a FIFO"),
    "device": (device, "a symlink out of its folder"),
    "symlink_out": (symlink_out, "a symlink out of its folder"),
    "symlink_loop": (symlink_loop, "symlink"),
}


@pytest.mark.parametrize("kind", list(BAD))
def test_refused_naming_the_file_within_a_second(kind: str, tmp_path: Path) -> None:
    """load_scenario on each bad file: ScenarioError naming it and the limit, under 1 s."""
    make, words = BAD[kind]
    p = tmp_path / f"{kind}.toml"
    make(p)
    t0 = time.perf_counter()
    with pytest.raises(ScenarioError) as exc:
        load_scenario(p)
    took = time.perf_counter() - t0
    (msg,) = exc.value.problems
    assert msg.startswith(f"{p}: ") and words in msg, msg
    assert took < 1.0, (kind, took)


def test_the_limits_leave_real_scenarios_alone(tmp_path: Path) -> None:
    """A scenario with bounds in [expect] (3 levels), a symlink inside its folder and a long
    description are read."""
    p = tmp_path / "ok.toml"
    p.write_text(GOOD + "\n[expect.x_tvv_m]\nmax = 5000.0\n")
    assert load_scenario(p).expect is not None
    link = tmp_path / "link.toml"
    link.symlink_to(p.name)
    assert load_scenario(link).name == load_scenario(p).name
    long_text = tmp_path / "long.toml"
    long_text.write_text(f'description = "{"y" * (MAX_SCENARIO_BYTES // 2)}"\n')
    assert len(load_scenario(long_text).description) == MAX_SCENARIO_BYTES // 2
    assert MAX_SCENARIO_DEPTH >= 3


@pytest.mark.parametrize("kind", ["nested_arrays", "fifo", "device", "huge", "dotted_key"])
def test_run_exits_2_naming_the_file(kind: str, tmp_path: Path) -> None:
    """`run FILE`: exit 2 with one line naming the file, quickly and in bounded memory."""
    make, words = BAD[kind]
    p = tmp_path / f"{kind}.toml"
    make(p)
    t0 = time.perf_counter()
    r = subprocess.run(
        [sys.executable, "-c", _RUN_AND_MEASURE, str(p)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    took = time.perf_counter() - t0
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert f"error: {p}: " in r.stderr and words in r.stderr, r.stderr
    rss_mb = float(r.stdout.strip().splitlines()[-1])
    assert rss_mb < 400, rss_mb
    assert took < 30, took  # the interpreter's start-up included; the read itself is timed above


_RUN_AND_MEASURE = """
import sys
from app.cli import main
rc = main(["run", sys.argv[1]])
# the process's own peak, MB: VmHWM (getrusage's ru_maxrss keeps the forking parent's peak
# across exec on Linux, here the whole test session's)
with open("/proc/self/status") as f:
    print(next(int(x.split()[1]) for x in f if x.startswith("VmHWM:")) / 1024)
sys.exit(rc)
"""


def test_check_gives_each_bad_file_its_own_failing_case(tmp_path: Path) -> None:
    """`check FOLDER` with a nested file, a FIFO, a device and a symlink out among good ones:
    one failing line and one JUnit case each, the good one still run and passed."""
    folder = tmp_path / "cases"
    folder.mkdir()
    (folder / "a_good.toml").write_text(GOOD)
    nested_arrays(folder / "b_nested.toml")
    fifo(folder / "c_fifo.toml")
    device(folder / "d_device.toml")
    symlink_out(folder / "e_passwd.toml")
    junit = tmp_path / "check.xml"
    p = subprocess.run(
        [sys.executable, "-m", "app", "check", str(folder), "--junit", str(junit), "-j", "1"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert p.returncode == 1, p.stdout + p.stderr
    lines = p.stdout.splitlines()
    assert len(lines) == 6, p.stdout
    assert lines[0].startswith(f"PASS  {folder / 'a_good.toml'}")
    for line, (name, words) in zip(
        lines[1:5],
        [
            ("b_nested", "nested too deeply"),
            ("c_fifo", "a FIFO"),
            ("d_device", "symlink out of its folder"),
            ("e_passwd", "symlink out of its folder"),
        ],
        strict=True,
    ):
        assert line.startswith(f"FAIL  {folder / name}.toml") and words in line, line
    assert lines[5].startswith("5 scenarios: 1 passed, 4 failed")
    cases = ET.parse(junit).getroot().findall("./testsuite/testcase")
    assert [c.get("name") for c in cases] == [
        "a_good",
        "b_nested",
        "c_fifo",
        "d_device",
        "e_passwd",
    ]
    assert [c.find("failure") is not None for c in cases] == [False, True, True, True, True]


def test_the_library_lists_only_regular_files_inside_its_folder(tmp_path: Path) -> None:
    """The listing of the Files tab and the API: a FIFO, a device, symlinks out of the folder
    and a loop are not listed; a symlink inside it is; listing takes well under a second."""
    shipped, user = tmp_path / "shipped", tmp_path / "user"
    shipped.mkdir()
    user.mkdir()
    (shipped / "s_good.toml").write_text(GOOD)
    (user / "u_good.toml").write_text(GOOD)
    (user / "u_link.toml").symlink_to("u_good.toml")
    fifo(user / "u_fifo.toml")
    device(user / "u_device.toml")
    symlink_out(user / "u_passwd.toml")
    symlink_loop(user / "u_loop.toml")
    (user / "u_out.toml").symlink_to(shipped / "s_good.toml")  # another folder of the stand's
    lib = ScenarioLibrary(shipped, user)
    t0 = time.perf_counter()
    names = [e.name for e in lib.entries()]
    assert time.perf_counter() - t0 < 1.0
    assert names == ["s_good", "u_good", "u_link"]
    for e in lib.entries():
        assert load_scenario(e.path).aircraft
