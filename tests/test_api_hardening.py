"""Issue 18, the HTTP API's side, on a real uvicorn server (loopback, real sockets, httpx):
slow connections and the per-address cap, foreign Host / Origin and text/plain bodies,
wrong-token throttling, runs across a restart and a bad database, the contract's quirks."""

import json
import logging
import os
import resource
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
from test_api import FAST, ROOT, TOKEN, api, free_port, wait_done

from dynamics.scenario_input import ScenarioError, apply_overrides
from services.auth import AccessPolicy, OriginPolicy
from services.limits import ApiLimits
from services.throttle import FailureThrottle


class Grab(logging.Handler):
    """Every log line, for counting."""

    def __init__(self) -> None:
        super().__init__(level=logging.DEBUG)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(self.format(record))


def slow_socket(port: int, source: str) -> socket.socket:
    """A connection from `source` that sends half a request's headers and waits."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10, source_address=(source, 0))
    s.sendall(b"GET /health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")
    return s


def closed_by_server(s: socket.socket, within_s: float) -> bytes | None:
    """What the server sent before closing `s` (None: still open after within_s)."""
    s.settimeout(within_s)
    out = b""
    try:
        while chunk := s.recv(4096):
            out += chunk
    except TimeoutError:
        return None
    except ConnectionResetError:
        pass
    return out


# ----------------------------------------------------------------- item 3: slow connections


def test_slow_connections_are_capped_per_address_and_timed_out(tmp_path: Path) -> None:
    """cap + 40 half-sent requests from one address: the ones beyond the cap are refused at
    once, /health from another address answers within 1 s, the held ones close at the
    header timeout."""
    cap, timeout_s = 30, 2.0
    lim = ApiLimits(max_connections_per_address=cap, header_timeout_s=timeout_s)
    with api(tmp_path, limits=lim) as (srv, c):
        t0 = time.monotonic()
        socks = [slow_socket(srv.port, "127.0.0.2") for _ in range(cap + 40)]
        refused = [closed_by_server(s, 0.5) for s in socks[cap:]]
        assert all(r is not None and b" 503 " in r for r in refused), refused[:2]
        t1 = time.perf_counter()
        assert c.get("/health").json()["status"] == "ok"  # from 127.0.0.1
        health_s = time.perf_counter() - t1
        assert health_s < 1.0
        held = socks[:cap]
        answers = [closed_by_server(s, timeout_s + 3.0) for s in held]
        closed_after_s = time.monotonic() - t0
        assert all(a is not None and b" 408 " in a for a in answers), answers[:2]
        assert timeout_s - 0.5 <= closed_after_s < timeout_s + 3.0
        for s in socks:
            s.close()
        # the address is free again once its connections are gone
        again = slow_socket(srv.port, "127.0.0.2")
        assert closed_by_server(again, 0.5) is None
        again.close()
        print(
            f"slow connections: {cap} held, 40 refused (503); /health {health_s * 1e3:.0f} ms; "
            f"held ones closed after {closed_after_s:.1f} s (header timeout {timeout_s} s)"
        )


def test_out_of_descriptors_is_logged_once_a_window(tmp_path: Path) -> None:
    """The server at `ulimit -n 256`, 400 slow connections with the cap above: accept fails
    for lack of descriptors, logged once a window (not per attempt), served again after the
    header timeout."""
    port = free_port()
    cmd = [sys.executable, "-m", "app", "serve", "--no-ui", "--api-port", str(port)]
    cmd += ["--db", str(tmp_path / "s.sqlite"), "--api-max-connections-per-address", "1000"]
    cmd += ["--api-header-timeout-s", "3"]

    def low_limit() -> None:
        resource.setrlimit(resource.RLIMIT_NOFILE, (256, 256))

    p = subprocess.Popen(
        cmd,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=low_limit,
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
    )
    socks: list[socket.socket] = []
    try:
        assert p.stdout is not None and f":{port}/" in p.stdout.readline()
        for _ in range(400):
            try:
                socks.append(slow_socket(port, "127.0.0.2"))
            except OSError:
                break
        time.sleep(2.0)
        for s in socks:
            s.close()
        time.sleep(1.5)
        r = httpx.get(f"http://127.0.0.1:{port}/health", timeout=10)
        assert r.status_code == 200
    finally:
        p.terminate()
        _, err = p.communicate(timeout=60)
    lines = [ln for ln in err.splitlines() if "Too many open files" in ln or "resource" in ln]
    assert lines, err[-2000:]  # descriptors did run out, and it was said
    assert len(lines) <= 3, lines[:5]
    assert "Traceback" not in err, err[-2000:]
    print(f"out of descriptors: {len(err)} bytes of stderr, {len(lines)} line(s): {lines[0]}")


# ------------------------------------------------------------- item 4: Origin, Host, bodies


def test_foreign_origin_host_and_text_plain_are_refused(tmp_path: Path) -> None:
    """The probe's curl (text/plain, Origin evil.example) and a rebinding Host get 403 / 415;
    the API's own origin and an allowed one pass."""
    origins = OriginPolicy("127.0.0.1", allowed_origins=("http://localhost:9999",))
    with api(tmp_path, origins=origins) as (srv, c):
        own = f"http://127.0.0.1:{srv.port}"
        body = json.dumps({"scenario": FAST, "overrides": {"sim.max_time_s": 10}})
        r = c.post(
            "/runs",
            content="{}",
            headers={"content-type": "text/plain", "Origin": "http://evil.example"},
        )
        assert r.status_code == 403 and "evil.example" in r.json()["detail"]
        r = c.post("/runs", content=body, headers={"content-type": "text/plain"})
        assert r.status_code == 415 and "application/json" in r.json()["detail"]
        r = c.post("/runs", content=body)  # no content type at all
        assert r.status_code == 415
        r = c.post("/campaigns", content='{"trials": 1}', headers={"content-type": "text/plain"})
        assert r.status_code == 415
        for h in ("evil.example", f"evil.example:{srv.port}", "127.0.0.1.evil.example"):
            r = c.get("/health", headers={"Host": h})
            assert r.status_code == 403 and "Host" in r.json()["detail"], h
        r = c.get("/runs", headers={"Origin": "null"})
        assert r.status_code == 403
        for ok_origin in (own, "http://localhost:9999"):
            r = c.post(
                "/runs",
                content=body,
                headers={"content-type": "application/json", "Origin": ok_origin},
            )
            assert r.status_code == 202, (ok_origin, r.text)
        for host in (f"localhost:{srv.port}", f"[::1]:{srv.port}", f"127.0.0.1:{srv.port}"):
            assert c.get("/health", headers={"Host": host}).status_code == 200, host
        assert c.get("/docs").status_code == 200


def test_allowed_hosts_beyond_loopback(tmp_path: Path) -> None:
    """Bound beyond loopback any Host is answered unless names are set; then only those."""
    access = AccessPolicy("0.0.0.0", TOKEN)
    with api(tmp_path, host="0.0.0.0", access=access) as (_srv, c):
        assert c.get("/health", headers={"Host": "stand.example"}).status_code == 200
        r = c.get("/health", headers={"Origin": "http://evil.example"})
        assert r.status_code == 403
    origins = OriginPolicy("0.0.0.0", allowed_hosts=("stand.example",))
    with api(tmp_path, host="0.0.0.0", access=access, origins=origins) as (_srv, c):
        assert c.get("/health", headers={"Host": "stand.example:1"}).status_code == 200
        assert c.get("/health", headers={"Host": "other.example"}).status_code == 403


# ---------------------------------------------------------------- item 6: wrong tokens


def test_throttle_window_pure() -> None:
    """Five failures a window, then refused with the time left; one log line a window."""
    now = [100.0]
    t = FailureThrottle(max_failures=5, window_s=60.0, clock=lambda: now[0])
    lines = [t.failure("a") for _ in range(5)]
    assert lines[0] and not any(lines[1:])
    assert t.retry_after_s("a") == 60.0 and t.retry_after_s("b") == 0.0
    now[0] += 59.5
    assert t.retry_after_header("a") == "1"
    now[0] += 1.0
    assert t.retry_after_s("a") == 0.0
    line = t.failure("a")
    assert "5 failure(s) in its previous window" in line


def test_wrong_tokens_are_throttled_per_address_and_logged_once(tmp_path: Path) -> None:
    """200 wrong tokens from one address: 5 answered 403, the rest 429 with Retry-After,
    one log line; the right token waits its turn there; another address is not held."""
    grab = Grab()
    logging.getLogger("takeoff_stand.api").addHandler(grab)
    lim = ApiLimits(token_failures_per_window=5, token_window_s=3.0)
    body = {"scenario": FAST, "overrides": {"sim.max_time_s": 10}}
    try:
        access = AccessPolicy("0.0.0.0", TOKEN)
        with api(tmp_path, host="0.0.0.0", access=access, limits=lim) as (srv, c):
            t0 = time.monotonic()
            codes = [
                c.post("/runs", json=body, headers={"Authorization": f"Bearer guess{i:08d}"})
                for i in range(200)
            ]
            assert [r.status_code for r in codes[:5]] == [403] * 5
            assert {r.status_code for r in codes[5:]} == {429}
            assert 1 <= int(codes[-1].headers["retry-after"]) <= 3
            r = c.post("/runs", json=body, headers={"Authorization": f"Bearer {TOKEN}"})
            assert r.status_code == 429  # no answer to any token until the window ends
            other = httpx.Client(
                base_url=f"http://127.0.0.1:{srv.port}",
                transport=httpx.HTTPTransport(local_address="127.0.0.2"),
                timeout=30,
            )
            with other:
                r = other.post("/runs", json=body, headers={"Authorization": f"Bearer {TOKEN}"})
                assert r.status_code == 202, r.text
            time.sleep(max(0.0, 3.2 - (time.monotonic() - t0)))
            r = c.post("/runs", json=body, headers={"Authorization": f"Bearer {TOKEN}"})
            assert r.status_code == 202, r.text
    finally:
        logging.getLogger("takeoff_stand.api").removeHandler(grab)
    wrong = [ln for ln in grab.lines if "wrong operator token" in ln]
    assert len(wrong) == 1 and "127.0.0.1" in wrong[0], grab.lines
    assert all(TOKEN not in ln for ln in grab.lines)


# ------------------------------------------------------------- item 12: runs across restart


def test_runs_survive_a_restart_and_queued_ones_run_again(tmp_path: Path) -> None:
    """Finished runs' summaries come back from the database, queued ones are flown after the
    restart, the retention rule is stated and applied."""
    lim = ApiLimits(run_workers=1, max_runs_kept=3, max_series_kept=2)
    with api(tmp_path, limits=lim) as (_srv, c):
        first = c.post("/runs", json={"scenario": FAST, "overrides": {"sim.seed": 1}}).json()
        done = wait_done(c, first["id"])
        assert done["status"] == "done"
        want = c.get(f"/runs/{first['id']}/summary").json()
        queued = [
            c.post("/runs", json={"scenario": FAST, "overrides": {"sim.seed": k}}).json()["id"]
            for k in range(2, 6)
        ]
        assert "last 3 finished runs" in c.get("/runs").json()["retention"]
    # stopped with runs queued (the first of them maybe flying)
    with api(tmp_path, limits=lim) as (_srv, c):
        st = c.get(f"/runs/{first['id']}").json()
        assert st["status"] == "done" and st["timeseries_kept"] is False
        got = c.get(f"/runs/{first['id']}/summary").json()
        assert got == want
        r = c.get(f"/runs/{first['id']}/timeseries")
        assert r.status_code == 410 and "summary" in r.json()["detail"]
        ends = [wait_done(c, rid) for rid in queued]
        assert all(e["status"] == "done" for e in ends), ends
        listed = c.get("/runs", params={"limit": 1000}).json()
        ids = [x["id"] for x in listed["runs"]]
        assert ids == queued[::-1][:3]  # the last 3 finished kept; the oldest ones dropped
        assert c.get(f"/runs/{first['id']}").status_code == 404
        assert "last 3 finished" in c.get(f"/runs/{first['id']}").json()["detail"]
        assert c.get(f"/runs/{queued[-1]}/timeseries").status_code == 200


def test_a_corrupt_database_gives_503_with_the_reason(tmp_path: Path) -> None:
    """A results file that is not a database: the API starts; new runs and the campaign
    calls answer 503 naming the file and what to do, never 500."""
    db = tmp_path / "results.sqlite"
    db.write_bytes(b"this is not an SQLite database\x00" * 200)
    with api(tmp_path) as (_srv, c):
        r = c.post("/runs", json={"scenario": FAST})
        assert r.status_code == 503, r.text
        msg = r.json()["detail"]
        assert str(db) in msg and "not an SQLite database" in msg
        for path in ("/campaigns", "/campaigns/0123abcd", "/campaigns/0123abcd/trials"):
            r = c.get(path)
            assert r.status_code == 503 and str(db) in r.json()["detail"], (path, r.text)
        r = c.post("/campaigns", json={"scenario": FAST, "trials": 2})
        assert r.status_code == 503
        assert c.get("/health").json()["database"].startswith(f"results database {db}")
    assert db.read_bytes() == b"this is not an SQLite database\x00" * 200  # nothing written


# ------------------------------------------------------------------- item 13: the contract


def test_contract_quirks(tmp_path: Path) -> None:
    """422 documented as it is sent; 405 lists every method; the name's documented limit is
    the enforced one; a boolean is not a count."""
    with api(tmp_path) as (_srv, c):
        doc = c.get("/openapi.json").json()
        assert "HTTPValidationError" not in str(doc)
        n422 = 0
        for ops in doc["paths"].values():
            for op in ops.values():
                if "422" in op["responses"]:
                    n422 += 1
                    ref = op["responses"]["422"]["content"]["application/json"]["schema"]
                    assert ref == {"$ref": "#/components/schemas/BadInputBody"}
        assert n422 >= 6
        prob = doc["components"]["schemas"]["Problem"]
        assert set(prob["properties"]) == {"field", "message"}
        r = c.get("/runs", params={"limit": 0})
        assert r.status_code == 422 and set(r.json()["detail"][0]) == {"field", "message"}

        for method, path, allowed in (
            ("PATCH", "/runs", {"GET", "POST"}),
            ("DELETE", "/campaigns", {"GET", "POST"}),
            ("POST", "/health", {"GET"}),
        ):
            r = c.request(method, path)
            assert r.status_code == 405
            assert {m.strip() for m in r.headers["allow"].split(",")} == allowed, r.headers

        param = doc["paths"]["/scenarios/{name}"]["get"]["parameters"][0]["schema"]
        assert "{0,59}" in param["pattern"] and "maxLength" not in param
        assert c.get("/scenarios/" + "a" * 60).status_code == 404
        assert c.get("/scenarios/" + "a" * 60 + ".toml").status_code == 404
        assert c.get("/scenarios/" + "a" * 61).status_code == 422

        for bad in (True, False, "3", 2.0):
            r = c.post("/campaigns", json={"scenario": FAST, "trials": bad})
            assert r.status_code == 422, (bad, r.text)
            assert r.json()["detail"][0]["field"] == "trials"
        r = c.post("/campaigns", json={"scenario": FAST, "trials": 1, "seed": True})
        assert r.status_code == 422 and r.json()["detail"][0]["field"] == "seed"


def test_set_with_a_hundred_thousand_digits_names_the_field() -> None:
    """`--set mass.gross_kg=<100,000 digits>`: exit 2, the field named, no Python message."""
    p = subprocess.run(
        [sys.executable, "-m", "app", "run", "--set", "mass.gross_kg=" + "9" * 100_000],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2, p.stderr[-500:]
    assert "mass.gross_kg" in p.stderr and "4300 digits" in p.stderr
    assert "sys.set_int_max_str_digits" not in p.stderr


@pytest.mark.parametrize("text", ["1" * 5000, "-" + "7" * 5000])
def test_long_numbers_through_apply_overrides(text: str) -> None:
    """The dotted override reader names the key of a number too long to convert."""
    with pytest.raises(ScenarioError) as err:
        apply_overrides({}, [f"mass.gross_kg={text}"])
    assert err.value.problems[0].startswith("mass.gross_kg: ")
