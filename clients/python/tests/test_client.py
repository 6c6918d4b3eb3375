"""The Python client against the real service (fixtures in conftest.py), and its pieces that
need no server: the SSE parser, the retry bounds, the package build."""

import http.server
import importlib
import json
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from pitwall_client import (Client, JobFailed, Lap, Map, PitwallError, Plan, SseParser,
                            iter_events, retry_after_seconds)

CLIENT_DIR = Path(__file__).resolve().parents[1]

# Members that differ between two runs of the same solve: how long it took.
TIMING_KEYS = {"wall_time_s", "ipopt_time_s", "summary"}


def client_of(server, **kwargs):
    return Client(server.url, token=server.token, **kwargs)


def without_timings(doc):
    """`doc` without its wall-clock members (and the map files the CLI names and the service,
    which never shows a server path, leaves out)."""
    if isinstance(doc, dict):
        return {k: without_timings(v) for k, v in doc.items()
                if k not in TIMING_KEYS and k != "file"}
    if isinstance(doc, list):
        return [without_timings(v) for v in doc]
    return doc


# ---------------------------------------------------------------------------------------------
# Round trips against `pitwall serve`


def test_plan_equals_the_cli_plan(server):
    """A plan through the client is the document `pitwall plan --format json` prints for the
    same request, on the same maps."""
    c = client_of(server)
    plan = c.create_plan(track="bahrain", laps=57, fuel_kg=108)
    assert isinstance(plan, Plan) and plan.kind == "plan" and plan.status == "ready"
    assert plan.http_status == 201
    cli = subprocess.run([server.pitwall, "plan", "--track", "bahrain", "--laps", "57",
                          "--fuel-kg", "108", "--format", "json"], env=server.env,
                         capture_output=True, text=True, timeout=60, check=True)
    expected = json.loads(cli.stdout)
    assert expected["maps"]["normal"]["file"]  # the CLI's own map: the synthetic one
    assert without_timings(plan.result) == without_timings(expected)

    frame = plan.to_dataframe()
    assert list(frame.index) == list(range(1, 58)) and frame.index.name == "lap"
    assert frame["fuel_mj"].tolist() == [lap["fuel_mj"] for lap in expected["optimal"]["laps"]]
    assert frame["lap_time_s"].sum() == pytest.approx(expected["optimal"]["race_time_s"])
    both = plan.to_dataframe("both")
    assert {"optimal_fuel_mj", "heuristic_fuel_mj"} <= set(both.columns) and len(both) == 57
    assert len(plan.to_dataframe("comparison")) == 57

    again = c.create_plan({"track": "bahrain", "laps": 57}, fuel_kg=108)
    assert again.http_status == 200 and again.id == plan.id
    assert c.get_plan(plan.id).result == plan.result
    assert plan.id in [p.id for p in c.list_plans(limit=10)]


def test_map_build_reports_progress(server):
    """A small map build (29 lap solves at 25 m) through the job's event stream: progress
    events arrive while it runs, then the map is ready and can be evaluated."""
    c = client_of(server)
    grid = {"name": "client-progress", "nominal": {
        "fuel_mj": [{"from": 70, "to": 90, "count": 5}], "battery_delta_mj": [0],
        "mass_kg": [{"from": 780, "to": 860, "count": 5}]},
        "battery": {"fuel_mj": [80], "mass_kg": [800], "battery_delta_mj": [-1, 1],
                    "battery_init_mj": [1, 3]}}
    seen = []
    built = c.build_map(track="bahrain", grid=grid, step_m=25, on_progress=seen.append)
    assert isinstance(built, Map) and built.status == "ready"
    running = [j for j in seen if j.state == "running" and j.total > 0]
    assert running, f"no progress event while the build ran: {seen}"
    done = [j.done for j in seen]
    assert done == sorted(done) and seen[-1].state == "succeeded"
    assert seen[-1].done == seen[-1].total == 29
    # The finished job's stream is one `done` event.
    events = list(c.stream_job_events(seen[-1].id))
    assert [e.event for e in events] == ["done"] and events[0].job.state == "succeeded"

    ev = c.evaluate_map(built.map_id, [
        {"fuel_mj": 80.0, "battery_mj": 0.0, "mass_kg": 800.0, "battery_init_mj": 2.0},
        {"fuel_mj": 85.0, "battery_mj": 0.0, "mass_kg": 820.0, "battery_init_mj": 2.0}])
    frame = ev.to_dataframe()
    assert len(frame) == 2 and frame["lap_time_s"].between(60, 150).all()
    artifact = c.download_map(built.map_id)
    assert artifact["format"] == "pitwall-lap-time-map"
    assert artifact["provenance"]["map_id"] == built.map_id


def test_adaptive_map_build_reports_rounds(server):
    """An adaptive build (`map build --adaptive`) with a budget of 24 solves at 50 m in a small
    box: the job's detail says the phase and round while it runs, the map's build is the
    adaptive report, and a bad budget is refused naming the member and its limit."""
    c = client_of(server)
    grid = {"name": "client-adaptive", "nominal": {
        "fuel_mj": [76, 84], "battery_delta_mj": [-1, 1], "mass_kg": [790, 810]},
        "battery": {"fuel_mj": [80], "mass_kg": [800], "battery_delta_mj": [0, 1],
                    "battery_init_mj": [1, 3]}}
    seen = []
    built = c.build_map(track="bahrain", grid=grid, step_m=50, on_progress=seen.append,
                        adaptive={"max_solves": 24, "validation_grid": None})
    assert isinstance(built, Map) and built.status == "ready"
    assert built.request["adaptive"] == {"max_solves": 24, "validation_grid": None}
    report = built.build
    assert report["adaptive"] is True and report["stop"] == "budget_spent"
    assert report["solves_used"] == 24 and report["map_id"] == built.map_id == built.id
    assert "database" not in report and "validation" not in report
    rounds = built.to_dataframe("rounds")
    assert list(rounds.index) == [0] and rounds["solves"].tolist() == [24]
    assert seen[-1].state == "succeeded" and seen[-1].done == 24
    details = [j.detail for j in seen if j.detail]
    assert details and all(d["phase"] == "sampling" for d in details), seen
    assert details[-1]["max_solves"] == 24
    assert c.download_map(built.map_id)["provenance"]["map_id"] == built.map_id

    with pytest.raises(PitwallError) as bad:
        c.request_map(track="bahrain", adaptive={"max_solves": 0})
    assert bad.value.status == 400
    fields = {e.field: e.limit for e in bad.value.errors}
    assert fields == {"request body: adaptive/max_solves": "1 <= max_solves <= 100000"}


def test_overloaded_server_is_retried_after_retry_after(overloaded_server):
    """One worker and a queue of one: of four concurrent lap solves two are refused with
    503 + Retry-After; the client waits that long and sends them again, and all four end."""
    retries, answers, errors = [], [], []

    def solve(i):
        c = client_of(overloaded_server,
                      on_retry=lambda attempt, wait, err: retries.append((attempt, wait, err)))
        try:
            answers.append(c.solve_lap(track="bahrain", step_m=10, samples=2,
                                       fuel_mj=80.0 + 0.5 * i))
        except Exception as e:  # reported below, with the others
            errors.append(e)

    started = time.monotonic()
    threads = [threading.Thread(target=solve, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.monotonic() - started
    assert not errors, errors
    assert len(answers) == 4 and all(isinstance(a, Lap) and a.lap_time_s for a in answers)
    assert retries, "four concurrent solves on one worker with a queue of one: none refused"
    for attempt, wait, err in retries:
        assert err.status in (429, 503) and err.slug in ("overloaded", "too-many-connections")
        assert wait == err.retry_after_s == 5.0
    assert elapsed >= 5.0  # the retries waited the Retry-After


def test_errors_carry_the_problem_fields(server):
    c = client_of(server)
    with pytest.raises(PitwallError) as bad:
        c.create_plan(track="bahrain", laps=0, fuel_kg=-1)
    e = bad.value
    assert e.status == 400 and e.slug == "invalid-field" and e.title
    assert e.pointers == ["/laps", "/fuel_kg"]
    assert e.errors[0].limit == "1 <= laps <= 200"
    assert "/laps" in str(e) and "1 <= laps <= 200" in str(e)

    with pytest.raises(PitwallError) as infeasible:
        c.create_plan(track="bahrain", laps=57, fuel_kg=40)
    assert infeasible.value.status == 422 and infeasible.value.slug == "infeasible"
    assert infeasible.value.pointers == ["/fuel_kg"] and infeasible.value.errors[0].limit

    with pytest.raises(PitwallError) as missing:
        c.get_plan("ffffffffffffffffffffffffffffffff")
    assert missing.value.status == 404 and missing.value.slug == "not-found"

    with pytest.raises(PitwallError) as unauthorized:
        Client(server.url, token="wrong").create_sweep(track="bahrain", points=2)
    assert unauthorized.value.status == 401


def test_sweep_and_mpc_session(server):
    c = client_of(server)
    sweep = c.create_sweep(track="bahrain", laps=57, from_kg=100, to_kg=110, points=3,
                           refine=False)
    points = sweep.to_dataframe()
    assert points["fuel_load_kg"].tolist() == [100.0, 105.0, 110.0]
    assert points["race_time_s"].notna().all()
    assert sweep.optimal_fuel_load_kg in points["fuel_load_kg"].tolist()
    assert c.get_sweep(sweep.id).result == sweep.result

    session = c.create_mpc_session(track="bahrain", laps=57)
    assert len(session.to_dataframe()) == 57
    first = session.step(1, fuel_mj=83.0, battery_mj=3.9)
    assert first.targets["lap"] == 1 and first.targets["fuel_mj"] > 0
    plan = first.to_dataframe()
    assert plan.index[0] == 1 and plan.index[-1] == 57
    second = session.step(2, fuel_mj=166.0, battery_mj=3.8,
                          events={"forced": [{"lap": 3, "fuel_mj": 85.0}]})
    assert second.targets["lap"] == 2
    laps = session.laps().to_dataframe()
    assert laps.index.tolist() == [1, 2]
    assert laps.loc[2, "measured_fuel_mj"] == 166.0
    assert laps.loc[2, "target_fuel_mj"] == pytest.approx(second.targets["fuel_mj"])
    assert c.get_mpc_session(session.id).doc["laps"] == 2


def test_lap_batch_and_jobs(server):
    c = client_of(server)
    lap = c.solve_lap(track="bahrain", step_m=25, samples=20)
    traj = lap.to_dataframe()
    assert len(traj) == 20 and {"s_m", "t_s", "v_mps"} <= set(traj.columns)
    assert traj["s_m"].is_monotonic_increasing
    assert len(c.get_lap(lap.id, samples=5).to_dataframe()) == 5

    batch = c.create_batch([
        {"kind": "plan", "request": {"track": "bahrain", "laps": 57, "fuel_kg": 105.0}},
        {"kind": "sweep", "request": {"track": "bahrain", "laps": 57, "points": 2,
                                      "refine": False}}])
    items = batch.to_dataframe()
    assert items["state"].tolist() == ["succeeded", "succeeded"]
    item = c.get_batch_item(batch.id, 0)
    assert isinstance(item.object, Plan) and len(item.object.to_dataframe()) == 57

    # Pages by cursor: following next lists every job once, as one long page does.
    paged = c.all_pages(c.list_jobs(limit=1))
    assert [j.id for j in paged] == [j.id for j in c.list_jobs(limit=1000)]
    assert c.list_jobs(limit=1000).next is None

    jobs = c.list_jobs(kind="batch").to_dataframe()
    assert batch.job.id in jobs.index and jobs.loc[batch.job.id, "state"] == "succeeded"
    with pytest.raises(PitwallError) as ended:
        c.cancel_job(batch.job.id)
    assert ended.value.status == 409

    c.delete_lap(lap.id)
    with pytest.raises(PitwallError) as gone:
        c.get_lap(lap.id)
    assert gone.value.status == 404

    tracks = c.list_tracks().to_dataframe()
    assert "bahrain" in tracks.index
    assert len(c.get_track("bahrain").to_dataframe("corners")) > 0
    assert c.get_car("f1-2021").document["mass_car_kg"] > 0


def test_full_race_solve(server):
    """A `race_direct` job: one lap of the synthetic race at 20 m, against Problem 1."""
    c = client_of(server)
    seen = []
    race = c.request_direct_race(track="bahrain", laps=1, direct_step_m=20,
                                 on_progress=seen.append)
    assert race.status == "ready" and seen and seen[-1].state == "succeeded"
    direct = race.to_dataframe()
    assert direct.index.tolist() == [1] and direct.loc[1, "lap_time_s"] > 0
    assert race.to_dataframe("problem1").index.tolist() == [1]
    assert len(race.to_dataframe("comparison")) == 1


def test_car_fit(server):
    """A `car_fit` job on the shared measured lap, refined on the QSS lap only."""
    telemetry = CLIENT_DIR.parents[1] / ".." / "shared" / "telemetry" / \
        "bahrain-2021-race-lap56.csv"
    c = client_of(server)
    fit = c.request_car_fit(track="bahrain", nlp=False, laps=[{
        "name": "lap56", "telemetry_csv": telemetry.read_text(), "mass_kg": 760,
        "battery_mj": -2, "battery_init_mj": 4}])
    assert fit.status == "ready" and fit.car and fit.converged
    params = fit.to_dataframe()
    assert {"start", "fitted"} <= set(params.columns) and "c2" in params.index
    assert fit.to_dataframe("laps").loc[1, "fitted_lap_time_model_s"] > 0
    assert len(fit.to_dataframe("trace")) > 100

    with pytest.raises(PitwallError) as bad:
        c.request_car_fit(track="bahrain", laps=[{"telemetry_csv": "x", "mass_kg": 1,
                                                  "battery_mj": 0, "battery_init_mj": 4}])
    assert bad.value.status == 400 and any(p.startswith("/laps/0") for p in bad.value.pointers)


def test_a_failed_job_raises(server):
    """A map build that cannot fit (too few points) fails its job: JobFailed with its error."""
    c = client_of(server)
    grid = {"name": "client-too-small", "nominal": {
        "fuel_mj": [70, 90], "battery_delta_mj": [0], "mass_kg": [800]},
        "battery": {"fuel_mj": [80], "mass_kg": [800], "battery_delta_mj": [0],
                    "battery_init_mj": [2]}}
    with pytest.raises(JobFailed) as failed:
        c.build_map(track="bahrain", grid=grid, step_m=25)
    assert failed.value.job.state == "failed" and "points" in failed.value.detail


# ---------------------------------------------------------------------------------------------
# No server


def test_sse_parser():
    stream = [b": keep-alive\n", b"\n", b"event: progress\n", b"data: {\"a\":\n", b"data: 1}\n",
              b"\n", b"id: 7\r\n", b"data:x\r\n", b"\r\n", b"event: empty\n", b"\n",
              b"event: done\n", b"data: {}\n"]
    events = list(iter_events(stream))
    assert [(e.event, e.data) for e in events] == [("progress", '{"a":\n1}'), ("message", "x")]
    assert events[1].id == "7"
    # A whole body at once, with a line separator inside the data kept as it is.
    body = "event: done\ndata: {\"detail\": \"a\u2028b\"}\n\n"
    assert [json.loads(e.data) for e in iter_events([body])] == [{"detail": "a\u2028b"}]
    p = SseParser()
    assert p.feed("retry: 3000") is None and p.feed("data: y") is None
    assert p.feed("").retry_ms == 3000


class Scripted(http.server.BaseHTTPRequestHandler):
    """Answers each request with the next of `answers`: (status, headers, body)."""

    answers = []
    seen = []
    keys = []

    def do_POST(self):
        self.rfile.read(int(self.headers.get("Content-Length") or 0))
        self.seen.append(self.headers.get("Authorization"))
        self.keys.append(self.headers.get("Idempotency-Key"))
        status, headers, body = self.answers.pop(0)
        self.send_response(status)
        for k, v in headers.items():
            self.send_header(k, v)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *args):
        pass


@pytest.fixture
def scripted():
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Scripted)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    Scripted.answers, Scripted.seen, Scripted.keys = [], [], []
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


OVERLOADED = json.dumps({"type": "https://pitwall.dev/problems/overloaded", "title": "Overloaded",
                         "status": 503, "detail": "queue full"}).encode()
PLAN = json.dumps({"id": "ab" * 16, "kind": "plan", "status": "ready", "request": {},
                   "result": {"optimal": {"laps": [{"lap": 1, "fuel_mj": 80.0}]}}}).encode()


def test_retries_are_bounded(scripted):
    problem = {"Content-Type": "application/problem+json"}
    waits = []
    c = Client(scripted, token="t", max_retries=2, sleep=waits.append)
    Scripted.answers = [(503, dict(problem, **{"Retry-After": "3"}), OVERLOADED),
                        (429, dict(problem, **{"Retry-After": "1"}), OVERLOADED),
                        (201, {"Content-Type": "application/json"}, PLAN)]
    plan = c.create_plan(track="bahrain")
    assert waits == [3.0, 1.0] and c.retries == 2
    assert plan.records() == [{"lap": 1, "fuel_mj": 80.0}]
    assert Scripted.seen == ["Bearer t"] * 3
    # The retries of a POST that creates carry its Idempotency-Key: one plan, however many tries.
    assert Scripted.keys[0] and Scripted.keys == [Scripted.keys[0]] * 3

    # More refusals than max_retries: the last one is raised.
    Scripted.answers = [(503, dict(problem, **{"Retry-After": "1"}), OVERLOADED)] * 3
    with pytest.raises(PitwallError) as e:
        c.create_plan(track="bahrain")
    assert e.value.status == 503 and e.value.retry_after_s == 1.0 and len(waits) == 4
    # A Retry-After beyond max_retry_wait_s, or none, is not waited for.
    c = Client(scripted, token="", max_retries=2, max_retry_wait_s=10, sleep=waits.append)
    Scripted.answers = [(503, dict(problem, **{"Retry-After": "60"}), OVERLOADED),
                        (503, problem, OVERLOADED)]
    for _ in range(2):
        with pytest.raises(PitwallError):
            c.create_plan(track="bahrain")
    assert len(waits) == 4 and Scripted.seen[-1] is None  # no token: no Authorization
    # Another error is never retried; a body that is not a problem document still raises.
    Scripted.answers = [(502, {"Content-Type": "text/html"}, b"<html>bad gateway</html>")]
    with pytest.raises(PitwallError) as e:
        c.create_plan(track="bahrain")
    assert e.value.status == 502 and "bad gateway" in e.value.detail


def test_retry_after_forms():
    assert retry_after_seconds("5") == 5.0
    assert retry_after_seconds(None) is None and retry_after_seconds("soon") is None
    future = time.strftime("%a, %d %b %Y %H:%M:%S GMT", time.gmtime(time.time() + 30))
    assert 25 <= retry_after_seconds(future) <= 31


def test_the_package_metadata():
    """What `pip install ./clients/python` builds from (setuptools, offline: no build
    dependency but setuptools, no runtime dependency, pandas an extra) names what exists."""
    import pitwall_client
    import tomllib

    with open(CLIENT_DIR / "pyproject.toml", "rb") as f:
        project = tomllib.load(f)
    assert project["build-system"]["build-backend"] == "setuptools.build_meta"
    assert all(r.startswith("setuptools") for r in project["build-system"]["requires"])
    meta = project["project"]
    assert meta["name"] == "pitwall-client" and meta["dependencies"] == []
    assert list(meta["optional-dependencies"]) == ["pandas"]
    assert (CLIENT_DIR / meta["readme"]).is_file()
    tool = project["tool"]["setuptools"]
    assert tool["packages"] == ["pitwall_client"]
    for package, files in tool["package-data"].items():
        assert all((CLIENT_DIR / package / name).is_file() for name in files)
    module, _, attr = tool["dynamic"]["version"]["attr"].rpartition(".")
    assert getattr(importlib.import_module(module), attr) == pitwall_client.__version__


def test_pandas_is_imported_lazily():
    """Importing the client does not import pandas (notebooks without it still work)."""
    code = ("import sys; sys.path.insert(0, %r); import pitwall_client; "
            "print('pandas' in sys.modules)" % str(CLIENT_DIR))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    assert pd.DataFrame  # the tests themselves need it
