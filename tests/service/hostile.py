#!/usr/bin/python3
"""Hostile clients against a live `pitwall serve`.

Starts the real server binary on a free loopback port with a fresh temporary database, two
workers, a bearer token and synthetic lap-time maps (as tests/openapi/conformance.py does, whose
HTTP and process functions this imports), then:

A. Reproducers, one named case each: deeply nested bodies on the compute routes, a track whose
   segments nest 30 000 deep (the data folder must not grow), 880 byte ranges, `Range` on API
   and error answers, numbers beyond double, a batch item whose kind is not a string, names
   over 255 bytes, refused requests whose body holds a second request (one answer, then the
   connection closes), lists of 9 999 wrong items and 100 000 pit stops (a small answer), 416
   answers, 7 MB track names, a wrong method (405 + Allow), OPTIONS, a foreign Host header.
B. Generated mutations of every request example of openapi.yaml (each member deleted or
   replaced by null, true, -1, 0, 1e308, a 300-character string, [], {}, a 100-deep array; an
   unknown member; the whole body replaced by [], "x", 1, truncated JSON; a wrong content
   type), sent one after the other on one keep-alive connection, in the same order in three
   passes. Jobs they start are cancelled at once (and any left at the end of a pass), so the
   workers stay free. The server's RSS is read after each pass.
C. A slow-client flood: 200 connections from 127.0.0.10-19, each sending one header line every
   1-2 s and never finishing, while a new client probes /healthz.

Fails (exit 1, the failing checks listed with a reproducer) unless: no answer has a status of
500 or more; the server is alive at the end and /healthz answers; every request is answered in
full within 5 s (the flood's requests are incomplete on purpose); every 4xx answer is
application/problem+json without a file path of the server or C++ exception text; /healthz
answers within 1 s during the flood; the RSS after the third pass is within 25 % of the first
pass's. The figures are printed as `hostile: ...` lines.

Usage:
  hostile.py --pitwall build/release/cli/pitwall --spec openapi.yaml \
      --synthetic-map build/release/tests/openapi_synthetic_map [--keep] [-v]
Needs Debian's python3-yaml (and python3-jsonschema, which conformance.py imports).
"""

import argparse
import copy
import http.client
import json
import os
import random
import re
import selectors
import shutil
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import zlib
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "openapi"))
import conformance as oc  # noqa: E402  (the path above first)

PROBLEM = oc.PROBLEM
TOKEN = "hostile-token"  # the server runs with auth on, so that 401 is among the refusals
ANSWER_S = 5.0           # a complete answer within this, else the request hung
HEALTH_UNDER_FLOOD_S = 1.0
RSS_GROWTH = 0.25
PASSES = 3
MAX_PER_PASS = 2000      # mutations per pass: three passes must fit CI's time budget
FLOOD_CONNECTIONS = 200
FLOOD_ADDRESSES = [f"127.0.0.{i}" for i in range(10, 20)]  # 20 connections per address
FLOOD_PROBES = 10
SEED = 20240601
# The reproducers and the passes stop sending once this much of the run has gone (a server that
# lets every request time out would otherwise take 5 s a request); the flood and the shutdown
# after it take at most about 80 s more, inside ctest's 300 s.
BUDGET_S = 200.0

# Text no 4xx answer may carry besides the run's own paths: where a server keeps files, and
# what a C++ exception's what() looks like when it leaks into a detail.
LEAKS = ["/tmp/", "/work/", "/home/", "/usr/", "/var/", "/root/", "/opt/", "basic_string",
         "std::", "what():", "json.exception", "filesystem error", "terminate called",
         "nlohmann"]


def log(msg):
    print(msg, flush=True)


def clip(data, n=300):
    text = data.decode("utf-8", "replace") if isinstance(data, bytes) else str(data)
    return text if len(text) <= n else f"{text[:n]}... ({len(text)} chars)"


# ---------------------------------------------------------------------------------------------
# The suite's bookkeeping: failures grouped by check, figures, the generic answer checks.


class Suite:
    def __init__(self, args, spec, spec_bytes, tmp):
        self.args = args
        self.spec = spec
        self.spec_bytes = spec_bytes
        self.tmp = tmp
        self.state = os.path.join(tmp, "state")  # the database and its files: the data folder
        self.db = os.path.join(self.state, "pitwall.db")
        self.failures = []  # (check, detail)
        self.statuses = Counter()
        self.requests = 0
        self.max_latency = 0.0
        self.proc = None
        self.port = None
        self.env = None
        self.crashes = 0
        self.server_log = None
        self.deadline = time.monotonic() + BUDGET_S
        self.over = False
        self.leaks = LEAKS + [tmp, os.path.realpath(tmp), self.db, str(Path(args.pitwall).parent),
                              str(Path(__file__).resolve().parents[2])]

    def fail(self, check, detail):
        self.failures.append((check, detail))
        log(f"FAIL [{check}] {detail}")

    def over_budget(self, label):
        """Whether the run is past its budget (recorded once: later requests are not sent)."""
        if time.monotonic() <= self.deadline:
            return False
        if not self.over:
            self.over = True
            self.fail("budget", f"{BUDGET_S:.0f} s gone before {label}: the rest of the "
                      "reproducers and passes was not sent (see the hangs above)")
        return True

    def note(self, status, elapsed):
        self.requests += 1
        self.statuses[status] += 1
        self.max_latency = max(self.max_latency, elapsed)

    def check(self, label, status, headers, body, elapsed=None, repro=None):
        """The rules every answer keeps. Returns whether it kept them."""
        ok = True
        where = f"{label}" + (f" (reproducer: {repro})" if repro else "")
        if elapsed is not None and elapsed > ANSWER_S:
            self.fail("hang", f"{where}: answered after {elapsed:.1f} s (> {ANSWER_S:.0f} s)")
            ok = False
        if status >= 500:
            self.fail("status>=500", f"{where}: {status} {clip(body)}")
            return False
        ctype = headers.get("content-type", "").split(";")[0].strip().lower()
        text = body.decode("utf-8", "replace")
        if 400 <= status < 500:
            if ctype != PROBLEM:
                self.fail("4xx-not-problem", f"{where}: {status} {ctype or 'no content type'}: "
                          f"{clip(body, 200)}")
                return False
            try:
                doc = json.loads(text)
            except ValueError:
                self.fail("4xx-not-problem", f"{where}: {status} body is not JSON: {clip(body)}")
                return False
            if (not isinstance(doc, dict) or doc.get("status") != status
                    or not isinstance(doc.get("type"), str)
                    or not isinstance(doc.get("title"), str)):
                self.fail("4xx-not-problem", f"{where}: {status} not a problem document: "
                          f"{clip(body)}")
                ok = False
            for leak in self.leaks:
                if leak and leak in text:
                    self.fail("4xx-leak", f"{where}: {status} carries {leak!r}: {clip(body)}")
                    ok = False
                    break
        elif ctype.endswith("json") and self.tmp in text:
            self.fail("answer-leak", f"{where}: {status} carries the server's temporary folder: "
                      f"{clip(body)}")
            ok = False
        return ok

    # ---- The server process.

    def start_server(self):
        self.port = oc.free_port()
        cmd = [self.args.pitwall, "serve", "--host", "127.0.0.1", "--port", str(self.port),
               "--db", self.db, "--workers", "2", "--token", TOKEN,
               "--openapi", os.path.abspath(self.args.spec)]
        self.proc = subprocess.Popen(cmd, env=self.env, stdout=self.server_log,
                                     stderr=subprocess.STDOUT)
        client = oc.Client("127.0.0.1", self.port, token=TOKEN)
        if not oc.wait_ready(client, self.proc, 20):
            self.fail("server", f"not ready within 20 s (exit code {self.proc.poll()}): "
                      f"{' '.join(cmd)}")
            return False
        return True

    def alive(self, after):
        """Whether the server still runs; a crash is recorded and the server restarted (on the
        same database) so that the cases after it still run."""
        if self.proc.poll() is None:
            return True
        self.crashes += 1
        self.fail("crash", f"the server exited with {self.proc.returncode} during {after}")
        self.start_server()
        return False

    def rss_mb(self):
        try:
            with open(f"/proc/{self.proc.pid}/status") as f:
                for line in f:
                    if line.startswith("VmRSS:"):
                        return int(line.split()[1]) / 1024.0
        except OSError:
            pass
        return float("nan")

    def state_bytes(self):
        """Bytes of every file the server may write: its database and files, its cache and
        its TMPDIR (all in the run's folder); the log is not counted."""
        total = 0
        for root, _, files in os.walk(self.tmp):
            for name in files:
                if root == self.tmp and name == "server.log":
                    continue
                try:
                    total += os.lstat(os.path.join(root, name)).st_size
                except OSError:
                    pass
        return total

    # ---- HTTP: one request on a new connection, and raw exchanges.

    def request(self, label, method, path, body=None, headers=None, timeout=ANSWER_S,
                repro=None, token=True):
        """(status, headers, body, elapsed) after the generic checks; None if unanswered."""
        if self.over_budget(label):
            return None
        hdrs = {"Host": f"127.0.0.1:{self.port}"}
        if token and method not in ("GET", "HEAD"):
            hdrs["Authorization"] = f"Bearer {TOKEN}"
        hdrs.update(headers or {})
        hdrs = {k: v for k, v in hdrs.items() if v is not None}
        data = None
        if body is not None:
            data = body if isinstance(body, bytes) else json.dumps(body).encode()
            hdrs.setdefault("Content-Type", "application/json")
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        t0 = time.monotonic()
        try:
            conn.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
            for k, v in hdrs.items():
                conn.putheader(k, v)
            if data is not None:
                conn.putheader("Content-Length", str(len(data)))
            conn.endheaders(data)
            r = conn.getresponse()
            out = r.read()
            elapsed = time.monotonic() - t0
            rh = {k.lower(): v for k, v in r.getheaders()}
        except (OSError, http.client.HTTPException) as e:
            elapsed = time.monotonic() - t0
            kind = "hang" if isinstance(e, socket.timeout) else "no-answer"
            self.fail(kind, f"{label}: no complete answer after {elapsed:.1f} s ({e!r})"
                      + (f" (reproducer: {repro})" if repro else ""))
            return None
        finally:
            conn.close()
        self.note(r.status, elapsed)
        self.check(label, r.status, rh, out, elapsed, repro)
        return r.status, rh, out, elapsed

    def exchange(self, data, timeout=ANSWER_S, cap=4 << 20, source=None):
        """Sends raw bytes and reads until the server closes, `timeout` passes or `cap` bytes
        came: (bytes, closed, capped, seconds until the first answer was complete or None)."""
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.settimeout(timeout)
        chunks, got, closed, capped, answered = [], 0, False, False, None
        t0 = time.monotonic()
        try:
            if source:
                s.bind((source, 0))
            s.connect(("127.0.0.1", self.port))
            s.sendall(data)
            while time.monotonic() - t0 < timeout:
                s.settimeout(max(0.05, timeout - (time.monotonic() - t0)))
                try:
                    c = s.recv(65536)
                except socket.timeout:
                    break
                if not c:
                    closed = True
                    break
                chunks.append(c)
                got += len(c)
                if answered is None and oc.response_complete(b"".join(chunks)):
                    answered = time.monotonic() - t0
                if got > cap:
                    capped = True
                    break
        except ConnectionResetError:
            closed = True
        except OSError:
            pass
        finally:
            s.close()
        if answered is None and closed and chunks:
            answered = time.monotonic() - t0  # an answer without Content-Length ends at close
        return b"".join(chunks), closed, capped, answered

    def raw_case(self, label, data, repro=None):
        """One raw request; its first answer checked. (Response, bytes, closed, capped)."""
        if self.over_budget(label):
            return None, b"", False, False
        raw, closed, capped, answered = self.exchange(data)
        r = oc.parse_raw(raw)
        tail = f" (reproducer: {repro})" if repro else ""
        if r.status == 0:
            self.fail("no-answer", f"{label}: no HTTP answer within {ANSWER_S:.0f} s "
                      f"({len(raw)} bytes: {clip(raw, 120)}){tail}")
            return None, raw, closed, capped
        self.note(r.status, answered or ANSWER_S)
        if answered is None and not capped:
            self.fail("hang", f"{label}: the answer was not complete within {ANSWER_S:.0f} s"
                      f"{tail}")
        self.check(label, r.status, r.headers, r.body, answered, repro)
        return r, raw, closed, capped


def curl(method, path, body=None, ctype="application/json", extra=""):
    """A shell reproducer of a request (bodies cut to 200 characters)."""
    cmd = f"curl -si -X {method} localhost:$PORT{path} -H 'Authorization: Bearer $TOKEN'"
    if body is not None:
        text = body.decode("utf-8", "replace") if isinstance(body, bytes) else body
        cmd += f" -H 'Content-Type: {ctype}' --data-binary '{clip(text, 200)}'"
    return cmd + extra


# ---------------------------------------------------------------------------------------------
# A. Reproducers


def deep_objects(depth):
    return '{"track":"bahrain","x":' + '{"a":' * depth + "1" + "}" * depth + "}"


def deep_arrays(depth):
    return '{"track":"bahrain","x":' + "[" * depth + "]" * depth + "}"


def problem_of(answer):
    try:
        doc = json.loads(answer[2])
        return doc if isinstance(doc, dict) else {}
    except (ValueError, TypeError, IndexError):
        return {}


def expect(s, case, answer, statuses, what=""):
    """Whether `answer` (of Suite.request) has one of `statuses`; fails `case` otherwise."""
    if answer is None:
        return False  # already failed as a hang or no answer
    if answer[0] not in statuses:
        s.fail(case, f"status {answer[0]}, expected {sorted(statuses)}{what}: "
               f"{clip(answer[2], 200)}")
        return False
    return True


def case_deep_nesting(s):
    objects = deep_objects(70000).encode()
    arrays = deep_arrays(200000).encode()
    for route in ("/v1/plans", "/v1/laps", "/v1/maps", "/v1/sweeps", "/v1/mpc/sessions",
                  "/v1/batches"):
        for name, body, make in (
                ("70000 nested objects", objects,
                 '"{\\"x\\":" + "{\\"a\\":" * 70000 + "1" + "}" * 70001'),
                ("200000 nested arrays", arrays,
                 '"{\\"x\\":" + "[" * 200000 + "]" * 200000 + "}"')):
            case = f"deep-nesting {route} {name}"
            a = s.request(case, "POST", route, body, repro=(
                f"python3 -c 'print({make})' | curl -si -X POST localhost:$PORT{route} "
                "-H 'Content-Type: application/json' -H 'Authorization: Bearer $TOKEN' "
                "--data-binary @-"))
            if not expect(s, case, a, {400}):
                continue
            doc = problem_of(a)
            limits = " ".join(str(e.get("limit", "")) for e in doc.get("errors") or []
                              if isinstance(e, dict))
            if "depth" not in limits + str(doc.get("detail", "")):
                s.fail(case, f"the problem does not name the depth limit: {clip(a[2], 200)}")
            log(f"  {case}: {a[0]} {doc.get('type', '')} ({len(body)} bytes, "
                f"{a[3] * 1e3:.0f} ms)")
        s.alive(f"deep nesting on {route}")


def case_deep_track(s):
    case = "deep-track-segments"
    depth = 30000
    body = ('{"name":"deep-segments","segments":' + '{"name":"deep","segments":' * depth + "[]"
            + "}" * depth + "}").encode()
    before = s.state_bytes()
    a = s.request(case, "POST", "/v1/tracks", body, repro="POST /v1/tracks {name, segments: "
                  "{name, segments: {... 30000 deep}}}")
    if a is not None and not 400 <= a[0] < 500:
        s.fail(case, f"status {a[0]}, expected 4xx: {clip(a[2], 200)}")
    grown = s.state_bytes() - before
    if grown > 4 << 20:
        s.fail(case, f"the server's folders grew by {grown / 1e6:.1f} MB on a refused track")
    log(f"  {case}: {a[0] if a else '-'} ({len(body)} bytes), server folders "
        f"+{grown / 1e3:.0f} kB")
    s.alive(case)


def case_ranges(s):
    case = "range-880"
    many = "bytes=" + "0-999999," * 880
    r, raw, _, capped = s.raw_case(case, (
        f"GET /openapi.yaml HTTP/1.1\r\nHost: 127.0.0.1\r\nRange: {many}\r\n"
        "Connection: close\r\n\r\n").encode(),
        repro="curl -si localhost:$PORT/openapi.yaml -H \"Range: bytes=$(printf '0-999999,%.0s' "
              "$(seq 880))\"")
    if r is not None:
        ctype = r.content_type
        if capped or len(raw) > len(s.spec_bytes) + 65536:
            s.fail(case, f"a huge answer: {r.status}, more than {len(raw)} bytes")
        elif r.status == 206:
            if ctype.startswith("multipart/") or len(r.body) > len(s.spec_bytes):
                s.fail(case, f"206 of {len(r.body)} bytes ({ctype}): more than one range")
        elif r.status != 416:
            s.fail(case, f"status {r.status}, expected 416 or one range (206)")
        log(f"  {case}: {r.status} {ctype}, {len(raw)} bytes")

    case = "range-416"
    r, raw, _, _ = s.raw_case(case, (
        "GET /openapi.yaml HTTP/1.1\r\nHost: 127.0.0.1\r\nRange: bytes=999999999-\r\n"
        "Connection: close\r\n\r\n").encode(),
        repro="curl -si localhost:$PORT/openapi.yaml -H 'Range: bytes=999999999-'")
    if r is not None:
        if r.status != 416:
            s.fail(case, f"status {r.status}, expected 416")
        elif not r.body:
            s.fail(case, "416 without a body")
        log(f"  {case}: {r.status} {r.content_type}, {len(r.body)} bytes, Content-Range "
            f"{r.headers.get('content-range')}")

    for path, statuses in (("/v1/tracks/bahrain", {200}), ("/v1/plans/ffff", {404}),
                           ("/v1/no-such-endpoint", {404})):
        case = f"range-on-api GET {path}"
        a = s.request(case, "GET", path, headers={"Range": "bytes=0-3"},
                      repro=f"curl -si localhost:$PORT{path} -H 'Range: bytes=0-3'")
        if a is None:
            continue
        if a[0] == 206 or "content-range" in a[1]:
            s.fail(case, f"{a[0]} with Content-Range {a[1].get('content-range')}: a part of an "
                   f"API answer ({len(a[2])} bytes)")
            continue
        expect(s, case, a, statuses)
        try:
            json.loads(a[2])
        except ValueError:
            s.fail(case, f"{a[0]}: not the whole JSON answer: {clip(a[2], 100)}")
        log(f"  {case}: {a[0]}, {len(a[2])} bytes")
    s.alive("ranges")


def case_numbers_kinds_names(s):
    for route in ("/v1/plans", "/v1/sweeps", "/v1/laps", "/v1/mpc/sessions"):
        case = f"number-1e400 {route}"
        body = b'{"track": "bahrain", "laps": 1e400}'
        a = s.request(case, "POST", route, body, repro=curl("POST", route, body))
        if expect(s, case, a, {400}):
            paths = [e.get("path") for e in problem_of(a).get("errors") or []
                     if isinstance(e, dict)]
            if "/laps" not in paths:
                s.fail(case, f"the errors name {paths}, not /laps")
    for kind in ("5", "null", '["plan"]', '{"a": 1}', "true"):
        case = f"batch-kind {kind}"
        body = ('{"items": [{"kind": ' + kind + ', "request": {"track": "bahrain"}}]}').encode()
        a = s.request(case, "POST", "/v1/batches", body, repro=curl("POST", "/v1/batches", body))
        expect(s, case, a, {400})
    long_name = "a" * 300
    for route, field in (("/v1/maps", "track"), ("/v1/maps", "car"), ("/v1/maps", "grid"),
                         ("/v1/maps", "regulations"), ("/v1/plans", "track"),
                         ("/v1/plans", "car"), ("/v1/laps", "track"), ("/v1/tracks", "name")):
        case = f"name-300-bytes {route} {field}"
        body = {"track": "bahrain", field: long_name}
        if route == "/v1/tracks":
            body = {"name": long_name, "csv": oc.oval_csv()}
        a = s.request(case, "POST", route, body, repro=curl(
            "POST", route, json.dumps(body) if route != "/v1/tracks" else
            f'{{"name": "{"a" * 300}", "csv": ...}}'))
        expect(s, case, a, {400})
    s.alive("numbers, kinds and names")


def case_desync(s):
    inner = "GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"
    n = str(len(inner))
    auth = f"Authorization: Bearer {TOKEN}\r\n"
    cases = [
        ("401 no token", 401, "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\n"
         f"Content-Type: application/json\r\nContent-Length: {n}\r\n\r\n"),
        ("411 chunked", 411, "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\n" + auth +
         "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"),
        ("413 too big", 413, "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\n" + auth +
         "Content-Type: application/json\r\nContent-Length: 99999999\r\n\r\n"),
        ("415 text/plain", 415, "POST /v1/plans HTTP/1.1\r\nHost: 127.0.0.1\r\n" + auth +
         f"Connection: keep-alive\r\nContent-Type: text/plain\r\nContent-Length: {n}\r\n\r\n"),
        ("400 GET with a body", 400, "GET /v1/tracks HTTP/1.1\r\nHost: 127.0.0.1\r\n"
         f"Content-Length: {n}\r\n\r\n"),
        ("400 HEAD with a body", 400, "HEAD /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n"
         f"Content-Length: {n}\r\n\r\n"),
    ]
    for name, status, head in cases:
        case = f"desync {name}"
        data = (head + inner).encode()
        repro = "printf '" + data.decode().replace("\r\n", "\\r\\n") + "' | nc 127.0.0.1 $PORT"
        r, raw, closed, _ = s.raw_case(case, data, repro=repro)
        if r is None:
            continue
        answers = len(re.findall(rb"(?m)^HTTP/1\.[01] \d{3}", raw))
        if r.status != status:
            s.fail(case, f"status {r.status}, expected {status} (reproducer: {repro})")
        if answers != 1:
            s.fail(case, f"{answers} status lines back: the body was taken for a second request "
                   f"(reproducer: {repro})")
        if not closed:
            s.fail(case, f"the connection stayed open {ANSWER_S:.0f} s after the answer "
                   f"(reproducer: {repro})")
        log(f"  {case}: {r.status}, {answers} answer(s), "
            f"{'closed' if closed else 'left open'}")
    s.alive("desync")


def case_many_problems(s):
    """Lists at the gate's limits whose every item is wrong: the answer names a bounded number
    of problems (and how many there were), not one per item. 100 000 pit stops are above the
    items limit; 9 999 are below it and each one is out of range."""
    r = s.request("many-problems MPC session", "POST", "/v1/mpc/sessions",
                  {"track": "bahrain", "laps": 57})
    session = problem_of(r).get("id") if r is not None and r[0] in (200, 201) else None
    if not session:
        s.fail("many-problems", f"no MPC session to measure: {r and r[0]}")
    a = s.request("many-problems map", "POST", "/v1/maps", {
        "track": "bahrain", "car": "f1-2021", "regulations": "f1-2014-2021", "grid": "default",
        "variant": "nominal"})
    map_id = problem_of(a).get("id") if a is not None and a[0] in (200, 201) else None
    cases = [
        ("mpc-pit-stops 100000", f"/v1/mpc/sessions/{session}/laps", {
            "lap": 1, "fuel_mj": 83.2, "battery_mj": 3.9,
            "events": {"pit_stops": [{"in_lap": 20}] * 100000}}, "/v1/mpc/sessions/{id}/laps "
         '{"lap": 1, "fuel_mj": 83.2, "battery_mj": 3.9, "events": {"pit_stops": '
         '[{"in_lap": 20} x 100000]}}'),
        ("mpc-pit-stops 9999 out of range", f"/v1/mpc/sessions/{session}/laps", {
            "lap": 1, "fuel_mj": 83.2, "battery_mj": 3.9,
            "events": {"pit_stops": [{"in_lap": -1}] * 9999}}, "/v1/mpc/sessions/{id}/laps "
         '{"lap": 1, "fuel_mj": 83.2, "battery_mj": 3.9, "events": {"pit_stops": '
         '[{"in_lap": -1} x 9999]}}'),
        ("mpc-forced 9999 out of range", f"/v1/mpc/sessions/{session}/laps", {
            "lap": 1, "fuel_mj": 83.2, "battery_mj": 3.9,
            "events": {"forced": [{"lap": -1, "fuel_mj": -1}] * 9999}},
         '/v1/mpc/sessions/{id}/laps {"lap": 1, "fuel_mj": 83.2, "battery_mj": 3.9, '
         '"events": {"forced": [{"lap": -1, "fuel_mj": -1} x 9999]}}'),
        ("plan-pit-laps 9999 out of range", "/v1/plans",
         {"track": "bahrain", "laps": 57, "pit_laps": [-1] * 9999},
         '/v1/plans {"track": "bahrain", "laps": 57, "pit_laps": [-1 x 9999]}'),
        ("map-eval-points 9999 out of range", f"/v1/maps/{map_id}/eval",
         {"points": [{"fuel_mj": -1, "battery_mj": 0, "mass_kg": 1, "battery_init_mj": 2}] *
          9999}, '/v1/maps/{id}/eval {"points": [{"fuel_mj": -1, "battery_mj": 0, "mass_kg": '
         '1, "battery_init_mj": 2} x 9999]}'),
    ]
    for case, path, body, repro in cases:
        if "None" in path:
            continue
        a = s.request(case, "POST", path, body, repro=f"POST {repro}")
        if a is None:
            continue
        if len(a[2]) > 64 << 10:
            errors = problem_of(a).get("errors") or []
            s.fail(case, f"a {a[0]} answer of {len(a[2])} bytes with {len(errors)} errors: the "
                   f"problems are not bounded (reproducer: POST {repro})")
        log(f"  {case}: {a[0]}, {len(a[2])} bytes, "
            f"{len(problem_of(a).get('errors') or [])} errors")
    s.alive("many problems")


def case_huge_names(s):
    name = "a" * (7 << 20)
    for i in range(3):
        case = f"track-name-7MB #{i + 1}"
        a = s.request(case, "POST", "/v1/tracks", {"name": name, "csv": oc.oval_csv()},
                      repro="POST /v1/tracks {\"name\": \"a\" x 7340032, \"csv\": "
                      "<a valid line>}")
        if a is not None and not 400 <= a[0] < 500:
            s.fail(case, f"status {a[0]}, expected 4xx (refused)")
        if a is not None:
            log(f"  {case}: {a[0]} {problem_of(a).get('type', '')}")
    a = s.request("track-name-7MB list", "GET", "/v1/tracks")
    if a is not None and (len(a[2]) > 1 << 20 or "a" * 1000 in a[2].decode("utf-8", "replace")):
        s.fail("track-name-7MB", f"GET /v1/tracks is {len(a[2])} bytes after three 7 MB names")
    if a is not None:
        log(f"  track-name-7MB: GET /v1/tracks {len(a[2])} bytes")
    s.alive("7 MB names")


def case_methods_host(s):
    for method, path, template in (("DELETE", "/v1/plans", "/v1/plans"),
                                   ("PUT", "/v1/tracks/bahrain", "/v1/tracks/{id}"),
                                   ("PATCH", "/healthz", "/healthz")):
        case = f"wrong-method {method} {path}"
        a = s.request(case, method, path, repro=f"curl -si -X {method} localhost:$PORT{path}")
        if a is None:
            continue
        allowed = {m.upper() for m in oc.METHODS if m in oc.deref(s.spec, s.spec["paths"]
                                                                   [template])}
        if a[0] != 405:
            s.fail(case, f"status {a[0]} {a[1].get('content-type', '')}, expected 405 with "
                   f"Allow: {', '.join(sorted(allowed))} (reproducer: curl -si -X {method} "
                   f"localhost:$PORT{path})")
        else:
            got = {m.strip().upper() for m in a[1].get("allow", "").split(",") if m.strip()}
            if not allowed <= got:
                s.fail(case, f"405 with Allow {a[1].get('allow')!r}, expected at least "
                       f"{', '.join(sorted(allowed))}")
        log(f"  {case}: {a[0]} Allow {a[1].get('allow')!r}")
    for path in ("/v1/plans", "/v1/tracks/bahrain", "/healthz"):
        case = f"options {path}"
        a = s.request(case, "OPTIONS", path, repro=f"curl -si -X OPTIONS localhost:$PORT{path}")
        if a is None:
            continue
        # 204 or a 4xx problem (the generic check holds every 4xx to problem+json).
        if a[0] != 204 and not 400 <= a[0] < 500:
            s.fail(case, f"status {a[0]}, expected 204 or a 4xx problem")
        log(f"  {case}: {a[0]} {a[1].get('content-type', '')}")
    for path in ("/v1/tracks", "/healthz"):
        case = f"host-evil GET {path}"
        a = s.request(case, "GET", path, headers={"Host": "evil.example"},
                      repro=f"curl -si localhost:$PORT{path} -H 'Host: evil.example'")
        if a is None:
            continue
        if not 400 <= a[0] < 500:
            s.fail(case, f"status {a[0]} for Host: evil.example, expected a 4xx problem "
                   f"(reproducer: curl -si localhost:$PORT{path} -H 'Host: evil.example')")
        log(f"  {case}: {a[0]} {a[1].get('content-type', '')}")
    s.alive("methods and hosts")


CASES = [case_deep_nesting, case_deep_track, case_ranges, case_numbers_kinds_names, case_desync,
         case_many_problems, case_huge_names, case_methods_host]


# ---------------------------------------------------------------------------------------------
# B. Mutations of the spec's request examples


def request_examples(spec):
    """[(template, label, body)]: every POST operation's JSON examples, and its schema's when it
    has none of its own (cars, regulation sets), $refs resolved."""
    out = []
    for template, method, op, _ in oc.operations(spec):
        body = op.get("requestBody")
        if body is None:
            continue
        media = oc.deref(spec, body).get("content", {}).get("application/json", {})
        found = []
        if "example" in media:
            found.append(("example", media["example"]))
        for key, ex in (media.get("examples") or {}).items():
            ex = oc.deref(spec, ex)
            if "value" in ex:
                found.append((key, ex["value"]))
        if not found and "schema" in media:
            schema = oc.deref(spec, media["schema"])
            if "example" in schema:
                found.append(("schema example", schema["example"]))
            for i, value in enumerate(schema.get("examples") or []):
                found.append((f"schema example {i}", value))
        for key, value in found:
            out.append((method.upper(), template, f"{method.upper()} {template} [{key}]", value))
    return out


def member_paths(doc, prefix=()):
    """Every member and array item below `doc`, outermost first."""
    if isinstance(doc, dict):
        items = list(doc.items())
    elif isinstance(doc, list):
        items = list(enumerate(doc))
    else:
        return
    for key, value in items:
        yield prefix + (key,)
        yield from member_paths(value, prefix + (key,))


def edited(doc, path, value=None, delete=False):
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


def nested_array(depth):
    v = []
    for _ in range(depth - 1):
        v = [v]
    return v


REPLACEMENTS = [("null", None), ("true", True), ("-1", -1), ("0", 0), ("1e308", 1e308),
                ("300 chars", "x" * 300), ("[]", []), ("{}", {}), ("100-deep array",
                                                                   nested_array(100))]
WRONG_TYPES = ["text/plain", "application/x-www-form-urlencoded", "application/xml",
               "multipart/form-data; boundary=x", "application/jsonx"]


def mutations(method, template, label, body):
    """[(label, method, template, content type, bytes)], deterministic for one example: the
    random choices come from a generator seeded by the example's label."""
    rng = random.Random(SEED ^ zlib.crc32(label.encode()))
    text = json.dumps(body)
    whole = [("[]", b"[]"), ('"x"', b'"x"'), ("1", b"1"),
             ("truncated", text[:rng.randrange(1, max(2, len(text)))].encode())]
    out = [(f"{label} body={name}", method, template, "application/json", data)
           for name, data in whole]
    if isinstance(body, dict):
        out.append((f"{label} +unknown member", method, template, "application/json",
                    json.dumps(dict(body, **{f"hostile_{rng.randrange(1 << 16):04x}": 1}))
                    .encode()))
    wrong = rng.choice(WRONG_TYPES)
    out.append((f"{label} Content-Type {wrong}", method, template, wrong, text.encode()))
    fields = []
    for path in member_paths(body):
        pointer = "/" + "/".join(str(p) for p in path)
        fields.append((f"{label} {pointer} deleted", method, template, "application/json",
                       json.dumps(edited(body, path, delete=True)).encode()))
        for name, value in REPLACEMENTS:
            fields.append((f"{label} {pointer}={name}", method, template, "application/json",
                           json.dumps(edited(body, path, value)).encode()))
    return out, fields


def mutation_plan(spec, limit):
    """The fixed list one pass sends. Every whole-body mutation is kept; member mutations are
    cut to `limit` in all by a seeded sample spread evenly over the examples, so that the car
    documents' many members do not crowd out the small requests."""
    whole, members = [], []
    for method, template, label, body in request_examples(spec):
        w, f = mutations(method, template, label, body)
        whole += w
        members.append(f)
    room = max(0, limit - len(whole))
    kept = []
    # Equal shares, the unused share of a small example going to the larger ones.
    left = sorted(members, key=len)
    while left:
        share = room // len(left)
        f = left.pop(0)
        if len(f) <= share:
            chosen = f
        else:
            rng = random.Random(SEED ^ zlib.crc32(f[0][0].encode()))
            idx = sorted(rng.sample(range(len(f)), share))
            chosen = [f[i] for i in idx]
        kept += chosen
        room -= len(chosen)
    plan = whole + kept
    # A stable order that interleaves the operations (as a client's traffic would) instead of
    # one endpoint's solves all at once.
    plan.sort(key=lambda m: zlib.crc32(m[0].encode()))
    total = len(whole) + sum(len(f) for f in members)
    return plan, total


class KeepAlive:
    """One HTTP/1.1 connection reused request after request (reopened when the server ends it,
    as after a refused body)."""

    def __init__(self, port):
        self.port = port
        self.conn = None

    def send(self, method, path, ctype, data):
        if self.conn is None:
            self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=ANSWER_S)
        hdrs = {"Authorization": f"Bearer {TOKEN}"}
        if data is not None:
            hdrs["Content-Type"] = ctype
        t0 = time.monotonic()
        try:
            self.conn.request(method, path, body=data, headers=hdrs)
            r = self.conn.getresponse()
            body = r.read()
        except (OSError, http.client.HTTPException):
            self.close()
            raise
        if r.will_close:
            self.close()
        return r.status, {k.lower(): v for k, v in r.getheaders()}, body, time.monotonic() - t0

    def close(self):
        if self.conn is not None:
            self.conn.close()
            self.conn = None


def job_of(body):
    try:
        doc = json.loads(body)
    except ValueError:
        return None
    job = doc.get("job") if isinstance(doc, dict) else None
    return job.get("id") if isinstance(job, dict) else None


def run_pass(s, number, plan, map_id):
    """One pass of `plan`: (status counts, max latency, its request, jobs cancelled)."""
    statuses = Counter()
    max_s, slowest = 0.0, ""
    cancelled = 0
    ka = KeepAlive(s.port)

    def send(label, method, path, ctype, data, repro):
        nonlocal max_s, slowest
        try:
            status, headers, body, elapsed = ka.send(method, path, ctype, data)
        except (OSError, http.client.HTTPException) as e:
            kind = "hang" if isinstance(e, socket.timeout) else "no-answer"
            s.fail(kind, f"pass {number}: {label}: no complete answer ({e!r}) (reproducer: "
                   f"{repro})")
            statuses["none"] += 1
            return None
        s.note(status, elapsed)
        statuses[status] += 1
        if elapsed > max_s:
            max_s, slowest = elapsed, label
        if s.args.verbose:
            log(f"  pass {number}: {label} -> {status} ({elapsed * 1e3:.0f} ms)")
        s.check(f"pass {number}: {label}", status, headers, body, elapsed, repro)
        return status, headers, body

    # Stateful: each pass measures laps in an MPC session of its own, made by the same request.
    r = send("MPC session", "POST", "/v1/mpc/sessions", "application/json",
             b'{"track": "bahrain", "laps": 57, "fuel_kg": 110}', "")
    session = problem_of(r).get("id") if r is not None and r[0] in (200, 201) else None
    ids = {"/v1/maps/{id}/eval": map_id, "/v1/mpc/sessions/{id}/laps": session}
    for label, method, template, ctype, data in plan:
        if s.over_budget(f"pass {number}: {label}"):
            break
        path = template
        if "{" in template:
            if not ids.get(template):
                continue
            path = template.replace("{id}", ids[template])
        repro = curl(method, path, data, ctype)
        r = send(label, method, path, ctype, data, repro)
        if r is not None and r[0] == 202:
            job = job_of(r[2])
            if job:
                # A job takes a worker until it ends: cancelled at once, the next requests of
                # the pass find the workers free (a map build would hold one for hours).
                send(f"cancel {job}", "POST", f"/v1/jobs/{job}/cancel", None, None, "")
                cancelled += 1
        if s.proc.poll() is not None:
            ka.close()
            s.alive(f"pass {number} at {label} (reproducer: {repro})")
            ka = KeepAlive(s.port)
    cancelled += cancel_jobs(s, ka, send)
    ka.close()
    return statuses, max_s, slowest, cancelled


def cancel_jobs(s, ka, send):
    """Cancels every job still queued or running and waits (10 s at most) until none runs."""
    n = 0
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        live = []
        for state in ("queued", "running"):
            r = send(f"jobs {state}", "GET", f"/v1/jobs?state={state}&limit=100", None, None, "")
            if r is not None and r[0] == 200:
                live += [j.get("id") for j in (json.loads(r[2]).get("items") or [])]
        if not live:
            return n
        for job in live:
            send(f"cancel {job}", "POST", f"/v1/jobs/{job}/cancel", None, None, "")
            n += 1
        time.sleep(0.2)
    s.fail("jobs", "jobs still queued or running 10 s after they were cancelled")
    return n


def mutation_passes(s, figures):
    plan, total = mutation_plan(s.spec, s.args.max_per_pass)
    log(f"hostile: mutations: {len(plan)} per pass (of {total} generated from "
        f"{len(request_examples(s.spec))} request examples), {s.args.passes} passes")
    a = s.request("map for eval", "POST", "/v1/maps", {
        "track": "bahrain", "car": "f1-2021", "regulations": "f1-2014-2021", "grid": "default",
        "variant": "nominal"})
    map_id = problem_of(a).get("id") if a is not None and a[0] in (200, 201) else None
    if not map_id:
        s.fail("setup", "POST /v1/maps of the synthetic nominal map gave no id: the map "
               "evaluations are not mutated")
    for n in range(1, s.args.passes + 1):
        t0 = time.monotonic()
        statuses, max_s, slowest, cancelled = run_pass(s, n, plan, map_id)
        time.sleep(0.5)  # let the last answers' buffers go before the RSS is read
        rss = s.rss_mb()
        figures.append({"pass": n, "requests": sum(statuses.values()), "statuses": statuses,
                        "max_ms": max_s * 1e3, "rss_mb": rss, "seconds": time.monotonic() - t0,
                        "cancelled": cancelled})
        log(f"hostile: pass {n}: {sum(statuses.values())} requests in "
            f"{time.monotonic() - t0:.1f} s, max latency {max_s * 1e3:.0f} ms ({slowest}), "
            f"RSS {rss:.1f} MB, "
            f"{cancelled} jobs cancelled, statuses "
            + " ".join(f"{k}:{v}" for k, v in sorted(statuses.items(), key=str)))
    if len(figures) >= 3 and figures[0]["rss_mb"] > 0 and not s.over and not s.crashes:
        first, last = figures[0]["rss_mb"], figures[-1]["rss_mb"]
        if abs(last - first) > RSS_GROWTH * first:
            s.fail("rss", f"RSS {first:.1f} MB after pass 1, {last:.1f} MB after pass "
                   f"{figures[-1]['pass']} ({(last / first - 1) * 100:+.0f} %, limit "
                   f"{RSS_GROWTH * 100:.0f} %)")


# ---------------------------------------------------------------------------------------------
# C. The slow-client flood


class Flood:
    """Connections that send one header line every 1-2 s and never end their request. One
    thread drives them all without blocking (connects included, so that a server that stops
    accepting cannot stretch the suite's time); a connection the server closes is opened again,
    so that the pressure stays at `count` for as long as the flood runs."""

    CONNECT_S = 3.0

    def __init__(self, s, count, addresses):
        self.s = s
        self.count = count
        self.addresses = addresses
        self.rng = random.Random(SEED)
        self.sel = selectors.DefaultSelector()
        self.conns = {}  # socket -> {"state", "next", "lines", "data", "source", "deadline"}
        self.stop_event = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.opened = 0
        self.reopened = 0
        self.refused = 0
        self.pending = []  # (when, source): connects to try again after a refusal
        self.lines = 0
        self.answers = Counter()
        self.answer_bodies = []

    def refuse(self, source):
        """A connect that failed or was not accepted in time: tried again a second later, as an
        attacker would, so that a full accept queue does not end the flood."""
        self.refused += 1
        if not self.stop_event.is_set():
            self.pending.append((time.monotonic() + 1.0, source))

    def connect(self, source):
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setblocking(False)
        try:
            sock.bind((source, 0))
            sock.connect_ex(("127.0.0.1", self.s.port))
        except OSError:
            sock.close()
            self.refuse(source)
            return
        self.conns[sock] = {"state": "connecting", "next": 0.0, "lines": 0, "data": b"",
                            "source": source, "deadline": time.monotonic() + self.CONNECT_S}
        self.sel.register(sock, selectors.EVENT_WRITE)

    def connected(self, sock, info):
        if sock.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR) != 0:
            self.drop(sock, reconnect=False)
            self.refuse(info["source"])
            return
        try:
            sock.send(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n")
        except OSError:
            self.drop(sock)
            return
        info["state"] = "open"
        info["next"] = time.monotonic() + self.rng.uniform(1, 2)
        self.sel.modify(sock, selectors.EVENT_READ)
        self.opened += 1

    def start(self):
        for i in range(self.count):
            self.connect(self.addresses[i % len(self.addresses)])
        self.thread.start()

    def open_count(self):
        return sum(1 for info in list(self.conns.values()) if info["state"] == "open")

    def drop(self, sock, reconnect=True):
        info = self.conns.pop(sock)
        try:
            self.sel.unregister(sock)
        except (KeyError, ValueError):
            pass
        sock.close()
        if info["data"]:
            r = oc.parse_raw(info["data"])
            self.answers[r.status] += 1
            self.answer_bodies.append((r.status, r.headers, r.body))
        if reconnect and not self.stop_event.is_set():
            self.reopened += 1
            self.connect(info["source"])

    def run(self):
        while not self.stop_event.is_set():
            for key, _ in self.sel.select(timeout=0.05):
                sock = key.fileobj
                info = self.conns.get(sock)
                if info is None:
                    continue
                if info["state"] == "connecting":
                    self.connected(sock, info)
                    continue
                try:
                    c = sock.recv(65536)
                except (BlockingIOError, InterruptedError):
                    continue
                except OSError:
                    c = b""
                if c:
                    info["data"] += c
                else:
                    self.drop(sock)
            now = time.monotonic()
            due = [p for p in self.pending if p[0] <= now]
            self.pending = [p for p in self.pending if p[0] > now]
            for _, source in due:
                self.connect(source)
            for sock, info in list(self.conns.items()):
                if info["state"] == "connecting":
                    if now > info["deadline"]:
                        self.drop(sock, reconnect=False)
                        self.refuse(info["source"])
                    continue
                if info["next"] > now:
                    continue
                info["lines"] += 1
                try:
                    sock.send(f"X-Slow-{info['lines']}: {info['lines']}\r\n".encode())
                    self.lines += 1
                except (BlockingIOError, InterruptedError):
                    pass
                except OSError:
                    self.drop(sock)
                    continue
                info["next"] = now + self.rng.uniform(1, 2)

    def stop(self):
        self.stop_event.set()
        self.thread.join(timeout=5)
        for sock in list(self.conns):
            self.drop(sock, reconnect=False)
        self.sel.close()


def probe_health(s):
    """Seconds until a new client has GET /healthz answered in full (None: no answer in 5 s)."""
    raw, _, _, answered = s.exchange(b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                     b"Connection: close\r\n\r\n")
    r = oc.parse_raw(raw)
    if r.status == 0 or answered is None:
        return None, r
    return answered, r


def slow_flood(s, figures):
    flood = Flood(s, FLOOD_CONNECTIONS, FLOOD_ADDRESSES)
    t0 = time.monotonic()
    flood.start()
    latencies, unanswered = [], 0
    try:
        time.sleep(2.0)  # every connection has sent a line or two: the flood is established
        log(f"hostile: flood: {flood.open_count()} of {FLOOD_CONNECTIONS} connections open "
            f"from {len(FLOOD_ADDRESSES)} addresses after {time.monotonic() - t0:.1f} s")
        for i in range(FLOOD_PROBES):
            t = time.monotonic()
            elapsed, r = probe_health(s)
            if elapsed is None:
                unanswered += 1
                s.fail("flood-health", f"probe {i + 1}: /healthz unanswered within "
                       f"{ANSWER_S:.0f} s during the slow-client flood (reproducer: 200 "
                       "connections sending 'GET /healthz HTTP/1.1' and one header line every "
                       "1-2 s, never the blank line)")
            else:
                s.note(r.status, elapsed)
                s.check(f"flood probe {i + 1}", r.status, r.headers, r.body, elapsed)
                latencies.append(elapsed)
                if elapsed > HEALTH_UNDER_FLOOD_S or r.status != 200:
                    s.fail("flood-health", f"probe {i + 1}: /healthz {r.status} after "
                           f"{elapsed * 1e3:.0f} ms during the slow-client flood (limit "
                           f"{HEALTH_UNDER_FLOOD_S * 1e3:.0f} ms)")
            time.sleep(max(0.0, 1.0 - (time.monotonic() - t)))
    finally:
        open_at_end = flood.open_count()
        flood.stop()
    for status, headers, body in flood.answer_bodies:
        s.note(status, 0.0)
        s.check("an answer to a slow client", status, headers, body)
    figures.update({"connections": FLOOD_CONNECTIONS, "addresses": len(FLOOD_ADDRESSES),
                    "open_at_end": open_at_end, "reopened": flood.reopened,
                    "refused": flood.refused, "lines": flood.lines,
                    "answers": dict(flood.answers), "probes": FLOOD_PROBES,
                    "unanswered": unanswered, "seconds": time.monotonic() - t0,
                    "max_ms": max(latencies) * 1e3 if latencies else float("nan"),
                    "median_ms": statistics.median(latencies) * 1e3 if latencies
                    else float("nan")})
    s.alive("the slow-client flood")


# ---------------------------------------------------------------------------------------------


def summary(s, passes, flood, elapsed):
    log("")
    log("hostile: ---- summary ----")
    log(f"hostile: requests {s.requests} in {elapsed:.1f} s, max latency "
        f"{s.max_latency * 1e3:.0f} ms, statuses "
        + " ".join(f"{k}:{v}" for k, v in sorted(s.statuses.items(), key=str)))
    log("hostile: pass | requests |  2xx |  4xx | 5xx | none | max ms | RSS MB | seconds")
    for p in passes:
        st = p["statuses"]
        by = lambda lo, hi: sum(v for k, v in st.items() if isinstance(k, int) and lo <= k < hi)
        log(f"hostile: {p['pass']:>4} | {p['requests']:>8} | {by(200, 300):>4} | "
            f"{by(400, 500):>4} | {by(500, 600):>3} | {st.get('none', 0):>4} | "
            f"{p['max_ms']:>6.0f} | {p['rss_mb']:>6.1f} | {p['seconds']:>7.1f}")
    if len(passes) >= 2 and passes[0]["rss_mb"] > 0:
        log(f"hostile: RSS pass 1 -> {passes[-1]['pass']}: {passes[0]['rss_mb']:.1f} -> "
            f"{passes[-1]['rss_mb']:.1f} MB "
            f"({(passes[-1]['rss_mb'] / passes[0]['rss_mb'] - 1) * 100:+.1f} %)")
    if flood:
        log(f"hostile: flood: {flood['connections']} slow connections from {flood['addresses']} "
            f"addresses ({flood['open_at_end']} open at the end, {flood['reopened']} reopened "
            f"after the server closed them, {flood['refused']} refused, answers "
            f"{flood['answers'] or 'none'}), /healthz under flood: max "
            f"{flood['max_ms']:.0f} ms, median {flood['median_ms']:.0f} ms, "
            f"{flood['unanswered']} of {flood['probes']} unanswered")
    log(f"hostile: server crashes {s.crashes}")
    if s.failures:
        groups = {}
        for check, detail in s.failures:
            groups.setdefault(check, []).append(detail)
        log(f"hostile: FAILED {len(s.failures)} checks:")
        for check, details in groups.items():
            log(f"hostile:   [{check}] x{len(details)}")
            for d in details[:5]:
                log(f"hostile:       {d}")
            if len(details) > 5:
                log(f"hostile:       ... and {len(details) - 5} more")
    else:
        log("hostile: all checks passed")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pitwall", required=True, help="the pitwall binary")
    ap.add_argument("--spec", required=True, help="openapi.yaml")
    ap.add_argument("--synthetic-map", required=True, help="the openapi_synthetic_map tool")
    ap.add_argument("--passes", type=int, default=PASSES)
    ap.add_argument("--max-per-pass", type=int, default=MAX_PER_PASS)
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args()
    started = time.monotonic()
    spec_bytes, spec = oc.load_spec(args.spec)

    tmp = tempfile.mkdtemp(prefix="pitwall-hostile-")
    s = Suite(args, spec, spec_bytes, tmp)
    os.makedirs(s.state)
    # As in the conformance test: the server sees only the synthetic maps (same ids as the
    # shipped ones, which it would otherwise find first in data/maps).
    os.makedirs(os.path.join(tmp, "tmpdir"))
    try:
        s.env, _ = oc.synthetic_maps_env(tmp, args.synthetic_map,
                                         TMPDIR=os.path.join(tmp, "tmpdir"))
    except RuntimeError as e:
        log(f"FAIL {e}")
        return 1
    s.server_log = open(os.path.join(tmp, "server.log"), "wb")
    passes, flood = [], {}
    try:
        if s.start_server():
            log(f"hostile: server pid {s.proc.pid} on port {s.port}, ready in "
                f"{time.monotonic() - started:.1f} s; reproducers below run against "
                f"`pitwall serve --port $PORT --token $TOKEN` with TOKEN={TOKEN}")
            t = time.monotonic()
            for case in CASES:
                log(f"case {case.__name__[5:]}")
                try:
                    case(s)
                except Exception as e:  # a bug of the suite must fail it, not pass silently
                    s.fail("suite", f"{case.__name__}: {e!r}")
            log(f"hostile: reproducers: {time.monotonic() - t:.1f} s")
            mutation_passes(s, passes)
            slow_flood(s, flood)
            if s.proc.poll() is not None:
                s.fail("crash", f"the server is not running at the end ({s.proc.returncode})")
            else:
                a = s.request("final /healthz", "GET", "/healthz", timeout=ANSWER_S)
                if a is None or a[0] != 200:
                    s.fail("crash", f"/healthz does not answer 200 at the end: {a and a[0]}")
    finally:
        if s.proc is not None and s.proc.poll() is None:
            s.proc.terminate()
            try:
                s.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                s.fail("shutdown", "the server did not stop within 15 s of SIGTERM")
                s.proc.kill()
                s.proc.wait()
        s.server_log.close()
    summary(s, passes, flood, time.monotonic() - started)
    if s.failures or args.keep:
        log(f"hostile: server log and database kept in {tmp}")
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if s.failures else 0


if __name__ == "__main__":
    sys.exit(main())
