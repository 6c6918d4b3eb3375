"""A Python client of the Pitwall service (``pitwall serve``; the API is openapi.yaml).

Standard library only; pandas is imported by ``to_dataframe()`` alone::

    from pitwall_client import Client
    c = Client("http://127.0.0.1:8080", token="...")
    plan = c.create_plan(track="bahrain", laps=57)
    plan.to_dataframe()            # the optimal plan, lap by lap
"""

from ._version import __version__
from .client import Client, Response, retry_after_seconds
from .errors import FieldError, JobFailed, PitwallError
from .models import (Accepted, Batch, BatchItem, CarFit, CatalogEntry, CatalogObject, DirectRace,
                     Job, JobEvent, Lap, Map, MapEval, MpcLap, MpcSession, MpcStep, Plan,
                     RecordList, StoredObject, Sweep, Tabular)
from .sse import SseEvent, SseParser, iter_events

__all__ = [
    "__version__", "Client", "Response", "retry_after_seconds", "FieldError", "JobFailed",
    "PitwallError", "Accepted", "Batch", "BatchItem", "CarFit", "CatalogEntry", "CatalogObject",
    "DirectRace", "Job", "JobEvent", "Lap", "Map", "MapEval", "MpcLap", "MpcSession", "MpcStep",
    "Plan", "RecordList", "StoredObject", "Sweep", "Tabular", "SseEvent", "SseParser",
    "iter_events",
]
