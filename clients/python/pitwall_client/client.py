"""The client of the Pitwall service (``pitwall serve``, openapi.yaml), on the standard
library: urllib for HTTP, json for bodies, the SSE parser of this package for job progress."""

from __future__ import annotations

import email.utils
import http.client
import json
import os
import time
import uuid
import urllib.error
import urllib.parse
import urllib.request
from typing import (Any, Callable, Dict, Iterator, List, Mapping, Optional, Tuple, Type, TypeVar,
                    Union)

from ._version import __version__
from .errors import JobFailed, PitwallError
from .models import (Accepted, Batch, BatchItem, CarFit, CatalogEntry, CatalogObject, DirectRace,
                     Job, JobEvent, Lap, Map, MapEval, MpcLap, MpcSession, MpcStep, Plan,
                     RecordList, StoredObject, Sweep)
from .schema import (AdaptiveMapBuild, BatchItemRequest, CarFitRequest, DirectRaceRequest,
                     LapRequest, MapPoint, MapRequest, MpcSessionRequest, PlanRequest, RaceEvents,
                     SweepRequest)
from .sse import iter_events

O = TypeVar("O", bound=StoredObject)
ProgressCallback = Callable[[Job], None]
RetryCallback = Callable[[int, float, PitwallError], None]

#: Statuses retried when the answer says when (Retry-After): the compute queue is full (503
#: overloaded, or 429), the server is shutting down or its storage refused the write (503).
#: Nothing was computed or stored then, so retrying a POST is safe.
RETRY_STATUSES = (429, 503)


class Response:
    """A decoded answer: status, headers (lower-case names) and the JSON body."""

    def __init__(self, status: int, headers: Mapping[str, str], body: bytes) -> None:
        self.status = status
        self.headers = {k.lower(): v for k, v in headers.items()}
        self.body = body

    def json(self) -> Any:
        return json.loads(self.body.decode("utf-8")) if self.body else None


def retry_after_seconds(value: Optional[str]) -> Optional[float]:
    """Seconds of a ``Retry-After`` header: delta-seconds or an HTTP date; None if absent or
    unreadable."""
    if value is None:
        return None
    value = value.strip()
    if value.isdigit():
        return float(value)
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    if when is None:
        return None
    return max(0.0, when.timestamp() - time.time())


class Client:
    """A client of one Pitwall service.

    ``token`` is the bearer token of a server started with ``--token`` (default: the
    ``PITWALL_TOKEN`` environment variable); it is sent with every POST. ``timeout`` bounds
    each request (the synchronous solves wait for the server's ``--time-limit-s``, 120 s by
    default; job event streams send a keep-alive every 120 s). An answer 503 or 429 with
    ``Retry-After`` is retried after that many seconds, at most ``max_retries`` times and
    only when it asks for at most ``max_retry_wait_s``; ``on_retry(attempt, wait_s, error)``
    is told of each retry. Every other error answer raises :class:`PitwallError`.
    """

    def __init__(self, base_url: str = "http://127.0.0.1:8080", token: Optional[str] = None, *,
                 timeout: float = 150.0, max_retries: int = 4, max_retry_wait_s: float = 60.0,
                 on_retry: Optional[RetryCallback] = None,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.base_url = base_url.rstrip("/")
        self.token = token if token is not None else os.environ.get("PITWALL_TOKEN") or None
        self.timeout = timeout
        self.max_retries = max_retries
        self.max_retry_wait_s = max_retry_wait_s
        self.on_retry = on_retry
        self._sleep = sleep
        self.retries = 0  # retries made so far, over all requests
        # Proxies from the environment, but never for a server on this machine.
        host = urllib.parse.urlsplit(self.base_url).hostname or ""
        loopback = host in ("localhost", "::1") or host.startswith("127.")
        self._opener = urllib.request.build_opener(
            *([urllib.request.ProxyHandler({})] if loopback else []))

    # ------------------------------------------------------------------------------- HTTP

    def _http(self, method: str, path: str, body: Any = None, *,
              query: Optional[Mapping[str, Any]] = None, timeout: Optional[float] = None,
              stream: bool = False, headers: Optional[Mapping[str, str]] = None
              ) -> Tuple[int, Dict[str, str], Any]:
        """One exchange: (status, headers, body bytes or, with ``stream``, the open response)."""
        url = self.base_url + path
        if query:
            q = {k: v for k, v in query.items() if v is not None}
            if q:
                url += "?" + urllib.parse.urlencode(q)
        extra = headers
        headers = {"Accept": "text/event-stream" if stream else "application/json",
                   "User-Agent": f"pitwall-client/{__version__}"}
        headers.update(extra or {})
        data = None
        if body is not None:
            data = json.dumps(body, allow_nan=False).encode("utf-8")
            headers["Content-Type"] = "application/json"
        elif method == "POST":
            data = b""  # Content-Length: 0 (e.g. cancel)
        if method in ("POST", "DELETE") and self.token:
            headers["Authorization"] = f"Bearer {self.token}"
        req = urllib.request.Request(url, data=data, headers=headers, method=method)
        try:
            resp = self._opener.open(req, timeout=timeout or self.timeout)
        except urllib.error.HTTPError as e:
            with e:
                return e.code, dict(e.headers.items()), e.read()
        if stream:
            return resp.status, dict(resp.headers.items()), resp
        with resp:
            return resp.status, dict(resp.headers.items()), resp.read()

    def _send(self, method: str, path: str, body: Any = None, *,
              query: Optional[Mapping[str, Any]] = None, timeout: Optional[float] = None,
              stream: bool = False, headers: Optional[Mapping[str, str]] = None
              ) -> Tuple[int, Dict[str, str], Any]:
        """``_http`` with the retries: an answer 503 or 429 with ``Retry-After`` is sent again
        after that many seconds (bounded), with the same headers (so the same
        ``Idempotency-Key``); any other answer >= 400 raises."""
        attempt = 0
        while True:
            status, headers_in, raw = self._http(method, path, body, query=query,
                                                 timeout=timeout, stream=stream, headers=headers)
            status_headers = headers_in
            if status < 400:
                return status, status_headers, raw
            error = self._error(method, path, status, status_headers, raw)
            wait = error.retry_after_s
            if (status not in RETRY_STATUSES or wait is None or attempt >= self.max_retries
                    or wait > self.max_retry_wait_s):
                raise error
            attempt += 1
            self.retries += 1
            if self.on_retry is not None:
                self.on_retry(attempt, wait, error)
            self._sleep(wait)

    def request(self, method: str, path: str, body: Any = None, *,
                query: Optional[Mapping[str, Any]] = None,
                timeout: Optional[float] = None,
                headers: Optional[Mapping[str, str]] = None) -> Response:
        """Sends one request (retrying 503/429 as the constructor says); raises
        :class:`PitwallError` for any other answer >= 400. ``path`` starts with ``/``."""
        return Response(*self._send(method, path, body, query=query, timeout=timeout,
                                    headers=headers))

    @staticmethod
    def _error(method: str, path: str, status: int, headers: Mapping[str, str],
               raw: bytes) -> PitwallError:
        lower = {k.lower(): v for k, v in headers.items()}
        retry = retry_after_seconds(lower.get("retry-after"))
        doc: Any = None
        try:
            doc = json.loads(raw.decode("utf-8")) if raw else None
        except (UnicodeDecodeError, ValueError):
            doc = None
        if isinstance(doc, dict) and "status" in doc and "title" in doc:
            return PitwallError.from_problem(doc, retry_after_s=retry, method=method, url=path)
        text = raw[:300].decode("utf-8", "replace") if raw else ""
        return PitwallError(status, f"HTTP {status}", text, retry_after_s=retry, method=method,
                            url=path)

    def _get(self, path: str, **query: Any) -> Response:
        return self.request("GET", path, query=query)

    def _post(self, path: str, body: Any = None) -> Response:
        return self.request("POST", path, body)

    def _create(self, path: str, body: Any = None) -> Response:
        """A POST that creates, with a fresh ``Idempotency-Key``: its retries (503/429) carry
        the same key, so the server answers them the first answer instead of making another
        object (an MPC session, a job)."""
        return self.request("POST", path, body, headers={"Idempotency-Key": str(uuid.uuid4())})

    def _delete(self, path: str) -> None:
        self.request("DELETE", path)

    @staticmethod
    def _object(cls: Type[O], r: Response) -> O:
        return cls.from_json(r.json(), http_status=r.status, cache=r.headers.get("x-pitwall-cache"))

    @staticmethod
    def _body(request: Optional[Mapping[str, Any]], fields: Mapping[str, Any]) -> Dict[str, Any]:
        body = dict(request or {})
        body.update(fields)
        return body

    def _page(self, cls: Type[O], path: str, limit: Optional[int],
              offset: Optional[int]) -> "RecordList[O]":
        doc = self._get(path, limit=limit, offset=offset).json()
        return self._records(cls, doc)

    @staticmethod
    def _records(cls: Type[O], doc: Mapping[str, Any], index: Optional[str] = None
                 ) -> "RecordList[O]":
        page: RecordList[O] = RecordList((cls.from_json(i) for i in doc.get("items") or []),
                                         index=index, limit=doc.get("limit"),
                                         offset=doc.get("offset"), next=doc.get("next"))
        page.item_type = cls
        return page

    def next_page(self, page: "RecordList[O]") -> "Optional[RecordList[O]]":
        """The page after ``page`` (its ``next`` link: a cursor, stable while objects are
        created), or None after the last one."""
        if not page.next or page.item_type is None:
            return None
        return self._records(page.item_type, self.request("GET", page.next).json(), page.index)

    def all_pages(self, page: "RecordList[O]") -> "RecordList[O]":
        """Every item of ``page`` and of the pages after it, each once."""
        out: RecordList[O] = RecordList(page, index=page.index)
        current: Optional[RecordList[O]] = page
        while current is not None and current.next:
            current = self.next_page(current)
            if current is not None:
                out.extend(current)
        return out

    # -------------------------------------------------------------------------------- ops

    def health(self) -> Dict[str, Any]:
        """``GET /healthz``: ``{"status": "ok"}`` while the server is alive."""
        return self._get("/healthz").json()

    def readiness(self) -> Dict[str, Any]:
        """``GET /readyz``: the readiness document, ready or not (``failed`` names the checks
        that failed); never retried."""
        _, _, raw = self._http("GET", "/readyz")
        return json.loads(raw.decode("utf-8")) if raw else {}

    # ---------------------------------------------------------------------------- catalog

    def _catalog(self, path: str) -> "RecordList[CatalogEntry]":
        doc = self._get(path).json()
        return RecordList((CatalogEntry.from_json(i) for i in doc.get("items") or []), index="id")

    def list_tracks(self) -> "RecordList[CatalogEntry]":
        """Every track, built-ins first (id, name, builtin, length_m, source)."""
        return self._catalog("/v1/tracks")

    def get_track(self, id: str) -> CatalogObject:
        """A track by built-in name or stored id, with its summary (``pitwall track show``)."""
        return self._object(CatalogObject, self._get(f"/v1/tracks/{_seg(id)}"))

    def create_track(self, name: str, *, csv: Optional[str] = None,
                     segments: Optional[Dict[str, Any]] = None) -> CatalogObject:
        """Stores a track from a racing-line CSV (``# x_m,y_m`` lines) or a segment
        description; its ``id`` then names it in lap, map and race requests."""
        body: Dict[str, Any] = {"name": name}
        if csv is not None:
            body["csv"] = csv
        if segments is not None:
            body["segments"] = segments
        return self._object(CatalogObject, self._create("/v1/tracks", body))

    def list_cars(self) -> "RecordList[CatalogEntry]":
        return self._catalog("/v1/cars")

    def get_car(self, id: str) -> CatalogObject:
        """A car; ``.document`` is its file's content."""
        return self._object(CatalogObject, self._get(f"/v1/cars/{_seg(id)}"))

    def create_car(self, document: Mapping[str, Any]) -> CatalogObject:
        """Stores a car (a data/cars file's content), validated as the files are."""
        return self._object(CatalogObject, self._create("/v1/cars", dict(document)))

    def list_regulations(self) -> "RecordList[CatalogEntry]":
        return self._catalog("/v1/regulations")

    def get_regulations(self, id: str) -> CatalogObject:
        return self._object(CatalogObject, self._get(f"/v1/regulations/{_seg(id)}"))

    def create_regulations(self, document: Mapping[str, Any]) -> CatalogObject:
        """Stores a regulation set (a data/regulations file's content)."""
        return self._object(CatalogObject, self._create("/v1/regulations", dict(document)))

    # ------------------------------------------------------------------------------- laps

    def solve_lap(self, request: Optional[LapRequest] = None, **fields: Any) -> Lap:
        """Solves one lap (``pitwall lap``; paper Problem 2), synchronously. The body is
        ``request`` updated by ``fields``, e.g. ``solve_lap(track="bahrain", fuel_mj=80)``."""
        return self._object(Lap, self._create("/v1/laps", self._body(request, fields)))

    def get_lap(self, id: str, samples: Optional[int] = None) -> Lap:
        """A stored lap, its trajectory downsampled to ``samples`` nodes (0: all)."""
        return self._object(Lap, self._get(f"/v1/laps/{_seg(id)}", samples=samples))

    def list_laps(self, limit: Optional[int] = None, offset: Optional[int] = None
                  ) -> "RecordList[Lap]":
        """A page of stored laps, oldest first, without results (``client.next_page(page)``
        or ``client.all_pages(page)`` for the rest)."""
        return self._page(Lap, "/v1/laps", limit, offset)

    def delete_lap(self, id: str) -> None:
        self._delete(f"/v1/laps/{_seg(id)}")

    # ------------------------------------------------------------------------------- maps

    @staticmethod
    def _map_body(request: Optional[MapRequest], fields: Mapping[str, Any],
                  adaptive: Optional[AdaptiveMapBuild]) -> Dict[str, Any]:
        body = Client._body(request, fields)
        if adaptive is not None:
            body["adaptive"] = dict(adaptive)
        return body

    def request_map(self, request: Optional[MapRequest] = None, *,
                    adaptive: Optional[AdaptiveMapBuild] = None, **fields: Any
                    ) -> Union[Map, Accepted]:
        """``POST /v1/maps``: the map if it exists, else the accepted ``map_build`` job;
        ``adaptive`` (e.g. ``{"target_rmse_s": 0.03, "max_solves": 420}``) asks for the
        adaptive build of ``pitwall map build --adaptive`` in the grid's box."""
        return self._job_object(Map, "/v1/maps", self._map_body(request, fields, adaptive),
                                False, None, None)

    def build_map(self, request: Optional[MapRequest] = None, *,
                  adaptive: Optional[AdaptiveMapBuild] = None,
                  on_progress: Optional[ProgressCallback] = None,
                  timeout: Optional[float] = None, **fields: Any) -> Map:
        """Requests a map and, when it has to be built, follows its job's event stream
        (``on_progress(job)`` at every event; an adaptive build's round and estimated rmse
        are ``job.detail``) until the map is ready; raises :class:`JobFailed` if the build
        fails or is cancelled. ``adaptive``: as for :meth:`request_map`; the map's
        ``build`` is then the adaptive build's report (rounds, stop reason, validation)."""
        built = self._job_object(Map, "/v1/maps", self._map_body(request, fields, adaptive),
                                 True, on_progress, timeout)
        assert isinstance(built, Map)
        return built

    def get_map(self, id: str) -> Map:
        return self._object(Map, self._get(f"/v1/maps/{_seg(id)}"))

    def delete_map(self, id: str) -> None:
        """Deletes a stored map (a built-in one is 403; one being built 409)."""
        self._delete(f"/v1/maps/{_seg(id)}")

    def list_maps(self, limit: Optional[int] = None, offset: Optional[int] = None
                  ) -> "RecordList[Map]":
        return self._page(Map, "/v1/maps", limit, offset)

    def download_map(self, id: str) -> Dict[str, Any]:
        """The map artifact (the JSON file ``pitwall map fit`` writes)."""
        return self._get(f"/v1/maps/{_seg(id)}/download").json()

    def evaluate_map(self, id: str, points: List[MapPoint], derivatives: bool = False) -> MapEval:
        """The map's lap time at each point (``fuel_mj``, ``battery_mj``, ``mass_kg``,
        ``battery_init_mj``)."""
        body: Dict[str, Any] = {"points": [dict(p) for p in points]}
        if derivatives:
            body["derivatives"] = True
        return MapEval.from_json(self._post(f"/v1/maps/{_seg(id)}/eval", body).json())

    # ------------------------------------------------------------------------------- race

    def create_plan(self, request: Optional[PlanRequest] = None, *, wait: bool = True,
                    on_progress: Optional[ProgressCallback] = None,
                    timeout: Optional[float] = None, **fields: Any) -> Union[Plan, Accepted]:
        """Plans a race (``pitwall plan``): the optimal allocation (Problem 1) and the
        heuristic, compared lap by lap. With ``post_evaluate=True`` the server re-solves the
        laps in a job: ``wait`` follows it and returns the finished plan (else the
        :class:`Accepted`). A fuel load too small to finish raises ``PitwallError`` 422
        ``infeasible`` whose ``errors[0].limit`` is the least that finishes."""
        return self._job_object(Plan, "/v1/plans", self._body(request, fields), wait,
                                on_progress, timeout)

    def get_plan(self, id: str) -> Plan:
        return self._object(Plan, self._get(f"/v1/plans/{_seg(id)}"))

    def list_plans(self, limit: Optional[int] = None, offset: Optional[int] = None
                   ) -> "RecordList[Plan]":
        return self._page(Plan, "/v1/plans", limit, offset)

    def delete_plan(self, id: str) -> None:
        self._delete(f"/v1/plans/{_seg(id)}")

    def delete_sweep(self, id: str) -> None:
        self._delete(f"/v1/sweeps/{_seg(id)}")

    def delete_mpc_session(self, id: str) -> None:
        self._delete(f"/v1/mpc/sessions/{_seg(id)}")

    def delete_batch(self, id: str) -> None:
        self._delete(f"/v1/batches/{_seg(id)}")

    def delete_car_fit(self, id: str) -> None:
        self._delete(f"/v1/cars/fits/{_seg(id)}")

    def delete_direct_race(self, id: str) -> None:
        self._delete(f"/v1/races/direct/{_seg(id)}")

    def create_sweep(self, request: Optional[SweepRequest] = None, **fields: Any) -> Sweep:
        """Sweeps the race time over the fuel load (``pitwall sweep``, Fig. 13)."""
        return self._object(Sweep, self._create("/v1/sweeps", self._body(request, fields)))

    def get_sweep(self, id: str) -> Sweep:
        return self._object(Sweep, self._get(f"/v1/sweeps/{_seg(id)}"))

    def list_sweeps(self, limit: Optional[int] = None, offset: Optional[int] = None
                    ) -> "RecordList[Sweep]":
        return self._page(Sweep, "/v1/sweeps", limit, offset)

    def create_mpc_session(self, request: Optional[MpcSessionRequest] = None,
                           **fields: Any) -> MpcSession:
        """Starts an MPC session (paper §VII) for a race (a plan request); post each lap's
        measurement with ``session.step(...)``. Every call makes a new session (its retries, one)."""
        s = self._object(MpcSession, self._create("/v1/mpc/sessions", self._body(request, fields)))
        s.client = self
        return s

    def get_mpc_session(self, id: str) -> MpcSession:
        s = self._object(MpcSession, self._get(f"/v1/mpc/sessions/{_seg(id)}"))
        s.client = self
        return s

    def post_mpc_lap(self, session_id: str, lap: int, fuel_mj: float, battery_mj: float,
                     events: Optional[RaceEvents] = None) -> MpcStep:
        """Lap ``lap``'s measurement (``fuel_mj``: fuel energy used since the start,
        ``battery_mj``: the battery's energy now, MJ; ``events``: pit stops, safety cars,
        forced allocations known so far) in; that lap's targets and the updated plan out."""
        body: Dict[str, Any] = {"lap": lap, "fuel_mj": fuel_mj, "battery_mj": battery_mj}
        if events is not None:
            body["events"] = dict(events)
        return MpcStep.from_json(self._post(f"/v1/mpc/sessions/{_seg(session_id)}/laps",
                                            body).json())

    def list_mpc_laps(self, session_id: str) -> "RecordList[MpcLap]":
        """The laps posted to a session, in lap order (``to_dataframe()``: measurement and
        targets per lap)."""
        doc = self._get(f"/v1/mpc/sessions/{_seg(session_id)}/laps").json()
        return RecordList((MpcLap.from_json(i) for i in doc.get("items") or []), index="lap")

    def request_direct_race(self, request: Optional[DirectRaceRequest] = None, *,
                            wait: bool = True, on_progress: Optional[ProgressCallback] = None,
                            timeout: Optional[float] = None,
                            **fields: Any) -> Union[DirectRace, Accepted]:
        """The whole race as one minimum-time problem against Problem 1 (``pitwall race
        direct``), a ``race_direct`` job: ``wait`` follows it and returns the report."""
        return self._job_object(DirectRace, "/v1/races/direct", self._body(request, fields),
                                wait, on_progress, timeout)

    def get_direct_race(self, id: str) -> DirectRace:
        return self._object(DirectRace, self._get(f"/v1/races/direct/{_seg(id)}"))

    # -------------------------------------------------------------------------- car fits

    def request_car_fit(self, request: Optional[CarFitRequest] = None, *, wait: bool = True,
                        on_progress: Optional[ProgressCallback] = None,
                        timeout: Optional[float] = None,
                        **fields: Any) -> Union[CarFit, Accepted]:
        """Fits a car's envelope and drag to measured laps (``pitwall car fit``; telemetry as
        CSV text in ``laps[].telemetry_csv``), a ``car_fit`` job: ``wait`` follows it."""
        return self._job_object(CarFit, "/v1/cars/fits", self._body(request, fields), wait,
                                on_progress, timeout)

    def get_car_fit(self, id: str) -> CarFit:
        return self._object(CarFit, self._get(f"/v1/cars/fits/{_seg(id)}"))

    # --------------------------------------------------------------------------- batches

    def create_batch(self, items: List[BatchItemRequest], *, wait: bool = True,
                     on_progress: Optional[ProgressCallback] = None,
                     timeout: Optional[float] = None) -> Union[Batch, Accepted]:
        """Up to 100 plan or sweep requests (``{"kind": "plan", "request": {...}}``) in one
        ``batch`` job: ``wait`` follows it and returns the batch (its items' states and
        result links; ``get_batch_item`` fetches one with its plan or sweep)."""
        r = self._create("/v1/batches", {"items": [dict(i) for i in items]})
        accepted = Accepted.from_json(r.json())
        if wait:
            if accepted.job is not None:
                self._finish(accepted, on_progress, timeout)
            return self._object(Batch, self._get(accepted.url))
        return accepted

    def get_batch(self, id: str) -> Batch:
        return self._object(Batch, self._get(f"/v1/batches/{_seg(id)}"))

    def get_batch_item(self, id: str, n: int) -> BatchItem:
        return BatchItem.from_json(self._get(f"/v1/batches/{_seg(id)}/items/{int(n)}").json())

    # ------------------------------------------------------------------------------ jobs

    def list_jobs(self, state: Optional[str] = None, kind: Optional[str] = None,
                  limit: Optional[int] = None) -> "RecordList[Job]":
        """Jobs, newest first, filtered by ``state`` and ``kind``."""
        doc = self._get("/v1/jobs", state=state, kind=kind, limit=limit).json()
        return self._records(Job, doc, index="id")

    def get_job(self, id: str) -> Job:
        return Job.from_json(self._get(f"/v1/jobs/{_seg(id)}").json())

    def cancel_job(self, id: str) -> Job:
        """Cancels a job (its solver workers are stopped); an ended job raises 409."""
        return Job.from_json(self._post(f"/v1/jobs/{_seg(id)}/cancel").json())

    def stream_job_events(self, id: str, timeout: Optional[float] = None) -> Iterator[JobEvent]:
        """The job's server-sent events as they come: ``progress`` at every change, then one
        ``done``, after which the iterator ends. It also ends if the server closes the
        stream early (shutting down); :meth:`wait_job` reconnects then. ``timeout`` bounds
        each read (the server sends a keep-alive every 120 s)."""
        _, _, resp = self._send("GET", f"/v1/jobs/{_seg(id)}/events", stream=True,
                                timeout=timeout or max(self.timeout, 150.0))
        with resp:
            for ev in iter_events(resp):
                if ev.event not in ("progress", "done"):
                    continue
                yield JobEvent(ev.event, Job.from_json(json.loads(ev.data)))
                if ev.event == "done":
                    return

    def wait_job(self, id: str, on_progress: Optional[ProgressCallback] = None,
                 timeout: Optional[float] = None) -> Job:
        """Follows a job's event stream until it ends and returns its last state, calling
        ``on_progress(job)`` at every event. Raises :class:`JobFailed` when it failed or
        was cancelled, ``TimeoutError`` past ``timeout`` seconds (None: no limit)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = None if deadline is None else max(0.1, deadline - time.monotonic())
            job: Optional[Job] = None
            try:
                for ev in self.stream_job_events(id, timeout=left):
                    job = ev.job
                    if on_progress is not None:
                        on_progress(job)
            except (TimeoutError, ConnectionError, http.client.HTTPException):
                pass  # a read timed out or the stream broke: ask for the job below
            if job is None or not job.finished:
                job = self.get_job(id)  # the stream ended early: ask
            if job.finished:
                if job.state != "succeeded":
                    raise JobFailed.of(job)
                return job
            if deadline is not None and time.monotonic() >= deadline:
                raise TimeoutError(f"job {id} is still {job.state} after {timeout} s")
            self._sleep(0.2)

    # --------------------------------------------------------------------------- internals

    def _finish(self, accepted: Accepted, on_progress: Optional[ProgressCallback],
                timeout: Optional[float]) -> Job:
        if accepted.job is None:
            raise PitwallError(0, "no job", f"the answer for {accepted.url} names no job")
        if on_progress is not None:
            on_progress(accepted.job)
        if accepted.job.finished:
            if accepted.job.state != "succeeded":
                raise JobFailed.of(accepted.job)
            return accepted.job
        return self.wait_job(accepted.job.id, on_progress, timeout)

    def _job_object(self, cls: Type[O], path: str, body: Dict[str, Any], wait: bool,
                    on_progress: Optional[ProgressCallback],
                    timeout: Optional[float]) -> Union[O, Accepted]:
        r = self._create(path, body)
        if r.status != 202:
            return self._object(cls, r)
        accepted = Accepted.from_json(r.json())
        if not wait:
            return accepted
        self._finish(accepted, on_progress, timeout)
        return self._object(cls, self._get(accepted.url))


def _seg(value: str) -> str:
    """One path segment, percent-encoded (an id never holds a slash)."""
    return urllib.parse.quote(str(value), safe="")
