"""The run contract: the --json summary, determinism, --out CSV/Parquet with provenance, schema, --set."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = "scenarios/b737_reference.toml"

REQUIRED_KEYS = {
    "outcome",
    "v1_mps",
    "vr_mps",
    "v2_mps",
    "x_v1_m",
    "x_vr_m",
    "x_liftoff_m",
    "v_liftoff_mps",
    "x_35ft_m",
    "obstacle_clearance_m",
    "min_speed_after_liftoff_mps",
    "min_speed_after_35ft_mps",
    "over_mtow",
    "events",
    "sim_time_s",
    "wall_time_s",
    "steps",
}
DOCUMENTED_OUTCOMES = {
    "cleared",
    "obstacle_strike",
    "overrun",
    "rejected_stopped",
    "rejected_overrun",
    "diverged",
}


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "app", *args], cwd=ROOT, capture_output=True, text=True, timeout=300
    )


def run_json(*args: str) -> dict[str, Any]:
    p = run_cli("run", *args, "--json")
    assert p.returncode == 0, p.stderr
    text = p.stdout
    assert text.endswith("\n") and text.count("\n") == 1, "expected exactly one line on stdout"
    obj, end = json.JSONDecoder().raw_decode(text)
    assert text[end:].strip() == "", "anything after the JSON object"
    assert isinstance(obj, dict)
    return obj


@pytest.fixture(scope="module")
def ref() -> dict[str, Any]:
    return run_json(REFERENCE)


@pytest.fixture(scope="module")
def csv_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("csv") / "run.csv"
    return out, run_json(REFERENCE, "--out", str(out))


@pytest.fixture(scope="module")
def parquet_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("pq") / "run.parquet"
    return out, run_json(REFERENCE, "--out", str(out))


def read_csv(path: Path) -> tuple[dict[str, str], list[str], np.ndarray]:
    lines = path.read_text(encoding="utf-8").splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].startswith("#"):
        key, _, value = lines[i].lstrip("#").strip().partition(":")
        header[key.strip()] = value.strip()
        i += 1
    rows = list(csv.reader(lines[i:]))
    cols, data = rows[0], rows[1:]
    assert all(len(r) == len(cols) for r in data)
    return header, cols, np.array([[float(x) for x in r] for r in data])


# --- the summary -------------------------------------------------------------------------------


def test_summary_has_required_keys(ref: dict[str, Any]) -> None:
    missing = REQUIRED_KEYS - set(ref)
    assert not missing, missing
    for k in REQUIRED_KEYS - {"outcome", "over_mtow", "events", "steps"}:
        assert ref[k] is None or isinstance(ref[k], float | int), (k, ref[k])
    assert isinstance(ref["over_mtow"], bool)
    assert isinstance(ref["steps"], int) and not isinstance(ref["steps"], bool) and ref["steps"] > 0
    assert ref["sim_time_s"] > 0.0
    assert ref["wall_time_s"] >= 0.0
    assert ref["seed"] == 0
    assert ref["scenario"] == "b737_reference"
    assert ref["aircraft"] == "737"
    assert ref["mass_kg"] == 55000.0


def test_outcome_vocabulary(ref: dict[str, Any]) -> None:
    from dynamics.recording import OUTCOMES

    assert set(OUTCOMES) >= DOCUMENTED_OUTCOMES
    assert ref["outcome"] in OUTCOMES
    # the reference: a light 737 on 3000 m, a 100 m obstacle 1 km past the end
    assert ref["outcome"] == "cleared", ref.get("outcome_reason")
    assert ref["obstacle_clearance_m"] > 0.0


def test_v_speed_order(ref: dict[str, Any]) -> None:
    assert ref["v1_mps"] > 0.0
    assert ref["v1_mps"] <= ref["vr_mps"] < ref["v2_mps"]


def test_distance_order(ref: dict[str, Any]) -> None:
    xs = [ref["x_v1_m"], ref["x_vr_m"], ref["x_liftoff_m"], ref["x_35ft_m"]]
    assert all(x is not None for x in xs), xs
    assert 0.0 < xs[0] <= xs[1] <= xs[2] <= xs[3]
    assert ref["x_35ft_m"] < ref["x_obstacle_m"]


def test_events(ref: dict[str, Any]) -> None:
    events = ref["events"]
    assert isinstance(events, list) and events
    for e in events:
        assert isinstance(e, dict)
        assert isinstance(e["name"], str) and e["name"]
        assert isinstance(e["t_s"], float | int)
        assert isinstance(e["x_m"], float | int)
    times = [e["t_s"] for e in events]
    assert times == sorted(times), "events not in time order"
    assert times[-1] <= ref["sim_time_s"] + 1e-6
    by_name = {e["name"]: e for e in events}
    for name, key in (
        ("v1", "x_v1_m"),
        ("vr", "x_vr_m"),
        ("liftoff", "x_liftoff_m"),
        ("35ft", "x_35ft_m"),
    ):
        assert name in by_name, name
        assert by_name[name]["x_m"] == pytest.approx(ref[key], abs=1e-3)
    assert by_name["liftoff"]["cas_mps"] == pytest.approx(ref["v_liftoff_mps"], abs=1e-3)


def test_speed_after_liftoff(ref: dict[str, Any]) -> None:
    assert 0.0 < ref["min_speed_after_liftoff_mps"] <= ref["min_speed_after_35ft_mps"]
    assert ref["v_liftoff_mps"] >= ref["vr_mps"]


def test_determinism(ref: dict[str, Any]) -> None:
    again = run_json(REFERENCE)
    a = {k: v for k, v in ref.items() if k != "wall_time_s"}
    b = {k: v for k, v in again.items() if k != "wall_time_s"}
    assert a == b


def test_out_does_not_change_the_summary(
    ref: dict[str, Any], csv_run: tuple[Path, dict[str, Any]]
) -> None:
    _, s = csv_run
    assert {k: v for k, v in s.items() if k != "wall_time_s"} == {
        k: v for k, v in ref.items() if k != "wall_time_s"
    }


# --- time series files -------------------------------------------------------------------------


UNIT_COLUMNS = {
    "t_s",
    "x_m",
    "y_m",
    "h_cg_m",
    "h_low_m",
    "tas_mps",
    "cas_mps",
    "gs_mps",
    "theta_deg",
}
BARE_NAMES = {
    "t",
    "time",
    "x",
    "y",
    "h",
    "alt",
    "cas",
    "tas",
    "gs",
    "v",
    "speed",
    "theta",
    "alpha",
    "thrust",
}


def test_csv_provenance_and_columns(csv_run: tuple[Path, dict[str, Any]]) -> None:
    path, summary = csv_run
    assert path.exists()
    assert [p.name for p in path.parent.iterdir()] == ["run.csv"]  # no temporary left behind
    header, cols, data = read_csv(path)
    assert header["code_version"] == summary["code_version"]
    assert header["scenario_hash"] == summary["scenario_hash"]
    assert header["seed"] == "0"
    assert set(cols) >= UNIT_COLUMNS, set(cols)
    assert not (BARE_NAMES & set(cols))
    assert len(cols) == len(set(cols))
    assert data.shape[0] > 10 and data.shape[1] == len(cols)
    t = data[:, cols.index("t_s")]
    assert np.all(np.diff(t) > 0.0)
    assert t[-1] == pytest.approx(summary["sim_time_s"], abs=0.1)
    x = data[:, cols.index("x_m")]
    assert np.all(np.diff(x) >= -1e-2)  # no going backwards (sub-mm creep while the gear settles)
    assert x[-1] == pytest.approx(summary["events"][-1]["x_m"], abs=20.0)


def test_parquet_columns_and_provenance(
    csv_run: tuple[Path, dict[str, Any]], parquet_run: tuple[Path, dict[str, Any]]
) -> None:
    import pyarrow.parquet as pq

    path, summary = parquet_run
    assert [p.name for p in path.parent.iterdir()] == ["run.parquet"]
    table = pq.read_table(path)
    _, cols, data = read_csv(csv_run[0])
    assert table.column_names == cols
    meta = table.schema.metadata
    assert meta is not None and b"takeoff_stand" in meta
    prov = json.loads(meta[b"takeoff_stand"])
    assert prov["code_version"] == summary["code_version"]
    assert prov["scenario_hash"] == summary["scenario_hash"]
    assert prov["seed"] == 0
    # same scenario, deterministic run: the same numbers in both files
    pq_data = np.column_stack([table.column(c).to_numpy() for c in cols])
    assert pq_data.shape == data.shape
    assert np.array_equal(pq_data, data, equal_nan=True)


# --- schema and --set --------------------------------------------------------------------------


def test_schema() -> None:
    p = run_cli("schema")
    assert p.returncode == 0, p.stderr
    schema = json.loads(p.stdout)
    assert schema.get("type") == "object"
    props = schema["properties"]
    for k in (
        "aircraft",
        "mass",
        "airfield",
        "weather",
        "obstacle",
        "procedure",
        "failure",
        "reject",
        "sim",
    ):
        assert k in props, k
    mass = schema["$defs"]["Mass"]["properties"]
    assert mass["cg_mac"]["minimum"] == 0.1 and mass["cg_mac"]["maximum"] == 0.5
    assert schema["$defs"]["Mass"].get("additionalProperties") is False
    style = schema["$defs"]["Procedure"]["properties"]["style"]
    assert set(style["enum"]) == {"comfortable", "energetic"}


def test_set_dotted_key_changes_the_run(ref: dict[str, Any]) -> None:
    s = run_json(REFERENCE, "--set", "obstacle.distance_m=500")
    assert ref["x_obstacle_m"] - s["x_obstacle_m"] == 500.0
    assert s["x_obstacle_m"] == 3000.0 + 500.0
    assert s["scenario_hash"] != ref["scenario_hash"]
    # the takeoff roll is the same; only the obstacle moved
    assert s["x_liftoff_m"] == ref["x_liftoff_m"]


def test_over_mtow(ref: dict[str, Any]) -> None:
    assert ref["over_mtow"] is False
    s = run_json("--set", "aircraft=737", "--set", "mass.gross_kg=65000")
    assert s["mass_kg"] == 65000.0
    assert s["over_mtow"] is True
