"""Errors of the Pitwall service, as the exceptions a client raises.

Every error the service answers is an RFC 9457 problem document (application/problem+json):
``{type, title, status, detail, errors?, errors_total?}``, each of ``errors`` naming the JSON
pointer of a bad member of the request body and the limit it broke (docs/service.md, Errors).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional

PROBLEM_TYPE_PREFIX = "https://pitwall.dev/problems/"


@dataclass(frozen=True)
class FieldError:
    """One bad member of a request: ``path`` is its JSON pointer in the request body
    (``/fuel_kg``, ``/items/2/request/laps``; "" when not in the body), ``field`` the name the
    use case gave it, ``limit`` the limit it broke (for ``infeasible``, the least feasible
    value)."""

    path: str
    message: str
    field: Optional[str] = None
    limit: Optional[str] = None

    @classmethod
    def from_json(cls, doc: Mapping[str, Any]) -> "FieldError":
        return cls(path=str(doc.get("path", "")), message=str(doc.get("message", "")),
                   field=doc.get("field"), limit=doc.get("limit"))


class PitwallError(Exception):
    """An error answer of the service, carrying the fields of its problem document.

    ``status`` is the HTTP status, ``type`` the problem type URI (``slug`` its last part:
    ``invalid-field``, ``infeasible``, ``overloaded``, ...), ``errors`` the field problems and
    ``pointers`` their JSON pointers. ``retry_after_s`` is the ``Retry-After`` the answer
    carried, if any. An answer that is not a problem document (a proxy's page) still raises
    this, with the reason phrase as ``title`` and the start of the body as ``detail``.
    """

    def __init__(self, status: int, title: str, detail: str = "", *,
                 type: Optional[str] = None, errors: Optional[List[FieldError]] = None,
                 errors_total: Optional[int] = None, retry_after_s: Optional[float] = None,
                 method: Optional[str] = None, url: Optional[str] = None,
                 document: Optional[Dict[str, Any]] = None) -> None:
        self.status = status
        self.title = title
        self.detail = detail
        self.type = type
        self.errors: List[FieldError] = list(errors or [])
        self.errors_total = errors_total
        self.retry_after_s = retry_after_s
        self.method = method
        self.url = url
        self.document = document
        super().__init__(str(self))

    @classmethod
    def from_problem(cls, doc: Mapping[str, Any], **kwargs: Any) -> "PitwallError":
        """The exception of a problem document (an error answer or a failed job's ``error``)."""
        errors = [FieldError.from_json(e) for e in doc.get("errors") or [] if isinstance(e, dict)]
        return cls(int(doc.get("status") or 0), str(doc.get("title", "")),
                   str(doc.get("detail", "")), type=doc.get("type"), errors=errors,
                   errors_total=doc.get("errors_total"), document=dict(doc), **kwargs)

    @property
    def slug(self) -> Optional[str]:
        """The problem type's short name, e.g. ``invalid-field``."""
        if self.type and self.type.startswith(PROBLEM_TYPE_PREFIX):
            return self.type[len(PROBLEM_TYPE_PREFIX):]
        return None

    @property
    def pointers(self) -> List[str]:
        """The JSON pointers of the bad members, in the order the service listed them."""
        return [e.path for e in self.errors]

    def __str__(self) -> str:
        head = f"{self.status} {self.title}" if self.status else self.title
        if self.method and self.url:
            head = f"{self.method} {self.url}: {head}"
        if self.detail:
            head += f": {self.detail}"
        for e in self.errors:
            head += f"\n  {e.path or '(request)'}: {e.message}"
            if e.limit:
                head += f" (limit: {e.limit})"
        if self.errors_total and self.errors_total > len(self.errors):
            head += f"\n  ... {self.errors_total - len(self.errors)} more"
        return head


class JobFailed(PitwallError):
    """A durable job (map build, post-evaluation, batch, car fit, full-race solve) that ended
    ``failed`` or ``cancelled``; ``job`` is its last state, the other fields its error."""

    def __init__(self, job: Any, *args: Any, **kwargs: Any) -> None:
        self.job = job
        super().__init__(*args, **kwargs)

    @classmethod
    def of(cls, job: Any) -> "JobFailed":
        doc = job.error if isinstance(job.error, dict) else None
        if doc:
            errors = [FieldError.from_json(e) for e in doc.get("errors") or []
                      if isinstance(e, dict)]
            return cls(job, int(doc.get("status") or 0), str(doc.get("title", "")),
                       str(doc.get("detail", "")), type=doc.get("type"), errors=errors,
                       errors_total=doc.get("errors_total"), document=dict(doc))
        return cls(job, 0, f"the {job.kind} job {job.id} ended {job.state}")
