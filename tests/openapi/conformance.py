#!/usr/bin/python3
"""Validates a live `pitwall serve` against openapi.yaml.

Two steps, both failing the test on any problem:

1. Lint the spec: it parses, it is OpenAPI 3.1, every $ref resolves, every operation has a
   unique operationId and an application/problem+json response, every path parameter is
   declared, every schema is a valid JSON Schema (Draft 2020-12) and every example validates
   against its schema.
2. Conformance: start the real server binary on a free loopback port with a fresh database,
   wait for /readyz, call every endpoint (happy paths with coarse, fast inputs; error cases:
   malformed JSON, unknown ids, wrong media type, oversized / chunked / length-less bodies,
   fields out of range, an infeasible fuel load) and check that each response's status is
   documented for that operation and that its body validates against the schema documented for
   that status and content type (a schema validator, not hand-written field checks); server-
   sent events are validated event by event (x-event-data). Every operation of the spec must
   have been called, or be listed in SKIPPED with the reason. Also checked: a body the spec's
   request schema refuses is never accepted; the server runs with a bearer token (writes
   without it are 401, reads open); GET /openapi.yaml is this file byte for byte; a second
   server with one worker and a queue of one answers concurrent solves beyond that with 503
   overloaded and Retry-After; after SIGTERM no solver process the servers started outlives them
   (a cancelled job must stop its solvers).

Plans, sweeps and MPC sessions need lap-time maps; building a real one takes hours, so the test
writes synthetic maps (the openapi_synthetic_map tool, as the race use-case tests in tests/api do) into the
server's cache directory, where the race use cases find them by their inputs. They have the
inputs, hence the ids, of the maps shipped in data/maps, which the server searches first: the
servers run with PITWALL_DATA_DIR set to a copy of data/ without maps/ (symlinks, in the
temporary folder), and the nominal map the server downloads must be the synthetic one.

Usage:
  conformance.py --pitwall build/x/cli/pitwall --spec openapi.yaml \
      [--synthetic-map build/x/tests/openapi_synthetic_map] [--lint-only] [--keep] [-v]
Needs Debian's python3-yaml and python3-jsonschema (>= 4, Draft 2020-12).
"""

import argparse
import http.client
import json
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml
from jsonschema import Draft202012Validator, RefResolver
from jsonschema.exceptions import RefResolutionError, SchemaError

METHODS = ("get", "put", "post", "delete", "patch", "head", "options")
PROBLEM = "application/problem+json"
TOKEN = "conformance-token"  # the server runs with auth on; every write of the test sends it

# Operations the test does not call, each with the reason. Everything else must be exercised.
SKIPPED = {}


def log(msg):
    print(msg, flush=True)


# ---------------------------------------------------------------------------------------------
# Spec loading and lint


class SpecLoader(yaml.SafeLoader):
    """SafeLoader without the timestamp resolver: dates in examples stay strings, as in JSON."""


SpecLoader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:timestamp"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}


def load_spec(path):
    with open(path, "rb") as f:
        raw = f.read()
    return raw, yaml.load(raw, Loader=SpecLoader)


def pointer_get(doc, ref):
    if not ref.startswith("#"):
        raise KeyError(f"external $ref {ref!r} (only local references are allowed)")
    node = doc
    for part in ref[1:].split("/")[1:]:
        part = part.replace("~1", "/").replace("~0", "~")
        if isinstance(node, list):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            raise KeyError(f"$ref {ref!r} does not resolve (no {part!r})")
    return node


def deref(spec, node):
    seen = 0
    while isinstance(node, dict) and "$ref" in node:
        node = pointer_get(spec, node["$ref"])
        seen += 1
        if seen > 20:
            raise KeyError("$ref cycle")
    return node


def walk(node, path=""):
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from walk(v, f"{path}/{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from walk(v, f"{path}/{i}")


def operations(spec):
    for template, item in spec.get("paths", {}).items():
        item = deref(spec, item)
        for method in METHODS:
            if method in item:
                yield template, method, item[method], item


def validator_for(spec, schema):
    resolver = RefResolver(base_uri="", referrer=spec)
    return Draft202012Validator(schema, resolver=resolver)


def undeclared(spec, schema, value, at=""):
    """The JSON pointers of the properties in `value` that no schema applying to it declares.

    JSON Schema lets an object carry properties its schema does not name (unless the schema says
    additionalProperties: false), so an example can drift from its schema and still validate:
    a field renamed in the server's answers, or documented only in the example, passes, and
    clients generated from the spec never see the field. As Redocly's example rules do, an
    example property counts only when a schema that applies to it (the schema itself, its
    allOf, and those of its oneOf/anyOf branches that the value matches) names it in
    `properties`. Objects whose schemas name no properties (free-form) or allow more
    (additionalProperties, patternProperties, unevaluatedProperties) are not checked."""
    found = []
    applying = []

    def collect(node):
        try:
            node = deref(spec, node)
        except KeyError:
            return  # a broken $ref is reported by lint()
        if not isinstance(node, dict):
            return
        applying.append(node)
        for sub in node.get("allOf", []):
            collect(sub)
        for key in ("oneOf", "anyOf"):
            for sub in node.get(key, []):
                try:
                    if validator_for(spec, deref(spec, sub)).is_valid(value):
                        collect(sub)
                except (KeyError, RefResolutionError):
                    pass

    collect(schema)
    if isinstance(value, dict):
        declared = {}
        open_ = False
        for node in applying:
            for name, sub in (node.get("properties") or {}).items():
                declared.setdefault(name, []).append(sub)
            if node.get("additionalProperties", False) is not False or "patternProperties" in node \
                    or node.get("unevaluatedProperties", False) is not False:
                open_ = True
        if declared and not open_:
            found += [f"{at}/{name}" for name in value if name not in declared]
        for name, subs in declared.items():
            if name in value:
                for sub in subs:
                    found += undeclared(spec, sub, value[name], f"{at}/{name}")
    elif isinstance(value, list):
        for node in applying:
            if isinstance(node.get("items"), dict):
                for i, item in enumerate(value):
                    found += undeclared(spec, node["items"], item, f"{at}/{i}")
    return sorted(set(found))


def lint(spec, software_version=None):
    problems = []
    version = str(spec.get("openapi", ""))
    if not version.startswith("3.1"):
        problems.append(f"openapi is {version!r}, expected 3.1.x")
    if spec.get("jsonSchemaDialect") not in (None, "https://json-schema.org/draft/2020-12/schema"):
        problems.append("jsonSchemaDialect must be Draft 2020-12 (or absent)")
    for key in ("title", "version"):
        if not spec.get("info", {}).get(key):
            problems.append(f"info.{key} is missing")
    # One version: the build's (CMake's project version, what `pitwall --version` and /healthz
    # say) is the contract's.
    info_version = str(spec.get("info", {}).get("version"))
    if software_version is not None and info_version != software_version:
        problems.append(f"info.version is {info_version!r}, the software (CMakeLists.txt "
                        f"project VERSION) is {software_version!r}")
    health = (spec.get("paths", {}).get("/healthz", {}).get("get", {}).get("responses", {})
              .get("200", {}).get("content", {}).get("application/json", {}).get("example", {}))
    if str(health.get("version")) != info_version:
        problems.append(f"GET /healthz: the example's version {health.get('version')!r} is not "
                        f"info.version {info_version!r}")

    for where, node in walk(spec):
        if isinstance(node, dict) and "$ref" in node and isinstance(node["$ref"], str):
            try:
                pointer_get(spec, node["$ref"])
            except (KeyError, ValueError, IndexError) as e:
                problems.append(f"{where}: {e}")

    for name, schema in spec.get("components", {}).get("schemas", {}).items():
        try:
            Draft202012Validator.check_schema(schema)
        except SchemaError as e:
            problems.append(f"components/schemas/{name}: not a valid JSON Schema: {e.message}")

    ids = {}
    for template, method, op, item in operations(spec):
        where = f"{method.upper()} {template}"
        op_id = op.get("operationId")
        if not op_id:
            problems.append(f"{where}: no operationId")
        elif op_id in ids:
            problems.append(f"{where}: operationId {op_id} also used by {ids[op_id]}")
        else:
            ids[op_id] = where
        responses = op.get("responses", {})
        if not responses:
            problems.append(f"{where}: no responses")
        has_problem = False
        for status, resp in responses.items():
            try:
                resp = deref(spec, resp)
            except KeyError as e:
                problems.append(f"{where} {status}: {e}")
                continue
            content = resp.get("content", {})
            if PROBLEM in content:
                has_problem = True
            if str(status).startswith("2") and str(status) != "204" and not content:
                problems.append(f"{where} {status}: a success response without content")
            if str(status)[0] in "45" and PROBLEM not in content:
                problems.append(f"{where} {status}: error response is not {PROBLEM}")
        if not has_problem:
            problems.append(f"{where}: no {PROBLEM} response")
        # The error classes every operation of its kind can meet (the API's contract, openapi.yaml).
        needed = {"400"}
        if method == "post":
            needed |= {"401", "411", "413", "415"}
        if "{" in template:
            needed.add("404")
        if template.startswith("/v1/"):
            needed.add("431")
        missing = sorted(needed - {str(k) for k in responses})
        if missing:
            problems.append(f"{where}: undocumented error statuses {', '.join(missing)}")
        params = [deref(spec, p) for p in item.get("parameters", []) + op.get("parameters", [])]
        declared = {p["name"] for p in params if p.get("in") == "path"}
        for p in params:
            if p.get("in") == "path" and p.get("required") is not True:
                problems.append(f"{where}: path parameter {p['name']} must be required")
        for name in re.findall(r"{([^}]+)}", template):
            if name not in declared:
                problems.append(f"{where}: path parameter {{{name}}} is not declared")
        body = op.get("requestBody")
        if body is not None:
            body = deref(spec, body)
            if "application/json" not in body.get("content", {}):
                problems.append(f"{where}: request body is not application/json")

    # Examples validate against their schemas (media types and schemas with `examples`).
    for where, node in walk(spec):
        if not isinstance(node, dict):
            continue
        if "schema" in node and ("example" in node or "examples" in node):
            schema = node["schema"]
            samples = []
            if "example" in node:
                samples.append(("example", node["example"]))
            for key, ex in (node.get("examples") or {}).items():
                try:
                    ex = deref(spec, ex)
                except KeyError:
                    continue  # reported above
                if "value" in ex:
                    samples.append((f"examples/{key}", ex["value"]))
            for label, value in samples:
                try:
                    for err in validator_for(spec, schema).iter_errors(value):
                        problems.append(f"{where}/{label}: {error_text(err)}")
                    for at in undeclared(spec, schema, value):
                        problems.append(f"{where}/{label}: at {at or '/'}: not in the schema")
                except RefResolutionError:
                    pass  # the broken $ref is reported above
        if where.startswith("/components/schemas/") and "example" in node and "schema" not in node:
            try:
                for err in validator_for(spec, node).iter_errors(node["example"]):
                    problems.append(f"{where}/example: {error_text(err)}")
                for at in undeclared(spec, node, node["example"]):
                    problems.append(f"{where}/example: at {at or '/'}: not in the schema")
            except RefResolutionError:
                pass
        if where.startswith("/components/schemas/") and isinstance(node.get("examples"), list):
            if "properties" in node or "type" in node or "$ref" in node or "allOf" in node:
                for i, value in enumerate(node["examples"]):
                    try:
                        for err in validator_for(spec, node).iter_errors(value):
                            problems.append(f"{where}/examples/{i}: {error_text(err)}")
                        for at in undeclared(spec, node, value):
                            problems.append(f"{where}/examples/{i}: at {at or '/'}: not in the "
                                            "schema")
                    except RefResolutionError:
                        pass
    return problems


def error_text(err):
    at = "/" + "/".join(str(p) for p in err.absolute_path)
    msg = err.message
    if len(msg) > 300:
        msg = msg[:300] + "..."
    return f"at {at}: {msg}"


# ---------------------------------------------------------------------------------------------
# HTTP


class Response:
    def __init__(self, status, headers, body):
        self.status = status
        self.headers = {k.lower(): v for k, v in headers}
        self.body = body
        self._json = None

    @property
    def content_type(self):
        return self.headers.get("content-type", "").split(";")[0].strip().lower()

    def json(self):
        if self._json is None:
            self._json = json.loads(self.body.decode("utf-8"))
        return self._json


class Client:
    def __init__(self, host, port, timeout=60.0, token=None):
        self.host = host
        self.port = port
        self.timeout = timeout
        self.token = token

    def request(self, method, path, body=None, headers=None, timeout=None):
        conn = http.client.HTTPConnection(self.host, self.port, timeout=timeout or self.timeout)
        hdrs = dict(headers or {})
        if self.token and method != "GET" and "Authorization" not in hdrs:
            hdrs["Authorization"] = f"Bearer {self.token}"
        hdrs = {k: v for k, v in hdrs.items() if v is not None}
        data = None
        if body is not None:
            data = body if isinstance(body, bytes) else json.dumps(body).encode()
            hdrs.setdefault("Content-Type", "application/json")
        try:
            conn.request(method, path, body=data, headers=hdrs)
            r = conn.getresponse()
            return Response(r.status, r.getheaders(), r.read())
        finally:
            conn.close()

    def raw(self, data, timeout=10.0):
        """Sends raw bytes (requests http.client will not produce); returns the Response."""
        with socket.create_connection((self.host, self.port), timeout=timeout) as s:
            s.sendall(data)
            chunks = []
            try:
                while True:
                    c = s.recv(65536)
                    if not c:
                        break
                    chunks.append(c)
                    if b"\r\n\r\n" in b"".join(chunks) and response_complete(b"".join(chunks)):
                        break
            except socket.timeout:
                pass
        return parse_raw(b"".join(chunks))


def response_complete(data):
    head, _, rest = data.partition(b"\r\n\r\n")
    m = re.search(rb"(?im)^content-length:\s*(\d+)", head)
    return m is not None and len(rest) >= int(m.group(1))


def parse_raw(data):
    head, _, rest = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    if not lines or not lines[0].startswith("HTTP/"):
        return Response(0, [], data)
    status = int(lines[0].split()[1])
    headers = [tuple(x.strip() for x in line.split(":", 1)) for line in lines[1:] if ":" in line]
    length = dict((k.lower(), v) for k, v in headers).get("content-length")
    body = rest[: int(length)] if length is not None else rest
    return Response(status, headers, body)


# ---------------------------------------------------------------------------------------------
# Conformance


class Checker:
    def __init__(self, spec, client, verbose):
        self.spec = spec
        self.client = client
        self.verbose = verbose
        self.failures = []
        self.exercised = set()
        self.calls = 0
        self.server_pid = None
        self.synthetic = {}  # variant -> (map id, file) of openapi_synthetic_map
        self.processes = set()
        self.templates = []
        for template, method, _, _ in operations(spec):
            rx = "^" + re.sub(r"\\{[^}]+\\}", "[^/]+", re.escape(template)) + "$"
            self.templates.append((template, method, re.compile(rx)))

    def fail(self, what):
        self.failures.append(what)
        log(f"FAIL {what}")

    def operation(self, method, template):
        item = self.spec["paths"].get(template)
        if item is None:
            return None
        return deref(self.spec, item).get(method.lower())

    def call(self, method, path, body=None, template=None, expect=None, headers=None,
             timeout=None, raw=None):
        """Calls the server and checks the response against the spec. `expect`: the statuses
        this call should get (a subset of the documented ones)."""
        path_only = path.split("?")[0]
        if template is None:
            matches = [t for t, m, rx in self.templates
                       if m == method.lower() and rx.match(path_only)]
            # The most specific template: fewest parameters.
            matches.sort(key=lambda t: t.count("{"))
            template = matches[0] if matches else None
        label = f"{method} {path}"
        t0 = time.monotonic()
        try:
            if raw is not None:
                r = self.client.raw(raw)
            else:
                r = self.client.request(method, path, body=body, headers=headers, timeout=timeout)
        except (OSError, http.client.HTTPException) as e:
            self.fail(f"{label}: no response ({e})")
            return None
        self.calls += 1
        dt = time.monotonic() - t0
        if self.server_pid is not None:
            # Every process the server started (solver workers, their own worker pools), so
            # that the end can check none outlives it (a cancelled job must stop its solvers).
            self.processes.update(descendants(self.server_pid))
        if self.verbose:
            log(f"  {label} -> {r.status} {r.content_type} ({dt * 1e3:.0f} ms)")
        if template is None:
            self.fail(f"{label}: no operation of the spec matches this path")
            return r
        self.exercised.add((method.lower(), template))
        self.check_request_body(label, method, template, body, r)
        if expect is not None and r.status not in expect:
            detail = r.body[:400].decode("utf-8", "replace")
            self.fail(f"{label}: status {r.status}, expected {sorted(expect)}: {detail}")
        self.validate(label, method, template, r)
        return r

    def check_request_body(self, label, method, template, body, r):
        """The other direction: a body the spec's request schema refuses must not be accepted
        (the spec would then state a limit the server does not keep, or be too strict)."""
        if not isinstance(body, (dict, list)) or not 200 <= r.status < 300:
            return
        op = self.operation(method, template) or {}
        media = deref(self.spec, op.get("requestBody", {})).get("content", {}).get(
            "application/json", {})
        if "schema" not in media:
            return
        errors = list(validator_for(self.spec, media["schema"]).iter_errors(body))
        if errors:
            self.fail(f"{label}: the server accepted ({r.status}) a body the spec's request "
                      f"schema refuses: {error_text(errors[0])}")

    def validate(self, label, method, template, r):
        op = self.operation(method, template)
        if op is None:
            self.fail(f"{label}: {method} {template} is not in the spec")
            return
        responses = op.get("responses", {})
        key = next((k for k in (str(r.status), f"{str(r.status)[0]}XX", "default")
                    if k in responses), None)
        if key is None:
            self.fail(f"{label}: status {r.status} is not documented for {method} {template} "
                      f"(documented: {', '.join(map(str, responses))}): "
                      f"{r.body[:200].decode('utf-8', 'replace')}")
            return
        resp = deref(self.spec, responses[key])
        content = resp.get("content", {})
        if not content:
            if r.body:
                self.fail(f"{label}: {r.status} documents no body, got {len(r.body)} bytes")
            return
        media = content.get(r.content_type)
        if media is None:
            self.fail(f"{label}: {r.status} answered {r.content_type!r}, documented: "
                      f"{', '.join(content)}")
            return
        if r.content_type.endswith("json"):
            try:
                doc = r.json()
            except (ValueError, UnicodeDecodeError) as e:
                self.fail(f"{label}: body is not JSON ({e})")
                return
            schema = media.get("schema")
            if schema is not None:
                errors = sorted(validator_for(self.spec, schema).iter_errors(doc),
                                key=lambda e: list(e.absolute_path))
                for err in errors[:5]:
                    self.fail(f"{label}: {r.status} body does not match the schema: "
                              f"{error_text(err)}")
                if len(errors) > 5:
                    self.fail(f"{label}: ... and {len(errors) - 5} more schema errors")
        elif r.content_type == "text/event-stream" and "x-event-data" in media:
            events = parse_sse(r.body.decode("utf-8", "replace"))
            if not events or events[-1][0] != "done":
                self.fail(f"{label}: the event stream does not end with a done event "
                          f"({[e[0] for e in events]})")
            for name, data in events:
                try:
                    doc = json.loads(data)
                except ValueError as e:
                    self.fail(f"{label}: event {name}: data is not JSON ({e})")
                    continue
                for err in list(validator_for(self.spec, media["x-event-data"])
                                .iter_errors(doc))[:3]:
                    self.fail(f"{label}: event {name}: data does not match the schema: "
                              f"{error_text(err)}")
        for name, header in resp.get("headers", {}).items():
            header = deref(self.spec, header)
            if header.get("required") and name.lower() not in r.headers:
                self.fail(f"{label}: {r.status} lacks the documented header {name}")


def parse_sse(text):
    """[(event name, data)] of a text/event-stream body; comments (keep-alives) skipped."""
    events = []
    for block in re.split(r"\r?\n\r?\n", text):
        name, data = "message", []
        for line in block.splitlines():
            if line.startswith(":") or not line:
                continue
            field, _, value = line.partition(":")
            value = value[1:] if value.startswith(" ") else value
            if field == "event":
                name = value
            elif field == "data":
                data.append(value)
        if data:
            events.append((name, "\n".join(data)))
    return events


def descendants(pid, depth=None):
    """(pid, start time) of every process below `pid` (from /proc), to `depth` levels."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            children.setdefault(int(fields[1]), []).append((int(entry), fields[19]))
        except (OSError, IndexError, ValueError):
            continue
    out, todo = [], [(pid, 0)]
    while todo:
        parent, level = todo.pop()
        if depth is not None and level >= depth:
            continue
        for child in children.get(parent, []):
            out.append(child)
            todo.append((child[0], level + 1))
    return out


def alive(proc):
    """Whether (pid, start time) is still the same running process (not reused, not a zombie)."""
    pid, start = proc
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return fields[19] == start and fields[0] != "Z"
    except OSError:
        return False


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_ready(client, proc, timeout_s):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        try:
            if client.request("GET", "/readyz", timeout=2).status == 200:
                return True
        except (OSError, http.client.HTTPException):
            pass
        time.sleep(0.1)
    return False


def wait_job(c, job_id, timeout_s, states=("succeeded", "failed", "cancelled")):
    """Polls GET /v1/jobs/{id} until the job is in one of `states`; returns the last job."""
    deadline = time.monotonic() + timeout_s
    job = None
    while time.monotonic() < deadline:
        r = c.call("GET", f"/v1/jobs/{job_id}", expect={200})
        if r is None or r.status != 200:
            return None
        job = r.json()
        if job.get("state") in states:
            return job
        time.sleep(0.2)
    return job


def solver_seconds(c):
    """pitwall_solver_seconds_total from /metrics (None when absent)."""
    r = c.call("GET", "/metrics", expect={200})
    if r is None or r.status != 200:
        return None
    m = re.search(r"(?m)^pitwall_solver_seconds_total\s+(\S+)$", r.body.decode("utf-8"))
    return float(m.group(1)) if m else None


def oval_csv(straight_m=400.0, radius_m=80.0, step_m=5.0):
    """A racing line (x_m,y_m) of a stadium-shaped circuit: two straights and two half circles."""
    pts = []
    n_straight = int(round(straight_m / step_m))
    n_arc = int(round(math.pi * radius_m / step_m))
    for i in range(n_straight):
        pts.append((i * straight_m / n_straight, 0.0))
    for i in range(n_arc):
        a = -math.pi / 2 + math.pi * i / n_arc
        pts.append((straight_m + radius_m * math.cos(a), radius_m + radius_m * math.sin(a)))
    for i in range(n_straight):
        pts.append((straight_m - i * straight_m / n_straight, 2 * radius_m))
    for i in range(n_arc):
        a = math.pi / 2 + math.pi * i / n_arc
        pts.append((radius_m * math.cos(a), radius_m + radius_m * math.sin(a)))
    return "# x_m,y_m\n" + "".join(f"{x:.4f},{y:.4f}\n" for x, y in pts)


def spec_version(spec_bytes):
    return str(yaml.load(spec_bytes, Loader=SpecLoader)["info"]["version"])


def exercise(c, spec_bytes, timing):
    """Calls every endpoint. `c` is the Checker."""
    # ---- Ops.
    r = c.call("GET", "/healthz", expect={200})
    if r is not None and r.status == 200 and r.json().get("version") != spec_version(spec_bytes):
        c.fail(f"GET /healthz: version {r.json().get('version')!r} is not the spec's "
               f"info.version {spec_version(spec_bytes)!r}")
    c.call("GET", "/readyz", expect={200})
    c.call("GET", "/", expect={200, 404})  # the dashboard may not be installed
    r = c.call("GET", "/openapi.yaml", expect={200})
    if r is not None and r.status == 200 and r.body != spec_bytes:
        c.fail("GET /openapi.yaml: the body differs from the spec file")

    # ---- Auth (the server runs with a bearer token): reads are open, writes need it.
    c.call("POST", "/v1/tracks", {"name": "x", "csv": oval_csv()}, expect={401},
           headers={"Authorization": None})
    c.call("POST", "/v1/tracks", {"name": "x", "csv": oval_csv()}, expect={401},
           headers={"Authorization": "Bearer wrong-token"})
    # An unknown route is not in the spec; it must still be a problem document.
    r = c.client.request("GET", "/v1/no-such-endpoint")
    if r.status != 404 or r.content_type != PROBLEM:
        c.fail(f"GET /v1/no-such-endpoint: {r.status} {r.content_type}, expected 404 {PROBLEM}")
    else:
        for err in validator_for(c.spec, {"$ref": "#/components/schemas/Problem"}).iter_errors(
                r.json()):
            c.fail(f"GET /v1/no-such-endpoint: {error_text(err)}")

    # Header limits and a body on a GET (refused before routing, still problem documents).
    many = "".join(f"X-Filler-{i}: {i}\r\n" for i in range(80)).encode()
    c.call("GET", "/v1/tracks", template="/v1/tracks", expect={431}, raw=(
        b"GET /v1/tracks HTTP/1.1\r\nHost: localhost\r\n" + many +
        b"Connection: close\r\n\r\n"))
    c.call("GET", "/v1/tracks", template="/v1/tracks", expect={400}, raw=(
        b"GET /v1/tracks HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
        b"Content-Length: 2\r\nConnection: close\r\n\r\n{}"))

    # A request header is never reflected unless plain (X-Request-Id is echoed only then).
    evil = "<script>alert(1)</script>"
    r = c.call("GET", "/healthz", expect={200}, headers={"X-Request-Id": evil})
    if r is not None and evil in r.body.decode("latin-1") + "".join(r.headers.values()):
        c.fail("GET /healthz: a request header value was reflected into the response")

    # ---- Tracks.
    r = c.call("GET", "/v1/tracks", expect={200})
    c.call("GET", "/v1/tracks/bahrain", expect={200})
    c.call("GET", "/v1/tracks/no-such-track", expect={404})
    segments = {"name": "conformance-oval", "segments": [
        {"kind": "straight", "length_m": 400.0},
        {"kind": "arc", "length_m": math.pi * 80.0, "radius_m": 80.0, "turn": "left"},
        {"kind": "straight", "length_m": 400.0},
        {"kind": "arc", "length_m": math.pi * 80.0, "radius_m": 80.0, "turn": "left"}]}
    r = c.call("POST", "/v1/tracks", {"name": "conformance-oval", "segments": segments},
               expect={201})
    oval_id = r.json().get("id") if r is not None and r.status == 201 else None
    r2 = c.call("POST", "/v1/tracks", {"name": "conformance-oval", "segments": segments},
                expect={200, 201})
    if oval_id and r2 is not None and r2.status in (200, 201) and r2.json().get("id") != oval_id:
        c.fail("POST /v1/tracks twice with the same body: a different id")
    if oval_id:
        c.call("GET", f"/v1/tracks/{oval_id}", expect={200})
    c.call("POST", "/v1/tracks", {"name": "conformance-csv", "csv": oval_csv()}, expect={201, 200})
    c.call("POST", "/v1/tracks", {"name": "bad", "csv": "# x_m,y_m\n0,0\n1,1\n"}, expect={400})
    c.call("POST", "/v1/tracks", {"name": "bad", "segments": {"name": "bad", "segments": [
        {"kind": "arc", "length_m": 10.0, "radius_m": 0.5, "turn": "left"}]}}, expect={400})

    # ---- Cars and regulation sets.
    c.call("GET", "/v1/cars", expect={200})
    r = c.call("GET", "/v1/cars/f1-2021", expect={200})
    c.call("GET", "/v1/cars/no-such-car", expect={404})
    car = None
    if r is not None and r.status == 200:
        doc = r.json()
        car = dict((doc.get("result") or {}).get("document") or {})
    if isinstance(car, dict) and "mass_car_kg" in car:
        car["name"] = "conformance-car"
        car["description"] = "f1-2021 with 5 kg of ballast"
        car["mass_car_kg"] = car["mass_car_kg"] + 5.0
        c.call("POST", "/v1/cars", car, expect={201, 200})
        bad = dict(car, c_s=2.0)
        r = c.call("POST", "/v1/cars", bad, expect={400})
        if r is not None and r.status == 400 and r.content_type == PROBLEM:
            paths = [e.get("path") for e in r.json().get("errors") or []]
            if "/c_s" not in paths:
                c.fail(f"POST /v1/cars with c_s = 2: errors name {paths}, expected /c_s")
    else:
        c.fail("GET /v1/cars/f1-2021: no car document to copy")
    c.call("GET", "/v1/regulations", expect={200})
    r = c.call("GET", "/v1/regulations/f1-2014-2021", expect={200})
    c.call("GET", "/v1/regulations/no-such-rules", expect={404})
    if r is not None and r.status == 200:
        doc = r.json()
        rules = dict((doc.get("result") or {}).get("document") or {})
        rules["name"] = "conformance-rules"
        rules["minimum_mass_kg"] = 750.0
        c.call("POST", "/v1/regulations", rules, expect={201, 200})
        c.call("POST", "/v1/regulations", dict(rules, battery_window_j=-1.0), expect={400})

    # ---- Request-level errors (on the lap endpoint: the cheapest body to build).
    c.call("POST", "/v1/laps", b'{"track": "bahrain",', expect={400})
    c.call("POST", "/v1/laps", b'{"track": "bahrain"}', headers={"Content-Type": "text/plain"},
           expect={415})
    c.call("POST", "/v1/laps", b"[1, 2]", expect={400})
    big = b'{"track": "bahrain", "pad": "' + b"x" * (9 << 20) + b'"}'
    c.call("POST", "/v1/laps", template="/v1/laps", expect={413}, raw=(
        b"POST /v1/laps HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
        b"Content-Length: " + str(len(big)).encode() + b"\r\nConnection: close\r\n\r\n"))
    c.call("POST", "/v1/laps", template="/v1/laps", expect={411}, raw=(
        b"POST /v1/laps HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
        b"Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
        b"14\r\n{\"track\": \"bahrain\"}\r\n0\r\n\r\n"))
    # Neither Content-Length nor Transfer-Encoding: no body (RFC 9112 §6.3), which is no JSON.
    c.call("POST", "/v1/laps", template="/v1/laps", expect={400}, raw=(
        b"POST /v1/laps HTTP/1.1\r\nHost: localhost\r\nContent-Type: application/json\r\n"
        b"Authorization: Bearer " + TOKEN.encode() + b"\r\nConnection: close\r\n\r\n"))
    for body, pointer in (({"track": "bahrain", "step_m": 0.1}, "/step_m"),
                          ({"track": "bahrain", "fuel_mj": -5}, "/fuel_mj"),
                          ({"track": "bahrain", "time_limit_s": 1000}, "/time_limit_s"),
                          ({"track": "bahrain", "no_such_field": 1}, "/no_such_field")):
        r = c.call("POST", "/v1/laps", body, expect={400})
        if r is not None and r.status == 400 and r.content_type == PROBLEM:
            paths = [e.get("path") for e in r.json().get("errors") or []]
            if pointer not in paths:
                c.fail(f"POST /v1/laps {body}: errors name {paths}, expected {pointer}")
    c.call("POST", "/v1/laps", {"track": "no-such-track"}, expect={400, 404})

    # ---- Lap solves (coarse: 20 m steps, a few hundred nodes).
    t0 = time.monotonic()
    lap_body = {"track": "bahrain", "step_m": 20.0, "samples": 50, "time_limit_s": 30}
    r = c.call("POST", "/v1/laps", lap_body, expect={200, 201}, timeout=60)
    timing["lap_s"] = time.monotonic() - t0
    lap_id = r.json().get("id") if r is not None and r.status in (200, 201) else None
    if lap_id:
        solver_s = solver_seconds(c)
        t0 = time.monotonic()
        r = c.call("POST", "/v1/laps", lap_body, expect={200}, timeout=60)
        timing["lap_cached_s"] = time.monotonic() - t0
        if r is not None and r.status == 200 and r.json().get("id") != lap_id:
            c.fail("POST /v1/laps twice: the second did not return the stored lap")
        if solver_seconds(c) != solver_s:
            c.fail("POST /v1/laps twice: the second ran the solver (pitwall_solver_seconds_total "
                   "grew), the cache was not used")
        c.call("GET", f"/v1/laps/{lap_id}?samples=10", expect={200})
    c.call("POST", "/v1/laps", {"track": "bahrain", "method": "qss", "step_m": 10.0},
           expect={200, 201})
    c.call("GET", "/v1/laps", expect={200})

    # ---- Maps (synthetic ones are in the cache) and a map build job that is cancelled.
    r = c.call("GET", "/v1/maps", expect={200})
    map_req = {"track": "bahrain", "car": "f1-2021", "regulations": "f1-2014-2021",
               "grid": "default", "variant": "nominal"}
    r = c.call("POST", "/v1/maps", map_req, expect={200, 201})
    map_id = None
    if r is not None and r.status in (200, 201):
        map_id = r.json().get("id")
    if map_id:
        c.call("GET", f"/v1/maps/{map_id}", expect={200})
        r = c.call("GET", f"/v1/maps/{map_id}/download", expect={200})
        # The synthetic map has the id of the shipped data/maps/bahrain-default.json: the
        # server must serve the test's map, else the plans below run on the shipped one.
        own = c.synthetic.get("nominal")
        if own and own[0] != map_id:
            c.fail(f"POST /v1/maps {map_req} answered map {map_id}, not the synthetic {own[0]}")
        elif own and r is not None and r.status == 200:
            with open(own[1], encoding="utf-8") as f:
                if r.json() != json.load(f):
                    prov = r.json().get("provenance") or {}
                    c.fail(f"GET /v1/maps/{map_id}/download is not the synthetic map the test "
                           f"wrote but one made by {prov.get('software')} {prov.get('solver')}: "
                           "the shipped data/maps are visible to the server")
        c.call("POST", f"/v1/maps/{map_id}/eval",
               {"points": [{"fuel_mj": 83.8, "battery_mj": 0.0, "mass_kg": 807.0,
                            "battery_init_mj": 2.0},
                           {"fuel_mj": 80.0, "battery_mj": -1.0, "mass_kg": 800.0,
                            "battery_init_mj": 3.0}], "derivatives": True},
               expect={200})
        c.call("POST", f"/v1/maps/{map_id}/eval", {"points": [{"fuel_mj": -1.0}]},
               expect={400})
    c.call("GET", "/v1/maps/0123456789abcdef0123456789abcdef", expect={404})
    c.call("POST", "/v1/maps", dict(map_req, variant="no-such-variant"), expect={400})
    tiny_grid = {"name": "conformance-tiny", "nominal": {
        "fuel_mj": [70, 80, 90], "battery_delta_mj": [0], "mass_kg": [780, 820]},
        "battery": {"fuel_mj": [80], "mass_kg": [800], "battery_delta_mj": [0],
                    "battery_init_mj": [1, 2]}}
    r = c.call("POST", "/v1/maps", dict(map_req, grid=tiny_grid, step_m=25.0), expect={202})
    build_job = None
    if r is not None and r.status == 202:
        build_job = (r.json().get("job") or {}).get("id")
    if build_job:
        c.call("GET", f"/v1/jobs/{build_job}", expect={200})
        # As `curl -X POST` sends it: no body, no Content-Length.
        r = c.call("POST", f"/v1/jobs/{build_job}/cancel", template="/v1/jobs/{id}/cancel",
                   expect={200, 202}, raw=(
                       f"POST /v1/jobs/{build_job}/cancel HTTP/1.1\r\nHost: localhost\r\n"
                       f"Authorization: Bearer {TOKEN}\r\nConnection: close\r\n\r\n"
                   ).encode())
        job = wait_job(c, build_job, 10)
        if job is not None and job.get("state") not in ("cancelled", "succeeded", "failed"):
            c.fail(f"map build job {build_job}: state {job.get('state')} 10 s after cancel")

    # ---- Car fits: the shared real lap, refined on the QSS lap only (a few seconds).
    telemetry = (Path(__file__).resolve().parents[2] / ".." / "shared" / "telemetry" /
                 "bahrain-2021-race-lap56.csv")
    fit_req = {"track": "bahrain", "nlp": False, "laps": [{
        "name": "lap56", "telemetry_csv": telemetry.read_text(), "mass_kg": 760,
        "battery_mj": -2, "battery_init_mj": 4}]}
    c.call("POST", "/v1/cars/fits", dict(fit_req, laps=[dict(fit_req["laps"][0], mass_kg=1)]),
           expect={400})
    r = c.call("POST", "/v1/cars/fits", fit_req, expect={202, 200})
    if r is not None and r.status == 202:
        fit_url = r.json().get("url", "")
        job = wait_job(c, (r.json().get("job") or {}).get("id"), 120)
        if job is None or job.get("state") != "succeeded":
            c.fail(f"car fit job: {job}")
        c.call("GET", fit_url, template="/v1/cars/fits/{id}", expect={200})
    c.call("GET", "/v1/cars/fits/0123456789abcdef", expect={404})

    # ---- Full-race solves (a job): one lap of the synthetic race at 20 m, against Problem 1.
    direct_body = {"track": "bahrain", "laps": 1, "direct_step_m": 20}
    c.call("POST", "/v1/races/direct", dict(direct_body, direct_step_m=0.1), expect={400})
    r = c.call("POST", "/v1/races/direct", direct_body, expect={202, 200})
    if r is not None and r.status == 202:
        direct_url = r.json().get("url", "")
        job = wait_job(c, (r.json().get("job") or {}).get("id"), 120)
        if job is None or job.get("state") != "succeeded":
            c.fail(f"full-race job: {job}")
        # Its last progress report is the end of its last mass-profile iteration.
        detail = (job or {}).get("detail") or {}
        if not (detail.get("iteration_done") is True and detail.get("iteration", 0) >= 1
                and detail.get("nlp_iterations", 0) > 0):
            c.fail(f"full-race job: its detail is not the end of a mass iteration: {detail}")
        c.call("GET", direct_url, template="/v1/races/direct/{id}", expect={200})
    c.call("GET", "/v1/races/direct/0123456789abcdef", expect={404})

    # ---- Plans, sweeps, MPC sessions (on the synthetic maps).
    plan_body = {"track": "bahrain", "laps": 57}
    r = c.call("POST", "/v1/plans", plan_body, expect={201, 200}, timeout=60)
    plan_id = r.json().get("id") if r is not None and r.status in (200, 201) else None
    if plan_id:
        r = c.call("POST", "/v1/plans", plan_body, expect={200}, timeout=60)
        if r is not None and r.status == 200 and r.json().get("id") != plan_id:
            c.fail("POST /v1/plans twice: the second did not return the stored plan")
        c.call("GET", f"/v1/plans/{plan_id}", expect={200})
    c.call("GET", "/v1/plans?limit=5&offset=0", expect={200})
    c.call("GET", "/v1/plans?limit=-3", expect={400})
    c.call("GET", "/v1/plans/ffffffffffffffffffffffffffffffff", expect={404})
    r = c.call("POST", "/v1/plans", dict(plan_body, fuel_kg=40.0), expect={422})
    c.call("POST", "/v1/plans", dict(plan_body, laps=0), expect={400})
    c.call("POST", "/v1/plans", dict(plan_body, pit_laps=[10]), expect={400, 201, 200})

    # Post-evaluation is a job of lap solves; it is started and cancelled.
    r = c.call("POST", "/v1/plans", dict(plan_body, laps=3, post_evaluate=True),
               expect={202, 200, 201})
    if r is not None and r.status == 202:
        job_id = (r.json().get("job") or {}).get("id")
        if job_id:
            # Cancel it once it is solving (its solver processes exist), so that the end can
            # check they were stopped.
            deadline = time.monotonic() + 10
            while time.monotonic() < deadline and c.server_pid is not None:
                children = {p for p, _ in descendants(c.server_pid, depth=1)}
                tree = descendants(c.server_pid)
                c.processes.update(tree)
                if len(tree) > len(children):  # a worker has started workers of its own
                    break
                time.sleep(0.1)
            c.call("GET", f"/v1/jobs/{job_id}", expect={200})
            c.call("POST", f"/v1/jobs/{job_id}/cancel", expect={200, 202, 409})
            c.call("GET", f"/v1/jobs/{job_id}/events", expect={200}, timeout=15)

    sweep_body = {"track": "bahrain", "laps": 57, "from_kg": 100.0, "to_kg": 110.0, "points": 3,
                  "refine": False}
    r = c.call("POST", "/v1/sweeps", sweep_body, expect={201, 200}, timeout=60)
    if r is not None and r.status in (200, 201):
        c.call("GET", f"/v1/sweeps/{r.json().get('id')}", expect={200})
    c.call("GET", "/v1/sweeps", expect={200})
    c.call("GET", "/v1/sweeps/ffffffffffffffffffffffffffffffff", expect={404})
    c.call("POST", "/v1/sweeps", dict(sweep_body, points=1), expect={400})

    r = c.call("POST", "/v1/mpc/sessions", {"track": "bahrain", "laps": 57}, expect={201, 200},
               timeout=60)
    session = r.json().get("id") if r is not None and r.status in (200, 201) else None
    if session:
        c.call("POST", f"/v1/mpc/sessions/{session}/laps",
               {"lap": 1, "fuel_mj": 83.0, "battery_mj": 3.9}, expect={200, 201}, timeout=60)
        c.call("POST", f"/v1/mpc/sessions/{session}/laps",
               {"lap": 2, "fuel_mj": 166.0, "battery_mj": 3.8,
                "events": {"forced": [{"lap": 3, "fuel_mj": 85.0}]}},
               expect={200, 201}, timeout=60)
        c.call("POST", f"/v1/mpc/sessions/{session}/laps", {"lap": 0, "fuel_mj": 1.0,
               "battery_mj": 1.0}, expect={400, 409})
        # A measurement is {lap, fuel_mj, battery_mj, events}: it must not redefine the race.
        c.call("POST", f"/v1/mpc/sessions/{session}/laps",
               {"lap": 3, "fuel_mj": 250.0, "battery_mj": 3.7, "laps": 10, "fuel_kg": 20.0},
               expect={400})
        c.call("GET", f"/v1/mpc/sessions/{session}", expect={200})
        c.call("GET", f"/v1/mpc/sessions/{session}/laps", expect={200})
    c.call("GET", "/v1/mpc/sessions/ffffffffffffffffffffffffffffffff", expect={404})

    # ---- Batches.
    batch_id = None
    r = c.call("POST", "/v1/batches", {"items": [
        {"kind": "plan", "request": {"track": "bahrain", "laps": 57, "fuel_kg": 105.0}},
        {"kind": "sweep", "request": dict(sweep_body, points=2)}]}, expect={202, 200, 201})
    c.call("POST", "/v1/batches", {"items": [{"kind": "lap", "request": {}}]}, expect={400})
    c.call("POST", "/v1/batches", {"items": [{"kind": "plan", "request": {}}] * 101},
           expect={400, 413})
    if r is not None and r.status in (200, 201, 202):
        doc = r.json()
        batch = batch_id = doc.get("batch_id")
        job = (doc.get("job") or {}).get("id")
        if job:
            done = wait_job(c, job, 30)
            c.call("GET", f"/v1/jobs/{job}/events", expect={200}, timeout=15)
            if done is not None and done.get("state") == "succeeded":
                c.call("POST", f"/v1/jobs/{job}/cancel", expect={409})  # it has ended
        if batch:
            c.call("GET", f"/v1/batches/{batch}", expect={200})
            c.call("GET", f"/v1/batches/{batch}/items/0", expect={200})
            c.call("GET", f"/v1/batches/{batch}/items/7", expect={404})
    c.call("GET", "/v1/batches/ffffffffffffffffffffffffffffffff", expect={404})

    # ---- Jobs.
    c.call("GET", "/v1/jobs", expect={200})
    c.call("GET", "/v1/jobs?state=cancelled&kind=map_build&limit=10", expect={200})
    c.call("GET", "/v1/jobs?state=sleeping", expect={400})
    c.call("GET", "/v1/jobs/ffffffffffffffffffffffffffffffff", expect={404})
    c.call("POST", "/v1/jobs/ffffffffffffffffffffffffffffffff/cancel", expect={404})
    c.call("GET", "/v1/jobs/ffffffffffffffffffffffffffffffff/events", expect={404})

    # ---- HTTP conventions: conditional GETs, idempotency keys, cursors, DELETE.
    if plan_id:
        r = c.call("GET", f"/v1/plans/{plan_id}", expect={200})
        etag = r.headers.get("etag") if r is not None else None
        if not etag or "immutable" not in r.headers.get("cache-control", ""):
            c.fail(f"GET /v1/plans/{{id}}: ETag {etag!r}, Cache-Control "
                   f"{r.headers.get('cache-control') if r else None!r}")
        else:
            c.call("GET", f"/v1/plans/{plan_id}", expect={304},
                   headers={"If-None-Match": f'"other", W/{etag}'})
    key = {"Idempotency-Key": "conformance-session-1"}
    first = c.call("POST", "/v1/mpc/sessions", {"track": "bahrain", "laps": 57}, expect={201},
                   headers=key, timeout=60)
    retry = c.call("POST", "/v1/mpc/sessions", {"track": "bahrain", "laps": 57}, expect={201},
                   headers=key, timeout=60)
    if first is not None and retry is not None and first.status == retry.status == 201:
        if first.json().get("id") != retry.json().get("id") or \
                retry.headers.get("idempotent-replayed") != "true":
            c.fail("POST /v1/mpc/sessions: a retry with the same Idempotency-Key made another")
    c.call("POST", "/v1/mpc/sessions", {"track": "bahrain", "laps": 56}, expect={422},
           headers=key)
    c.call("POST", "/v1/mpc/sessions", {"track": "bahrain", "laps": 57}, expect={400},
           headers={"Idempotency-Key": "not a key"})
    listed, page, pages = [], "/v1/jobs?limit=1", 0
    while page and pages < 200:
        r = c.call("GET", page, expect={200})
        if r is None or r.status != 200:
            break
        listed += [j["id"] for j in r.json().get("items", [])]
        page, pages = r.json().get("next"), pages + 1
    r = c.call("GET", "/v1/jobs?limit=1000", expect={200})
    if r is not None and r.status == 200 and listed != [j["id"] for j in r.json()["items"]]:
        c.fail("GET /v1/jobs: following next did not list every job once, in order")
    c.call("GET", "/v1/plans?limit=1&cursor=zz", expect={400})
    c.call("DELETE", f"/v1/plans/{plan_id or 'ff' * 16}", expect={401},
           headers={"Authorization": "Bearer wrong"})
    for template, object_id in (("/v1/laps/{}", lap_id), ("/v1/plans/{}", plan_id),
                                ("/v1/mpc/sessions/{}", session), ("/v1/batches/{}", batch_id),
                                ("/v1/maps/{}", None), ("/v1/sweeps/{}", None),
                                ("/v1/cars/fits/{}", None), ("/v1/races/direct/{}", None)):
        if object_id:
            c.call("DELETE", template.format(object_id), expect={204, 409})
        c.call("DELETE", template.format("ff" * 16), expect={404})

    # ---- Metrics last: the counters of everything above.
    r = c.call("GET", "/metrics", expect={200})
    if r is not None and r.status == 200:
        text = r.body.decode("utf-8", "replace")
        for name in ("pitwall_http_requests_total", "pitwall_http_request_duration_seconds",
                     "pitwall_jobs", "pitwall_solver_seconds_total", "pitwall_queue_depth"):
            if name not in text:
                c.fail(f"GET /metrics: no {name}")


def stop_server(proc, checker):
    """SIGTERM (graceful shutdown); then no process the server started may outlive it."""
    checker.processes.update(descendants(proc.pid))
    workers = sorted(checker.processes)
    proc.terminate()
    try:
        proc.wait(timeout=15)
    except subprocess.TimeoutExpired:
        checker.fail("server did not stop within 15 s of SIGTERM")
        proc.kill()
        proc.wait()
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and [p for p in workers if alive(p)]:
        time.sleep(0.2)
    left = [p for p in workers if alive(p)]
    if left:
        checker.fail(f"{len(left)} worker process(es) outlived the server (orphaned solvers, "
                     f"e.g. of a cancelled job): {[p for p, _ in left]}")
        for p, _ in left:  # started by this test: end them
            try:
                os.kill(p, signal.SIGKILL)
            except OSError:
                pass


def overload(args, spec, env, tmp):
    """A second server with one worker and a queue of one: concurrent lap solves beyond that are
    refused with 503 overloaded and Retry-After, never queued without bound."""
    import threading
    port = free_port()
    log_file = open(os.path.join(tmp, "server-overload.log"), "wb")
    proc = subprocess.Popen(
        [args.pitwall, "serve", "--host", "127.0.0.1", "--port", str(port), "--db",
         os.path.join(tmp, "overload.db"), "--workers", "1", "--queue-limit", "1", "--quiet"],
        env=env, stdout=log_file, stderr=subprocess.STDOUT)
    c = Checker(spec, Client("127.0.0.1", port), args.verbose)
    c.server_pid = proc.pid
    try:
        if not wait_ready(c.client, proc, 20):
            c.fail("overload server not ready within 20 s")
            return c
        answers = []

        def solve(i):
            r = c.call("POST", "/v1/laps", {"track": "bahrain", "step_m": 25.0, "samples": 2,
                                            "fuel_mj": 80.0 + i * 0.5},
                       expect={200, 201, 503}, timeout=90)
            answers.append(r)
        threads = [threading.Thread(target=solve, args=(i,)) for i in range(5)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        refused = [r for r in answers if r is not None and r.status == 503]
        if not refused:
            c.fail("5 concurrent lap solves on 1 worker with a queue of 1: none was refused")
        for r in refused:
            if "retry-after" not in r.headers:
                c.fail(f"a {r.status} overload answer without Retry-After")
    finally:
        stop_server(proc, c)
        log_file.close()
    return c


def data_dir_without_maps(dest):
    """The repository's data/ without maps/: `dest` gets a symlink to every other entry. The
    synthetic maps have the inputs, hence the ids, of the shipped data/maps ones, and the server
    searches data/maps first: with the shipped maps visible it would serve those instead."""
    source = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "data")
    source = os.path.realpath(source)
    os.makedirs(dest)
    for name in os.listdir(source):
        if name != "maps":
            os.symlink(os.path.join(source, name), os.path.join(dest, name))
    return dest


def synthetic_maps_env(tmp, synthetic_map_tool=None, **extra_env):
    """The environment of a `pitwall` (server, its workers or the CLI) that sees only the
    test's maps: a fresh cache `tmp/cache` (PITWALL_CACHE_DIR) into which the
    openapi_synthetic_map tool, when given, writes its maps, and a data folder `tmp/data`
    without the shipped maps (PITWALL_DATA_DIR). Returns (env, {variant: (map id, file)});
    raises RuntimeError when the tool fails. rmtree of `tmp` removes the data folder's
    symlinks, not what they point to."""
    cache = os.path.join(tmp, "cache")
    os.makedirs(os.path.join(cache, "maps"))
    env = dict(os.environ, PITWALL_CACHE_DIR=cache, OPENBLAS_NUM_THREADS="1",
               PITWALL_DATA_DIR=data_dir_without_maps(os.path.join(tmp, "data")), **extra_env)
    synthetic = {}  # variant -> (map id, file)
    if synthetic_map_tool:
        out = subprocess.run([synthetic_map_tool, os.path.join(cache, "maps")], env=env,
                             capture_output=True, text=True, timeout=60)
        if out.returncode != 0:
            raise RuntimeError(f"openapi_synthetic_map: {out.stderr.strip()}")
        for line in out.stdout.splitlines():
            variant, map_id, path = line.split(" ", 2)
            synthetic[variant] = (map_id, path)
    return env, synthetic


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pitwall", help="the pitwall binary")
    ap.add_argument("--spec", required=True, help="openapi.yaml")
    ap.add_argument("--synthetic-map", help="the openapi_synthetic_map tool")
    ap.add_argument("--lint-only", action="store_true")
    ap.add_argument("--version", help="the software's version, which info.version must equal")
    ap.add_argument("--keep", action="store_true", help="keep the temporary folder")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args()

    try:
        spec_bytes, spec = load_spec(args.spec)
    except (OSError, yaml.YAMLError) as e:
        log(f"LINT {args.spec} does not parse: {e}")
        return 1
    problems = lint(spec, args.version)
    for p in problems:
        log(f"LINT {p}")
    n_ops = sum(1 for _ in operations(spec))
    log(f"lint: {n_ops} operations, {len(spec.get('components', {}).get('schemas', {}))} "
        f"schemas, {len(problems)} problems")
    if args.lint_only or problems:
        return 1 if problems else 0
    if not args.pitwall:
        ap.error("--pitwall is required unless --lint-only")

    tmp = tempfile.mkdtemp(prefix="pitwall-openapi-")
    try:
        env, synthetic = synthetic_maps_env(tmp, args.synthetic_map)
    except RuntimeError as e:
        log(f"FAIL {e}")
        shutil.rmtree(tmp, ignore_errors=True)
        return 1
    if args.verbose:
        for variant, (map_id, path) in synthetic.items():
            log(f"{variant} {map_id} {path}")
    port = free_port()
    server_log = open(os.path.join(tmp, "server.log"), "wb")
    cmd = [args.pitwall, "serve", "--host", "127.0.0.1", "--port", str(port), "--db",
           os.path.join(tmp, "pitwall.db"), "--openapi", os.path.abspath(args.spec),
           "--token", TOKEN]
    started = time.monotonic()
    proc = subprocess.Popen(cmd, env=env, stdout=server_log, stderr=subprocess.STDOUT)
    client = Client("127.0.0.1", port, token=TOKEN)
    checker = Checker(spec, client, args.verbose)
    checker.server_pid = proc.pid
    checker.synthetic = synthetic
    timing = {}
    try:
        if not wait_ready(client, proc, 20):
            checker.fail(f"server not ready within 20 s (exit code {proc.poll()}); "
                         f"log: {os.path.join(tmp, 'server.log')}")
        else:
            timing["ready_s"] = time.monotonic() - started
            exercise(checker, spec_bytes, timing)
    finally:
        stop_server(proc, checker)
        server_log.close()
    if proc.returncode not in (0, -15):
        checker.fail(f"server exit code {proc.returncode} after SIGTERM")

    extra = overload(args, spec, env, tmp)
    checker.failures += extra.failures
    checker.calls += extra.calls
    # The time is reported, never checked (timings belong in bench/, not in tests).
    elapsed = time.monotonic() - started

    missing = []
    for template, method, _, _ in operations(spec):
        if (method, template) in checker.exercised:
            continue
        if (method, template) in SKIPPED:
            log(f"skipped {method.upper()} {template}: {SKIPPED[(method, template)]}")
            continue
        missing.append(f"{method.upper()} {template}")
    for m in missing:
        checker.fail(f"not exercised and not listed in SKIPPED: {m}")

    log(f"conformance: {checker.calls} calls, {len(checker.exercised)} of {n_ops} operations, "
        f"{elapsed:.1f} s ({', '.join(f'{k} {v:.2f}' for k, v in timing.items())}), "
        f"{len(checker.failures)} failures")
    if checker.failures or args.keep:
        log(f"server log and database kept in {tmp}")
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    return 1 if checker.failures else 0


if __name__ == "__main__":
    sys.exit(main())
