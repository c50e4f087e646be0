"""The HTTP API on a real uvicorn server (loopback, free ports), real JSBSim runs, a real SQLite file.

Runs equal `python -m app run --json`; bad input is 422 with a message per field; limits
answer 413 / 429; scenario names cannot leave the scenarios folders; the operator token
rules beyond loopback; a client that disconnects, thousands of malformed requests and
schemathesis fuzzing leave the server healthy; a bounded load test loses no run.
"""

import json
import logging
import os
import random
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest

from api.app import create_app
from api.server import ApiServer
from services.auth import AccessPolicy
from services.limits import ApiLimits

ROOT = Path(__file__).resolve().parent.parent
FAST = "table1_070t_energetic"
"""A fast shipped scenario (about 0.4 s of CPU)."""
TOKEN = "op-token-4f1b9c2e7d"
LOAD_SECONDS = float(os.environ.get("API_LOAD_SECONDS", "60"))


@contextmanager
def api(
    tmp: Path,
    host: str = "127.0.0.1",
    access: AccessPolicy | None = None,
    limits: ApiLimits | None = None,
    **kw: Any,
) -> Iterator[tuple[ApiServer, httpx.Client]]:
    """A real uvicorn server on a free port, and a client to it."""
    app = create_app(tmp / "results.sqlite", access=access, limits=limits, **kw)
    srv = ApiServer(app, host, 0)
    srv.start()
    base = f"http://127.0.0.1:{srv.port}"
    try:
        with httpx.Client(base_url=base, timeout=60.0) as c:
            yield srv, c
    finally:
        srv.stop()


def wait_done(c: httpx.Client, run_id: str, timeout_s: float = 120.0) -> dict[str, Any]:
    """Poll a run until it is done or failed."""
    t_end = time.monotonic() + timeout_s
    while time.monotonic() < t_end:
        st = c.get(f"/runs/{run_id}", params={"wait_s": 5}).json()
        if st["status"] in ("done", "failed"):
            return st  # type: ignore[no-any-return]
    raise AssertionError(f"run {run_id} not finished in {timeout_s} s")


def raw_http(port: int, data: bytes, read: bool = True, timeout_s: float = 10.0) -> bytes:
    """Send raw bytes to the server; its answer (until it closes or times out)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout_s) as s:
        s.sendall(data)
        if not read:
            return b""
        out = b""
        try:
            while chunk := s.recv(65536):
                out += chunk
        except (TimeoutError, ConnectionResetError):
            pass
        return out


def same(a: Any, b: Any, path: str = "") -> None:
    """Deep equality to rounding (1e-6 relative or absolute)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), (path, set(a) ^ set(b))
        for k in a:
            same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-6, abs=1e-6), path
    else:
        assert a == b, path


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[ApiServer, httpx.Client]]:
    """One loopback server for the functional tests."""
    with api(tmp_path_factory.mktemp("api")) as sc:
        yield sc


def test_run_equals_the_command_line_and_its_time_series(
    server: tuple[ApiServer, httpx.Client],
) -> None:
    """A run submitted by name is the CLI's run; its time series comes as JSON columns."""
    _, c = server
    r = c.post("/runs", json={"scenario": FAST, "overrides": {"sim.seed": 3}})
    assert r.status_code == 202, r.text
    rid = r.json()["id"]
    assert r.headers["location"] == f"/runs/{rid}"
    assert r.json()["status"] in ("queued", "running")
    cli = subprocess.run(
        [sys.executable, "-m", "app", "run", FAST, "--set", "sim.seed=3", "--json"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    st = wait_done(c, rid)
    assert st["status"] == "done", st
    got = c.get(f"/runs/{rid}/summary").json()
    want = json.loads(cli.stdout)
    for k in ("wall_time_s", "code_version"):
        got.pop(k), want.pop(k)
    same(got, want)
    assert st["outcome"] == want["outcome"]
    assert st["scenario_hash"] == want["scenario_hash"]  # one meaning: the scenario as flown
    assert any(x["id"] == rid for x in c.get("/runs").json()["runs"])
    # time series: all columns, a selection, decimated with first and last kept
    full = c.get(f"/runs/{rid}/timeseries").json()
    n = full["samples_total"]
    assert full["samples"] == n > 100 and "x_m" in full["columns"]
    dec = c.get(f"/runs/{rid}/timeseries", params={"columns": "t_s,x_m", "max_points": 50}).json()
    assert set(dec["columns"]) == {"t_s", "x_m"} and dec["samples"] == 50
    assert dec["columns"]["t_s"][0] == full["columns"]["t_s"][0]
    assert dec["columns"]["t_s"][-1] == full["columns"]["t_s"][-1]
    assert np.all(np.diff(dec["columns"]["t_s"]) > 0)
    bad = c.get(f"/runs/{rid}/timeseries", params={"columns": "t_s,nope"})
    assert bad.status_code == 422 and "nope" in bad.text and "x_m" in bad.text


def test_a_full_scenario_object_runs_and_unknown_ids_are_404(
    server: tuple[ApiServer, httpx.Client],
) -> None:
    """A full scenario object (GET /scenarios/{name}) runs as its name does."""
    _, c = server
    sc = c.get(f"/scenarios/{FAST}").json()
    assert sc["valid"] and sc["scenario"]["mass"]["gross_kg"] == 70000.0
    r = c.post("/runs", json={"scenario": sc["scenario"], "overrides": {"sim.max_time_s": 20}})
    assert r.status_code == 202, r.text
    st = wait_done(c, r.json()["id"])
    assert st["status"] == "done" and st["outcome"] == "timeout"
    assert c.get("/runs/0123456789abcdef").status_code == 404
    assert c.get("/runs/0123456789abcdef/summary").status_code == 404
    assert c.get("/campaigns/0123456789abcdef").status_code == 404


def test_bad_input_is_422_with_a_message_per_field(server: tuple[ApiServer, httpx.Client]) -> None:
    """The scenario model's own messages (field, value given, allowed range), one per field."""
    _, c = server
    r = c.post(
        "/runs",
        json={"scenario": {"mass": {"gross_kg": 1.0}, "weather": {"isa_dev_c": 99}, "colour": 1}},
    )
    assert r.status_code == 422
    probs = {p["field"]: p["message"] for p in r.json()["detail"]}
    assert set(probs) == {"scenario.mass.gross_kg", "scenario.weather.isa_dev_c", "scenario.colour"}
    assert "given 1.0" in probs["scenario.mass.gross_kg"]
    assert "allowed: 2000" in probs["scenario.mass.gross_kg"]
    assert "unknown key" in probs["scenario.colour"] and "mass" in probs["scenario.colour"]
    r = c.post("/runs", json={"scenario": FAST, "overrides": {"mass.cg_mac": 0.9}})
    assert r.status_code == 422
    (p,) = r.json()["detail"]
    assert p["field"] == "overrides.mass.cg_mac" and "0.9" in p["message"] and "0.5" in p["message"]
    # the correction's coefficients are typed fields, checked as the command line checks them
    r = c.post("/runs", json={"overrides": {"prediction.coefficients.l1": 9}})
    assert r.status_code == 422
    (p,) = r.json()["detail"]
    assert p["field"] == "overrides.prediction.coefficients.l1" and "-3.0 to 1.0" in p["message"]
    r = c.post("/runs", json={"overrides": {"prediction.coefficients.k1": 1.5}})
    assert r.status_code == 422 and "not a coefficient of the 'energy'" in r.text, r.text
    # the aircraft type's own range, from the model
    r = c.post("/runs", json={"overrides": {"mass.gross_kg": 300000}})
    assert r.status_code == 422 and "allowed: 62000 to 115000" in r.text.replace(".0", "")
    for body, field in (
        (b"{not json", "(body)"),
        (b"[1, 2]", "(body)"),
        (b"", "(body)"),
        (b'{"scenario": 5}', "scenario"),
        (b'{"scenario": "' + FAST.encode() + b'", "extra": 1}', "extra"),
        (b'{"overrides": {"a b": 1}}', "overrides"),
        (b"[" * 50_000, "(body)"),
    ):
        r = c.post("/runs", content=body, headers={"content-type": "application/json"})
        assert r.status_code == 422, (body[:30], r.text)
        assert field in {p["field"] for p in r.json()["detail"]}, (body[:30], r.text)
    r = c.post("/campaigns", json={"trials": 0, "dist": "cauchy", "mass_3sigma_pct": 50})
    assert r.status_code == 422
    fields = {p["field"] for p in r.json()["detail"]}
    assert fields == {"trials", "dist", "mass_3sigma_pct"}
    assert "allowed: 0.0 to 30.0" in r.text
    r = c.get("/runs", params={"limit": 0})
    assert r.status_code == 422 and r.json()["detail"][0]["field"] == "limit"
    assert "allowed: 1 to 1000" in r.json()["detail"][0]["message"]


def test_limits_answer_413_and_429(tmp_path: Path) -> None:
    """Body size and trials 413, a full queue and a busy campaign slot 429; accepted runs end."""
    lim = ApiLimits(max_body_bytes=4096, run_workers=1, max_pending_runs=2, max_trials=12)
    with api(tmp_path, limits=lim) as (_srv, c):
        big = {"scenario": {"description": "x" * 5000}}
        r = c.post("/runs", json=big)
        assert r.status_code == 413 and "4096" in r.json()["detail"]

        def chunks() -> Iterator[bytes]:  # no Content-Length: counted while read
            yield b'{"scenario": {"description": "'
            for _ in range(10):
                yield b"y" * 1000
            yield b'"}}'

        r = c.post("/runs", content=chunks(), headers={"content-type": "application/json"})
        assert r.status_code == 413
        r = c.post("/campaigns", json={"scenario": FAST, "trials": 13})
        assert r.status_code == 413 and "limit of 12" in r.json()["detail"]
        codes, ids = [], []
        for _ in range(5):
            r = c.post("/runs", json={"scenario": FAST})
            codes.append(r.status_code)
            if r.status_code == 202:
                ids.append(r.json()["id"])
            else:
                assert "limit is 2" in r.json()["detail"] and r.headers["retry-after"]
        assert codes[:2] == [202, 202] and 429 in codes
        assert all(wait_done(c, i)["status"] == "done" for i in ids)
        # one campaign at a time; the second waits its turn (429), the first completes
        r1 = c.post("/campaigns", json={"scenario": FAST, "trials": 12, "seed": 5})
        assert r1.status_code == 202, r1.text
        cid = r1.json()["id"]
        r2 = c.post("/campaigns", json={"scenario": FAST, "trials": 12, "seed": 6})
        assert r2.status_code == 429 and "limit is 1" in r2.json()["detail"]
        t_end = time.monotonic() + 180
        while (st := c.get(f"/campaigns/{cid}").json())["status"] == "running":
            assert time.monotonic() < t_end
            time.sleep(0.5)
        assert st["status"] == "done", st
        assert st["progress"] == {"stored": 12, "trials": 12, "fraction": 1.0}
        assert st["summary"]["stored"] == 12 and st["summary"]["seed"] == 5
        tr = c.get(f"/campaigns/{cid}/trials", params={"offset": 10, "limit": 5}).json()
        assert tr["total"] == 12 and [t["idx"] for t in tr["trials"]] == [10, 11]
        assert "mass.gross_kg" in tr["trials"][0]["inputs"]
        listed = c.get("/campaigns").json()["campaigns"]
        assert next(x for x in listed if x["id"] == cid)["status"] == "done"
        again = c.post("/campaigns", json={"scenario": FAST, "trials": 12, "seed": 5})
        assert again.status_code == 200 and again.json()["status"] == "done"  # stored: not rerun
        # the same campaign through the command line's database reader
        out = subprocess.run(
            [
                sys.executable,
                "-m",
                "app",
                "campaign",
                "list",
                "--db",
                str(tmp_path / "results.sqlite"),
                "--json",
            ],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
            check=True,
        )
        assert cid in {x["id"] for x in json.loads(out.stdout)}


def test_scenario_names_cannot_leave_the_scenarios_folders(tmp_path: Path) -> None:
    """'../', absolute, encoded forms and symlinks out of the folders are refused."""
    shipped, user, outside = tmp_path / "shipped", tmp_path / "user", tmp_path / "outside"
    for d in (shipped, shipped / "calibration", user, outside):
        d.mkdir()
    text = (ROOT / "scenarios" / f"{FAST}.toml").read_text()
    (shipped / "good.toml").write_text(text)
    (shipped / "calibration" / "cal_one.toml").write_text(text)
    (user / "mine.toml").write_text(text)
    (outside / "secret.toml").write_text('description = "SECRET-MARKER"\n')
    (user / "evil.toml").symlink_to(outside / "secret.toml")
    (shipped / "linked").symlink_to(outside, target_is_directory=True)
    (user / "inside.toml").symlink_to(shipped / "good.toml")  # a link out of its own folder
    with api(tmp_path, shipped_dir=shipped, user_dir=user) as (srv, c):
        names = {e["name"] for e in c.get("/scenarios").json()["scenarios"]}
        assert names == {"good", "cal_one", "mine"}
        assert c.get("/scenarios/good").status_code == 200
        assert c.get("/scenarios/cal_one").json()["folder"] == "calibration"
        assert c.get("/scenarios/mine.toml").json()["shipped"] is False
        raw_paths = [
            "/scenarios/../outside/secret",
            "/scenarios/..%2Foutside%2Fsecret",
            "/scenarios/%2E%2E%2Foutside%2Fsecret",
            "/scenarios/..%5Coutside%5Csecret",
            "/scenarios/%2F" + "%2F".join(str(outside / "secret.toml").strip("/").split("/")),
            "/scenarios/" + str(outside / "secret.toml"),
            "/scenarios/evil",
            "/scenarios/evil.toml",
            "/scenarios/linked%2Fsecret",
            "/scenarios/%252e%252e%252foutside%252fsecret",
            "/scenarios/inside",
        ]
        for p in raw_paths:
            ans = raw_http(
                srv.port,
                f"GET {p} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n".encode(),
            )
            status = int(ans.split(b" ", 2)[1])
            assert status in (404, 422), (p, ans[:200])
            assert b"SECRET-MARKER" not in ans, p
        for ref in (
            "../outside/secret",
            str(outside / "secret.toml"),
            "evil",
            "linked/secret",
            "..",
            "%2e%2e%2fsecret",
        ):
            r = c.post("/runs", json={"scenario": ref})
            assert r.status_code == 422, (ref, r.text)
            assert r.json()["detail"][0]["field"] == "scenario"
            assert "SECRET-MARKER" not in r.text
        r = c.post("/runs", json={"scenario": "good", "overrides": {"sim.max_time_s": 10}})
        assert r.status_code == 202
        assert wait_done(c, r.json()["id"])["status"] == "done"


def test_operator_token_beyond_loopback(tmp_path: Path) -> None:
    """Bound to 0.0.0.0: reads open, changes need the bearer token; never echoed or logged."""
    logs: list[str] = []

    class Grab(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            logs.append(self.format(record))

    h = Grab(level=logging.DEBUG)
    logging.getLogger().addHandler(h)
    try:
        with api(tmp_path, host="0.0.0.0", access=AccessPolicy("0.0.0.0", TOKEN)) as (_srv, c):
            seen: list[str] = []
            assert c.get("/health").json()["access"] == "token"
            assert c.get("/scenarios").status_code == 200
            body = {"scenario": FAST, "overrides": {"sim.max_time_s": 10}}
            r = c.post("/runs", json=body)
            assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer"
            assert "Authorization: Bearer" in r.json()["detail"]
            seen.append(r.text + str(r.headers))
            for auth in (
                "Bearer wrong-token-123456",
                f"Basic {TOKEN}",
                f"Bearer {TOKEN}x",
                "Bearer",
            ):
                r = c.post("/runs", json=body, headers={"Authorization": auth})
                assert r.status_code in (401, 403), (auth, r.status_code)
                seen.append(r.text + str(r.headers))
            r = c.post("/campaigns", json={"trials": 1}, headers={"Authorization": "Bearer nope"})
            assert r.status_code == 403 and "refused" in r.json()["detail"]
            r = c.post("/runs", json=body, headers={"Authorization": f"Bearer {TOKEN}"})
            assert r.status_code == 202, r.text
            seen.append(r.text + str(r.headers))
            st = wait_done(c, r.json()["id"])
            seen.append(json.dumps(st))
            seen.append(c.get("/health").text + c.get("/openapi.json").text)
            assert all(TOKEN not in s for s in seen)
        with api(tmp_path, host="0.0.0.0", access=AccessPolicy("0.0.0.0", None)) as (_srv, c):
            r = c.post("/runs", json=body, headers={"Authorization": f"Bearer {TOKEN}"})
            assert r.status_code == 403 and "read-only" in r.json()["detail"]
            assert c.get("/health").json()["access"] == "read-only"
    finally:
        logging.getLogger().removeHandler(h)
    assert all(TOKEN not in line for line in logs)


def test_client_disconnecting_mid_run_leaves_the_server_healthy(
    server: tuple[ApiServer, httpx.Client],
) -> None:
    """A long-poll dropped, a half-sent body, a reader gone: the run ends, the server answers."""
    srv, c = server
    errors: list[str] = []

    class Grab(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            errors.append(self.format(record))

    h = Grab(level=logging.ERROR)
    logging.getLogger("uvicorn.error").addHandler(h)
    try:
        _disconnects(srv, c)
    finally:
        logging.getLogger("uvicorn.error").removeHandler(h)
    assert not errors, errors[:3]  # no unhandled exception in the application


def _disconnects(srv: ApiServer, c: httpx.Client) -> None:
    rid = c.post("/runs", json={"scenario": FAST, "overrides": {"sim.seed": 11}}).json()["id"]
    with socket.create_connection(("127.0.0.1", srv.port)) as s:  # dropped long-poll
        s.sendall(f"GET /runs/{rid}?wait_s=20 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
        time.sleep(0.3)
    with socket.create_connection(("127.0.0.1", srv.port)) as s:  # half a body, then gone
        s.sendall(
            b"POST /runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            b'Content-Length: 900\r\n\r\n{"scenario": "tab'
        )
        time.sleep(0.3)
    with socket.create_connection(("127.0.0.1", srv.port)) as s:  # submits, leaves at once
        body = json.dumps({"scenario": FAST, "overrides": {"sim.seed": 12}}).encode()
        s.sendall(
            b"POST /runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            + f"Content-Length: {len(body)}\r\n\r\n".encode()
            + body
        )
    assert wait_done(c, rid)["status"] == "done"
    with socket.create_connection(("127.0.0.1", srv.port)) as s:  # a reader gone mid-download
        s.sendall(f"GET /runs/{rid}/timeseries HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
        s.recv(100)
    assert c.get("/health").json()["status"] == "ok"
    r = c.post("/runs", json={"scenario": FAST, "overrides": {"sim.seed": 13}})
    assert wait_done(c, r.json()["id"])["status"] == "done"
    # the run submitted by the client that left at once was accepted and flown too
    runs = c.get("/runs", params={"limit": 1000}).json()["runs"]
    assert all(x["status"] in ("done", "queued", "running") for x in runs)


def test_thousands_of_malformed_requests(server: tuple[ApiServer, httpx.Client]) -> None:
    """2000 malformed requests: every answer 4xx, the server still runs takeoffs after."""
    srv, c = server
    rng = random.Random(1)
    codes: dict[int, int] = {}
    kinds = [
        lambda: c.post(
            "/runs", content=bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
        ),
        lambda: c.post("/runs", content=b'{"scenario": {"mass": {"gross_kg": "heavy"}}}'),
        lambda: c.post("/runs", json={"scenario": {"sim": {"dt_s": -1}}, "overrides": {"x": [1]}}),
        lambda: c.post("/campaigns", json={"trials": "many", "seed": -3}),
        lambda: c.post("/campaigns", content=b"\xff\xfe\x00garbage"),
        lambda: c.get(f"/runs/{rng.getrandbits(40):x}"),
        lambda: c.get("/runs/zz/timeseries", params={"max_points": -5}),
        lambda: c.get("/scenarios/" + "".join(rng.choice("./%~\\ab") for _ in range(20))),
        lambda: c.get("/campaigns/nothex!/trials", params={"offset": "x"}),
        lambda: c.request("PATCH", "/runs"),
    ]
    for i in range(2000):
        r = kinds[i % len(kinds)]()
        codes[r.status_code] = codes.get(r.status_code, 0) + 1
        assert 400 <= r.status_code < 500, (i % len(kinds), r.status_code, r.text[:200])
    for cl in ("abc", "-1", "99999999999999999999", "1e3"):  # declared lengths a client refuses
        ans = raw_http(
            srv.port,
            f"POST /runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: {cl}\r\n\r\n{{}}".encode(),
            timeout_s=3,
        )
        assert ans.startswith(b"HTTP/1.1 4"), (cl, ans[:100])
    for junk in (
        b"\x00\x01\x02\r\n\r\n",
        b"GET / HTTP/9.9\r\n\r\n",
        b"POST /runs HTTP/1.1\r\n" + b"X: y\r\n" * 5000,
    ):
        raw_http(srv.port, junk, timeout_s=3)
    assert c.get("/health").json()["status"] == "ok"
    r = c.post("/runs", json={"scenario": FAST, "overrides": {"sim.max_time_s": 10}})
    assert wait_done(c, r.json()["id"])["status"] == "done"
    print("malformed request answers by status:", dict(sorted(codes.items())))


def test_schemathesis_finds_no_server_error(tmp_path: Path) -> None:
    """Fuzz every operation of the OpenAPI document (bounded): no answer is a 5xx."""
    import schemathesis
    from hypothesis import HealthCheck, given, settings
    from hypothesis.errors import Unsatisfiable
    from schemathesis import GenerationMode

    lim = ApiLimits(run_workers=1, max_pending_runs=3, max_trials=3, campaign_workers=1)
    with api(tmp_path, limits=lim) as (srv, c):
        base = f"http://127.0.0.1:{srv.port}"
        schema = schemathesis.openapi.from_url(f"{base}/openapi.json")
        ops = [res.ok() for res in schema.get_all_operations()]
        assert len(ops) >= 10
        failures: list[str] = []
        codes: dict[str, dict[int, int]] = {}
        key_of = lambda op: f"{op.method.upper()} {op.path}"  # noqa: E731
        t0 = time.monotonic()
        for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE):
            for op in ops:
                n_examples = 30 if op.method.upper() == "POST" else 15

                @settings(
                    max_examples=n_examples,
                    deadline=None,
                    database=None,
                    suppress_health_check=list(HealthCheck),
                )
                @given(case=op.as_strategy(generation_mode=mode))
                def check(case: Any) -> None:
                    resp = case.call(base_url=base, timeout=30)
                    key = f"{case.method} {case.path}"
                    per = codes.setdefault(key, {})
                    per[resp.status_code] = per.get(resp.status_code, 0) + 1
                    if resp.status_code >= 500:
                        failures.append(f"{key}: {resp.status_code} {resp.text[:200]}")

                try:
                    check()
                except Unsatisfiable:  # no parameters to break: nothing negative to send
                    assert mode == GenerationMode.NEGATIVE, key_of(op)
        assert not failures, failures[:5]
        assert c.get("/health").json()["status"] == "ok"
        print(
            f"schemathesis: {len(ops)} operations fuzzed in {time.monotonic() - t0:.1f} s: {codes}"
        )
        assert codes["POST /runs"].get(202, 0) + codes["POST /runs"].get(429, 0) > 0


def test_load_no_run_lost_and_status_latency(tmp_path: Path) -> None:
    """8 clients submit and poll runs for a minute: every accepted run reaches done."""
    lim = ApiLimits(max_runs_kept=5000, max_pending_runs=64)
    with api(tmp_path, limits=lim) as (srv, _):
        base = f"http://127.0.0.1:{srv.port}"
        accepted: list[str] = []
        finished: dict[str, str] = {}
        lat_s: list[float] = []
        refused = [0]
        errors: list[str] = []
        lock = threading.Lock()
        t_end = time.monotonic() + LOAD_SECONDS

        def client(k: int) -> None:
            with httpx.Client(base_url=base, timeout=30.0) as c:
                mine: list[str] = []
                while time.monotonic() < t_end:
                    r = c.post("/runs", json={"scenario": FAST, "overrides": {"sim.seed": k}})
                    if r.status_code == 429:
                        with lock:
                            refused[0] += 1
                        time.sleep(0.5)
                        continue
                    if r.status_code != 202:
                        errors.append(f"submit {r.status_code} {r.text[:200]}")
                        return
                    rid = r.json()["id"]
                    mine.append(rid)
                    with lock:
                        accepted.append(rid)
                    while True:
                        t0 = time.perf_counter()
                        st = c.get(f"/runs/{rid}")
                        dt = time.perf_counter() - t0
                        with lock:
                            lat_s.append(dt)
                        if st.status_code != 200:
                            errors.append(f"poll {st.status_code}")
                            return
                        if st.json()["status"] in ("done", "failed"):
                            with lock:
                                finished[rid] = st.json()["status"]
                            break
                        time.sleep(0.1)

        threads = [threading.Thread(target=client, args=(k,)) for k in range(8)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(LOAD_SECONDS + 300)
        assert not errors, errors[:5]
        with httpx.Client(base_url=base, timeout=30.0) as c:
            for rid in accepted:  # none lost: each still known and done
                assert c.get(f"/runs/{rid}").json()["status"] == "done", rid
        assert len(accepted) >= 8 and set(finished) == set(accepted)
        assert set(finished.values()) == {"done"}
        p50, p95 = np.percentile(np.array(lat_s) * 1e3, [50, 95])
        print(
            f"load: {len(accepted)} runs accepted and done in {LOAD_SECONDS:.0f} s by 8 clients, "
            f"{refused[0]} refused (429), {len(lat_s)} status polls: p50 {p50:.1f} ms, p95 {p95:.1f} ms"
        )
        assert p95 < 1000.0


def test_serve_command_no_ui(tmp_path: Path) -> None:
    """`python -m app serve --no-ui`: prints its URL, serves the API, a busy port exits 2;
    bound beyond loopback it asks for the token (from the environment, never printed)."""
    port = free_port()
    env = dict(os.environ, STAND_OPERATOR_TOKEN=TOKEN)
    cmd = [sys.executable, "-m", "app", "serve", "--no-ui", "--api-port", str(port)]
    cmd += ["--db", str(tmp_path / "s.sqlite"), "--host", "0.0.0.0"]
    p = subprocess.Popen(
        cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        line = p.stdout.readline() if p.stdout else ""
        assert f":{port}/" in line and "changes need the operator token" in line, line
        base = f"http://127.0.0.1:{port}"
        with httpx.Client(base_url=base, timeout=30) as c:
            doc = c.get("/openapi.json").json()
            assert "/runs" in doc["paths"] and "/campaigns" in doc["paths"]
            assert c.get("/docs").status_code == 200
            root = c.get("/")  # the URL printed leads to the API's document
            assert root.status_code == 307 and root.headers["location"] == "/docs"
            body = {"scenario": FAST, "overrides": {"sim.max_time_s": 10}}
            assert c.post("/runs", json=body).status_code == 401
            r = c.post("/runs", json=body, headers={"Authorization": f"Bearer {TOKEN}"})
            assert r.status_code == 202
            assert wait_done(c, r.json()["id"])["status"] == "done"
        busy = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
        assert busy.returncode == 2
        assert f"port {port}" in busy.stderr and "busy" in busy.stderr
        assert TOKEN not in busy.stdout + busy.stderr
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)
        assert p.returncode == 0, err
        assert TOKEN not in line + out + err
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()


def free_port() -> int:
    """A port free on loopback now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_serve_command_starts_the_stand_and_the_api_together(tmp_path: Path) -> None:
    """`python -m app serve`: the stand and the API in one process, both URLs printed, one
    Ctrl-C stops both; the API port taken by the stand's own port is refused."""
    port, api_port = free_port(), free_port()
    cmd = [sys.executable, "-m", "app", "serve", "--port", str(port), "--api-port", str(api_port)]
    cmd += ["--db", str(tmp_path / "s.sqlite")]
    same_port = subprocess.run(
        [*cmd[:4], "--port", str(port), "--api-port", str(port)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert same_port.returncode == 2 and "--api-port" in same_port.stderr
    p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        lines: list[str] = []
        t_end = time.monotonic() + 120
        while not any(f":{port}/" in ln for ln in lines) and time.monotonic() < t_end:
            ln = p.stdout.readline() if p.stdout else ""
            if not ln:
                break
            lines.append(ln)
        text = "".join(lines)
        assert f"http://127.0.0.1:{api_port}/" in text and f"http://127.0.0.1:{port}/" in text, text
        assert httpx.get(f"http://127.0.0.1:{api_port}/openapi.json", timeout=30).status_code == 200
        assert httpx.get(f"http://127.0.0.1:{port}/", timeout=30).status_code == 200
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
        assert p.returncode == 0, err
        for prt in (port, api_port):  # both closed
            with pytest.raises(httpx.ConnectError):
                httpx.get(f"http://127.0.0.1:{prt}/", timeout=5)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
