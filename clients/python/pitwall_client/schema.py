"""The request bodies and result records of the service, as TypedDicts (openapi.yaml's
components). Request members are all optional here: the service fills in its defaults and
refuses a bad value with a 400 naming the member's JSON pointer and the limit, so a client
repeats none of its rules. A body is the JSON ``pitwall ... --format json`` requests use."""

from __future__ import annotations

import sys
from typing import Any, Dict, List, Optional, Union

if sys.version_info >= (3, 8):
    from typing import TypedDict
else:  # pragma: no cover
    TypedDict = dict

NameOrId = str
"""A built-in name (``bahrain``, ``f1-2021``) or the id of a stored object."""


class RaceMaps(TypedDict, total=False):
    normal: NameOrId
    in_lap: NameOrId
    out_lap: NameOrId
    safety_car: NameOrId
    overtake: NameOrId


class RaceBase(TypedDict, total=False):
    """The race definition of plans, sweeps, MPC sessions and full-race solves."""

    track: NameOrId
    car: NameOrId
    regulations: NameOrId
    grid: NameOrId
    step_m: float
    laps: int
    fuel_kg: float
    battery_init_mj: float
    final_battery_min_mj: float
    final_fuel_min_kg: float
    maps: RaceMaps


class PlanRequest(RaceBase, total=False):
    """``POST /v1/plans`` (``pitwall plan``)."""

    pit_laps: List[int]
    post_evaluate: bool
    heuristic: str


class SweepRequest(RaceBase, total=False):
    """``POST /v1/sweeps`` (``pitwall sweep``)."""

    pit_laps: List[int]
    from_kg: float
    to_kg: float
    points: int
    refine: bool
    refine_tolerance_kg: float


class MpcSessionRequest(RaceBase, total=False):
    """``POST /v1/mpc/sessions``: the race an MPC session controls."""

    pit_laps: List[int]


class DirectRaceRequest(RaceBase, total=False):
    """``POST /v1/races/direct`` (``pitwall race direct``)."""

    direct_step_m: float
    time_limit_s: float
    post_evaluate: bool
    mass_model: str
    pit_laps: List[int]


class LapRequest(TypedDict, total=False):
    """``POST /v1/laps`` (``pitwall lap``); omitted lap parameters take their nominal values."""

    track: NameOrId
    car: Union[NameOrId, Dict[str, Any]]
    regulations: Union[NameOrId, Dict[str, Any]]
    method: str
    step_m: float
    fuel_mj: Union[float, str, None]
    battery_mj: Optional[float]
    mass_kg: Optional[float]
    battery_init_mj: Optional[float]
    variant: str
    laps: Optional[int]
    time_limit_s: Optional[float]
    compare: Optional[Dict[str, Any]]
    overtake: bool
    trajectory_table: bool
    samples: int


class AdaptiveMapBuild(TypedDict, total=False):
    """``adaptive`` of a map request (``pitwall map build --adaptive``): stop at an estimated
    held-out rmse of ``target_rmse_s`` (0 < s <= 10, default 0.03) or after ``max_solves``
    points (1..100000, default 420); ``validation_grid`` a built-in grid both the adaptive and
    the grid map are measured on (default ``validation``; None for no validation)."""

    target_rmse_s: float
    max_solves: int
    validation_grid: Optional[str]


class MapRequest(TypedDict, total=False):
    """``POST /v1/maps`` (``pitwall map build``); ``grid`` is a name or a grid inline; with
    ``adaptive``, the adaptive build in the grid's box."""

    track: NameOrId
    car: NameOrId
    regulations: NameOrId
    grid: Union[NameOrId, Dict[str, Any]]
    variant: str
    step_m: float
    adaptive: Optional[AdaptiveMapBuild]


class MapPoint(TypedDict):
    """A point of ``POST /v1/maps/{id}/eval``."""

    fuel_mj: float
    battery_mj: float
    mass_kg: float
    battery_init_mj: float


class RaceEvents(TypedDict, total=False):
    """Events known so far in an MPC session (energies in MJ)."""

    pit_stops: List[Dict[str, int]]
    safety_cars: List[Dict[str, int]]
    overtakes: List[Dict[str, int]]
    forced: List[Dict[str, float]]


class BatchItemRequest(TypedDict):
    """One item of ``POST /v1/batches``: ``kind`` ``plan`` or ``sweep`` and its request."""

    kind: str
    request: Dict[str, Any]


class CarFitLap(TypedDict, total=False):
    name: str
    telemetry_csv: str
    mass_kg: float
    battery_mj: float
    battery_init_mj: float
    overtake: bool


class CarFitRequest(TypedDict, total=False):
    """``POST /v1/cars/fits`` (``pitwall car fit``): telemetry travels inline as CSV text."""

    track: str
    car: str
    regulations: str
    laps: List[CarFitLap]
    straight_mode_zones: str
    fit: List[str]
    name: str
    step_m: float
    nlp: bool
    time_limit_s: float


# ---- Result records (rows of the tables ``to_dataframe()`` returns).


class PlanLap(TypedDict, total=False):
    """A lap of a race plan (``optimal.laps``, ``heuristic.laps``, an MPC step's plan)."""

    lap: int
    kind: str
    fuel_mj: float
    battery_mj: float
    battery_start_mj: float
    fuel_used_start_mj: float
    mass_kg: float
    fuel_kg: float
    lap_time_s: Optional[float]
    nominal_s: Optional[float]
    battery_correction_s: Optional[float]
    forced: bool
    in_range: bool


class SweepPoint(TypedDict, total=False):
    """A point of a fuel-load sweep (Fig. 13)."""

    fuel_load_kg: float
    status: str
    race_time_s: Optional[float]
    vs_optimum_s: Optional[float]
    vs_optimum_pct: Optional[float]
    iterations: int
    wall_time_s: float


class MpcTargets(TypedDict):
    """An MPC step's allocation for the lap."""

    lap: int
    fuel_mj: float
    battery_mj: float
    fuel_kg: float
