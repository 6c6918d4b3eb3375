"""The service's answers as dataclasses, each keeping its JSON (``raw``) and, for tabular
results, ``records(table)`` (a list of dicts, no dependency) and ``to_dataframe(table)`` (the
same rows as a pandas DataFrame; pandas is imported only then). ``tables()`` names a result's
tables; the first is the default."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import (TYPE_CHECKING, Any, Callable, ClassVar, Dict, Iterable, List, Mapping, Optional,
                    Sequence, Tuple, TypeVar)

from .schema import MpcTargets, PlanLap, SweepPoint

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from .client import Client

Records = List[Dict[str, Any]]
T = TypeVar("T")


def dataframe(records: Iterable[Mapping[str, Any]], index: Optional[str] = None,
              columns: Optional[Sequence[str]] = None) -> "pandas.DataFrame":
    """A pandas DataFrame of records (one dict per row), indexed by ``index`` when every row
    has it. pandas is imported here, not with the package."""
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("to_dataframe() needs pandas (Debian: apt-get install python3-pandas; "
                          "pip: pip install 'pitwall-client[pandas]')") from e
    rows = [dict(r) for r in records]
    frame = pd.DataFrame.from_records(rows, columns=list(columns) if columns else None)
    if index and rows and all(index in r for r in rows):
        frame = frame.set_index(index)
    return frame


def columns_to_records(columns: Mapping[str, Any]) -> Records:
    """Rows of a table stored by columns (``{"s_m": [...], "v_mps": [...]}``); members that
    are not lists (or are shorter) are left out of the rows they do not reach."""
    lists = {k: v for k, v in columns.items() if isinstance(v, list)}
    n = max((len(v) for v in lists.values()), default=0)
    return [{k: v[i] for k, v in lists.items() if i < len(v)} for i in range(n)]


def flatten(doc: Mapping[str, Any], prefix: str = "", skip: Tuple[str, ...] = ()) -> Dict[str, Any]:
    """One row of a nested record: ``{"a": {"b": 1}}`` -> ``{"a_b": 1}``; lists are left out."""
    out: Dict[str, Any] = {}
    for k, v in doc.items():
        if k in skip:
            continue
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, name + "_", skip))
        elif not isinstance(v, list):
            out[name] = v
    return out


class Tabular:
    """A result with tables: ``tables()``, ``records(table)``, ``to_dataframe(table)``."""

    #: table name -> (rows of self, the column the DataFrame is indexed by)
    _TABLES: ClassVar[Dict[str, Tuple[Callable[[Any], Records], Optional[str]]]] = {}

    def tables(self) -> List[str]:
        """The names of this result's tables; the first is the default."""
        return list(self._TABLES)

    def records(self, table: Optional[str] = None) -> Records:
        """The rows of ``table`` (default: the first of ``tables()``) as dicts."""
        return self._table(table)[0](self)

    def to_dataframe(self, table: Optional[str] = None) -> "pandas.DataFrame":
        """The rows of ``table`` (default: the first of ``tables()``) as a pandas DataFrame."""
        rows, index = self._table(table)
        return dataframe(rows(self), index)

    def _table(self, table: Optional[str]) -> Tuple[Callable[[Any], Records], Optional[str]]:
        if not self._TABLES:
            raise ValueError(f"{type(self).__name__} has no tables")
        name = table or next(iter(self._TABLES))
        if name not in self._TABLES:
            raise ValueError(f"table {name!r}: {type(self).__name__} has "
                             f"{', '.join(self._TABLES)}")
        return self._TABLES[name]


class RecordList(List[T]):
    """A list of results (catalog entries, jobs, stored-object summaries, MPC laps) with
    ``to_dataframe()``; a page of a listing also has its ``limit``, ``offset`` and ``next``
    (``Client.next_page``, ``Client.all_pages``)."""

    def __init__(self, items: Iterable[T] = (), index: Optional[str] = None,
                 limit: Optional[int] = None, offset: Optional[int] = None,
                 next: Optional[str] = None) -> None:
        super().__init__(items)
        self.index = index
        self.limit = limit
        self.offset = offset
        self.next = next  # the next page's link; None on the last page
        self.item_type: Optional[type] = None  # what the next page's items are read as

    def records(self) -> Records:
        """One dict per item (a dataclass item gives its ``row()``)."""
        return [item.row() if hasattr(item, "row") else dict(item)  # type: ignore[call-overload]
                for item in self]

    def to_dataframe(self) -> "pandas.DataFrame":
        return dataframe(self.records(), self.index)


# ---------------------------------------------------------------------------------------------
# Jobs


JOB_FINISHED = ("succeeded", "failed", "cancelled")


@dataclass
class Job:
    """A durable job (``map_build``, ``post_evaluation``, ``batch``, ``car_fit``,
    ``race_direct``): its state and progress. ``error`` is the problem document of a failed
    job; ``result_url`` the object it computed, once succeeded."""

    id: str
    kind: str
    state: str
    progress_pct: float = 0.0
    done: int = 0
    total: int = 0
    eta_s: Optional[float] = None
    result_url: Optional[str] = None
    error: Optional[Dict[str, Any]] = None
    object_id: Optional[str] = None
    created_at: Optional[str] = None
    updated_at: Optional[str] = None
    raw: Dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @property
    def detail(self) -> Optional[Dict[str, Any]]:
        """What the job is doing now, for the kinds that say (an adaptive map build's phase,
        round and estimated rmse; a full-race solve's iteration; a car fit's stage)."""
        d = self.raw.get("detail")
        return d if isinstance(d, dict) else None

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "Job":
        return cls(id=doc["id"], kind=doc.get("kind", ""), state=doc.get("state", ""),
                   progress_pct=float(doc.get("progress_pct") or 0.0),
                   done=int(doc.get("done") or 0), total=int(doc.get("total") or 0),
                   eta_s=doc.get("eta_s"), result_url=doc.get("result_url"),
                   error=doc.get("error"), object_id=doc.get("object_id"),
                   created_at=doc.get("created_at"), updated_at=doc.get("updated_at"),
                   raw=dict(doc))

    @property
    def finished(self) -> bool:
        """Whether the job has ended (succeeded, failed or cancelled)."""
        return self.state in JOB_FINISHED

    def row(self) -> Dict[str, Any]:
        row = {k: v for k, v in self.raw.items() if k != "error"}
        row["error"] = (self.error or {}).get("detail") if self.error else None
        return row


@dataclass(frozen=True)
class JobEvent:
    """One event of a job's stream: ``event`` is ``progress`` or ``done``; ``job`` the job's
    state at that moment."""

    event: str
    job: Job


@dataclass
class Accepted:
    """A job was started (202) for the object at ``url`` (``object_id``); ``job`` is None for
    a batch submitted before whose job has gone."""

    url: str
    object_id: Optional[str]
    job: Optional[Job]
    raw: Dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "Accepted":
        job = Job.from_json(doc["job"]) if isinstance(doc.get("job"), dict) else None
        object_id = next((doc[k] for k in ("map_id", "plan_id", "sweep_id", "fit_id", "race_id",
                                           "batch_id") if isinstance(doc.get(k), str)),
                         job.object_id if job else None)
        return cls(url=doc.get("url", ""), object_id=object_id, job=job, raw=dict(doc))


# ---------------------------------------------------------------------------------------------
# Stored objects


@dataclass
class StoredObject(Tabular):
    """The envelope of every stored object: ``request`` as received (after defaults) and
    ``result``, the use case's report (the JSON ``pitwall ... --format json`` prints).
    ``http_status`` is 201 for a new object, 200 for one computed before; ``cache`` the
    ``X-Pitwall-Cache`` header (``hit`` or ``miss``) when given."""

    id: str
    kind: str
    status: str
    request: Optional[Dict[str, Any]]
    result: Any
    inputs_hash: Optional[str] = None
    created_at: Optional[str] = None
    updated_at: Optional[str] = None
    url: Optional[str] = None
    http_status: Optional[int] = None
    cache: Optional[str] = None
    raw: Dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls: Any, doc: Mapping[str, Any], http_status: Optional[int] = None,
                  cache: Optional[str] = None) -> Any:
        return cls(id=doc["id"], kind=doc.get("kind", ""), status=doc.get("status", ""),
                   request=doc.get("request"), result=doc.get("result"),
                   inputs_hash=doc.get("inputs_hash"), created_at=doc.get("created_at"),
                   updated_at=doc.get("updated_at"), url=doc.get("url"),
                   http_status=http_status, cache=cache, raw=dict(doc))

    @property
    def ready(self) -> bool:
        return self.status == "ready"

    @property
    def doc(self) -> Dict[str, Any]:
        """``result`` as a dict ({} when absent)."""
        return self.result if isinstance(self.result, dict) else {}

    def row(self) -> Dict[str, Any]:
        return {k: v for k, v in self.raw.items() if k not in ("result",)}


def _laps(plan: Any) -> Records:
    return list((plan or {}).get("laps") or []) if isinstance(plan, dict) else []


@dataclass
class CatalogObject(StoredObject):
    """A track, car or regulation set (built-in or stored). Tracks: ``result`` is
    ``{source, summary}``; cars and regulation sets: ``{source, document}``."""

    @property
    def builtin(self) -> bool:
        return bool(self.raw.get("builtin"))

    @property
    def document(self) -> Dict[str, Any]:
        """A car's or regulation set's file content (POST it back, changed, to store a variant)."""
        return dict(self.doc.get("document") or {})

    @property
    def summary(self) -> Dict[str, Any]:
        """A track's summary (``pitwall track show``)."""
        return dict(self.doc.get("summary") or {})

    def _corners(self) -> Records:
        return list(self.summary.get("corners") or [])

    _TABLES = {"corners": (_corners, "number")}


@dataclass
class Lap(StoredObject):
    """A solved lap (``pitwall lap``): lap time, energies, sensitivities and the per-node
    trajectory (downsampled to the request's ``samples``)."""

    @property
    def lap_time_s(self) -> Optional[float]:
        return self.doc.get("lap_time_s")

    def _trajectory(self) -> Records:
        return columns_to_records(self.doc.get("trajectory") or {})

    def _corners(self) -> Records:
        return list(self.doc.get("corners") or [])

    _TABLES = {"trajectory": (_trajectory, None), "corners": (_corners, "number")}


@dataclass
class Map(StoredObject):
    """A lap-time map: ``pending`` while its build runs, then its metrics, input ranges and
    provenance (``pitwall map show``)."""

    @property
    def map_id(self) -> str:
        return str((self.doc.get("map") or {}).get("map_id") or self.id)

    @property
    def build(self) -> Dict[str, Any]:
        """The build's report ({} for a map found built): for an adaptive build its solves,
        rounds (``per_round``), stop reason and validation."""
        return dict(self.doc.get("build") or {})

    def _rounds(self) -> Records:
        return list(self.build.get("per_round") or [])

    _TABLES = {"rounds": (_rounds, "round")}


@dataclass
class MapEval(Tabular):
    """A map's lap time at points (``POST /v1/maps/{id}/eval``)."""

    map_id: str
    points: Records
    raw: Dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "MapEval":
        return cls(map_id=doc.get("map_id", ""), points=list(doc.get("points") or []),
                   raw=dict(doc))

    def _points(self) -> Records:
        return [flatten(p, skip=("pieces",)) for p in self.points]

    _TABLES = {"points": (_points, None)}


@dataclass
class Plan(StoredObject):
    """A race plan (Problem 1) next to the heuristic (eq. 69) and their per-lap comparison
    (Fig. 12). Tables: ``optimal`` (default), ``heuristic``, ``comparison`` (Δ := heuristic -
    optimal per lap) and ``both`` (both plans per lap, columns prefixed ``optimal_`` and
    ``heuristic_``)."""

    @property
    def optimal(self) -> Dict[str, Any]:
        return dict(self.doc.get("optimal") or {})

    @property
    def heuristic(self) -> Dict[str, Any]:
        return dict(self.doc.get("heuristic") or {})

    @property
    def gain_s(self) -> Optional[float]:
        """Heuristic minus optimal race time."""
        return self.doc.get("gain_s")

    def laps(self, plan: str = "optimal") -> List[PlanLap]:
        """The laps of ``optimal`` or ``heuristic``."""
        return _laps(self.doc.get(plan))  # type: ignore[return-value]

    def _optimal(self) -> Records:
        return _laps(self.doc.get("optimal"))

    def _heuristic(self) -> Records:
        return _laps(self.doc.get("heuristic"))

    def _comparison(self) -> Records:
        return list((self.doc.get("comparison") or {}).get("laps") or [])

    def _both(self) -> Records:
        heuristic = {r.get("lap"): r for r in self._heuristic()}
        rows = []
        for o in self._optimal():
            row: Dict[str, Any] = {"lap": o.get("lap"), "kind": o.get("kind")}
            row.update({f"optimal_{k}": v for k, v in o.items() if k not in ("lap", "kind")})
            h = heuristic.get(o.get("lap"), {})
            row.update({f"heuristic_{k}": v for k, v in h.items() if k not in ("lap", "kind")})
            rows.append(row)
        return rows

    _TABLES = {"optimal": (_optimal, "lap"), "heuristic": (_heuristic, "lap"),
               "comparison": (_comparison, "lap"), "both": (_both, "lap")}


@dataclass
class Sweep(StoredObject):
    """Race time against the fuel load (Fig. 13). Tables: ``points`` (the sweep's grid,
    default), ``refinement`` (the solves that refined the optimum), ``all`` (both, by fuel
    load)."""

    @property
    def optimal_fuel_load_kg(self) -> Optional[float]:
        return self.doc.get("optimal_fuel_load_kg")

    @property
    def optimal_race_time_s(self) -> Optional[float]:
        return self.doc.get("optimal_race_time_s")

    @property
    def points(self) -> List[SweepPoint]:
        return list(self.doc.get("points") or [])

    def _points(self) -> Records:
        return list(self.doc.get("points") or [])

    def _refinement(self) -> Records:
        return list(self.doc.get("refinement") or [])

    def _all(self) -> Records:
        rows = [dict(p, source="points") for p in self._points()]
        rows += [dict(p, source="refinement") for p in self._refinement()]
        return sorted(rows, key=lambda r: r.get("fuel_load_kg") or 0.0)

    _TABLES = {"points": (_points, None), "refinement": (_refinement, None), "all": (_all, None)}


@dataclass
class MpcStep(Tabular):
    """One MPC update (``pitwall mpc step``): the lap's ``targets`` and the plan of the laps
    left (table ``plan``, default)."""

    lap: int
    status: str
    targets: MpcTargets
    plan: Dict[str, Any]
    raw: Dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "MpcStep":
        return cls(lap=int(doc.get("lap") or 0), status=str(doc.get("status", "")),
                   targets=dict(doc.get("targets") or {}),  # type: ignore[arg-type]
                   plan=dict(doc.get("plan") or {}), raw=dict(doc))

    def _plan(self) -> Records:
        return _laps(self.plan)

    _TABLES = {"plan": (_plan, "lap")}


@dataclass
class MpcLap:
    """A lap posted to a session: the measurement and the step it gave."""

    lap: int
    measurement: Dict[str, Any]
    result: MpcStep

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "MpcLap":
        return cls(lap=int(doc.get("lap") or 0), measurement=dict(doc.get("measurement") or {}),
                   result=MpcStep.from_json(doc.get("result") or {}))

    def row(self) -> Dict[str, Any]:
        row: Dict[str, Any] = {"lap": self.lap}
        row.update({f"measured_{k}": v for k, v in self.measurement.items()
                    if k not in ("lap", "events")})
        row.update({f"target_{k}": v for k, v in dict(self.result.targets).items() if k != "lap"})
        row["status"] = self.result.status
        row["race_time_s"] = self.result.plan.get("race_time_s")
        return row


@dataclass
class MpcSession(StoredObject):
    """An MPC session (paper §VII): its race and current plan. ``step()`` posts a lap's
    measurement; ``laps()`` lists those posted. Table ``plan`` (default): the current plan's
    laps."""

    client: Optional["Client"] = field(default=None, repr=False, compare=False)

    @property
    def plan(self) -> Dict[str, Any]:
        """The current plan (the initial plan document, or the last step's plan)."""
        return dict(self.doc.get("plan") or {})

    def _plan(self) -> Records:
        plan = self.plan
        return _laps(plan.get("optimal") if "optimal" in plan else plan)

    _TABLES = {"plan": (_plan, "lap")}

    def step(self, lap: int, fuel_mj: float, battery_mj: float,
             events: Optional[Dict[str, Any]] = None) -> MpcStep:
        """Posts lap ``lap``'s measurement (fuel energy used since the start and the battery's
        energy now, MJ) and returns that lap's targets and the updated plan."""
        if self.client is None:
            raise RuntimeError("this session was not fetched through a Client")
        return self.client.post_mpc_lap(self.id, lap, fuel_mj, battery_mj, events)

    def laps(self) -> "RecordList[MpcLap]":
        """The laps posted so far, in lap order."""
        if self.client is None:
            raise RuntimeError("this session was not fetched through a Client")
        return self.client.list_mpc_laps(self.id)


@dataclass
class BatchItem:
    """An item of a batch: its state, result link, error and (when fetched alone and done)
    the plan or sweep."""

    n: int
    kind: str
    state: str
    result_url: Optional[str]
    error: Optional[Dict[str, Any]]
    object: Optional[StoredObject] = None

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "BatchItem":
        obj = doc.get("object")
        parsed: Optional[StoredObject] = None
        if isinstance(obj, dict):
            parsed = (Plan if obj.get("kind") == "plan" else Sweep).from_json(obj)
        return cls(n=int(doc.get("n") or 0), kind=str(doc.get("kind", "")),
                   state=str(doc.get("state", "")), result_url=doc.get("result_url"),
                   error=doc.get("error"), object=parsed)

    def row(self) -> Dict[str, Any]:
        return {"n": self.n, "kind": self.kind, "state": self.state,
                "result_url": self.result_url,
                "error": (self.error or {}).get("detail") if self.error else None}


@dataclass
class Batch(StoredObject):
    """A batch of plans and sweeps; table ``items`` (default)."""

    @property
    def items(self) -> List[BatchItem]:
        return [BatchItem.from_json(i) for i in self.raw.get("items") or []]

    @property
    def job(self) -> Optional[Job]:
        job = self.raw.get("job")
        return Job.from_json(job) if isinstance(job, dict) else None

    def _items(self) -> Records:
        return [i.row() for i in self.items]

    _TABLES = {"items": (_items, "n")}


@dataclass
class CarFit(StoredObject):
    """A car fit (docs/car-fit.md): pending (``progress``), ready (the report, the fitted car in
    ``car``) or failed. Tables: ``parameters`` (start, step 1, fitted, standard error; default),
    ``laps`` (per measured lap, the start and fitted car against it), ``trace`` (measured and
    model speed along the first lap)."""

    @property
    def car(self) -> Optional[Dict[str, Any]]:
        """The fitted car (a data/cars document), once ready."""
        return self.doc.get("car")

    @property
    def converged(self) -> Optional[bool]:
        return self.doc.get("converged")

    def _parameters(self) -> Records:
        return list(self.doc.get("parameters") or [])

    def _laps(self) -> Records:
        rows = []
        for lap in self.doc.get("laps") or []:
            row: Dict[str, Any] = {"lap": lap.get("lap"), "name": lap.get("name")}
            row.update(flatten(lap.get("conditions") or {}, "", skip=("lap", "name")))
            for which in ("start", "fitted"):
                row.update(flatten(lap.get(which) or {}, which + "_", skip=("corners", "trace")))
            rows.append(row)
        return rows

    def _trace(self) -> Records:
        laps = self.doc.get("laps") or []
        if not laps:
            return []
        return columns_to_records((laps[0].get("fitted") or {}).get("trace") or {})

    _TABLES = {"parameters": (_parameters, "name"), "laps": (_laps, "lap"),
               "trace": (_trace, None)}


@dataclass
class DirectRace(StoredObject):
    """A full-race solve (docs/race-direct.md) against Problem 1 on the maps. Tables: ``direct``
    (the full-race NLP's laps, default), ``problem1`` (the plan on the maps), ``resolved`` (that
    plan re-solved lap by lap, with post_evaluate) and ``comparison`` (per-lap differences)."""

    @property
    def direct(self) -> Dict[str, Any]:
        return dict(self.doc.get("direct") or {})

    def _direct(self) -> Records:
        return _laps(self.doc.get("direct"))

    def _problem1(self) -> Records:
        return _laps(self.doc.get("problem1"))

    def _resolved(self) -> Records:
        return _laps(self.doc.get("problem1_resolved"))

    def _comparison(self) -> Records:
        return list((self.doc.get("comparison") or {}).get("laps") or [])

    _TABLES = {"direct": (_direct, "lap"), "problem1": (_problem1, "lap"),
               "resolved": (_resolved, "lap"), "comparison": (_comparison, "lap")}


@dataclass
class CatalogEntry:
    """An entry of ``GET /v1/tracks``, ``/v1/cars`` or ``/v1/regulations``."""

    id: str
    name: str
    builtin: bool
    raw: Dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "CatalogEntry":
        return cls(id=doc["id"], name=doc.get("name", ""), builtin=bool(doc.get("builtin")),
                   raw=dict(doc))

    def row(self) -> Dict[str, Any]:
        return dict(self.raw)
