"""A parser of server-sent events (text/event-stream, the HTML Living Standard's rules), on
the standard library: the service streams a job's progress this way
(``GET /v1/jobs/{id}/events``: ``progress`` events, then one ``done``)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable, Iterator, List, Optional, Union


@dataclass(frozen=True)
class SseEvent:
    """One dispatched event: its name (``message`` when the stream gave none), its data (the
    ``data`` lines joined by newlines), its ``id`` and ``retry`` (ms) when given."""

    event: str
    data: str
    id: Optional[str] = None
    retry_ms: Optional[int] = None


class SseParser:
    """Incremental: feed it one line at a time (bytes or str, with or without its line end);
    it returns the event a blank line completes, else None. Comments (``: keep-alive``) and
    unknown fields are ignored; an event without data lines is not dispatched."""

    def __init__(self) -> None:
        self._event = ""
        self._data: List[str] = []
        self._id: Optional[str] = None
        self._retry: Optional[int] = None

    def feed(self, line: Union[bytes, str]) -> Optional[SseEvent]:
        if isinstance(line, bytes):
            line = line.decode("utf-8", "replace")
        line = line.rstrip("\r\n")
        if line == "":
            return self._dispatch()
        if line.startswith(":"):
            return None
        name, sep, value = line.partition(":")
        if sep and value.startswith(" "):
            value = value[1:]
        if name == "event":
            self._event = value
        elif name == "data":
            self._data.append(value)
        elif name == "id" and "\0" not in value:
            self._id = value
        elif name == "retry" and value.isdigit():
            self._retry = int(value)
        return None

    def _dispatch(self) -> Optional[SseEvent]:
        if not self._data:
            self._event = ""
            return None
        ev = SseEvent(self._event or "message", "\n".join(self._data), self._id, self._retry)
        self._event, self._data = "", []
        return ev

    def close(self) -> Optional[SseEvent]:
        """The end of the stream. Per the standard an unterminated event is dropped."""
        self._event, self._data = "", []
        return None


_LINE = re.compile(r"[^\r\n]*(?:\r\n|\r|\n)|[^\r\n]+$")


def iter_events(lines: Iterable[Union[bytes, str]]) -> Iterator[SseEvent]:
    """The events of a stream of lines, e.g. an HTTP response iterated line by line. A text
    that holds several lines per item (a whole body) is split first."""
    parser = SseParser()
    for chunk in lines:
        if isinstance(chunk, bytes):
            chunk = chunk.decode("utf-8", "replace")
        # Only CR, LF and CRLF end a line here (str.splitlines would also split on U+2028).
        for part in _LINE.findall(chunk):
            ev = parser.feed(part)
            if ev is not None:
                yield ev
    parser.close()
