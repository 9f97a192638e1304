"""The console's event list: one ring buffer that every source writes one kind of entry into
(messages.ConsoleEvent: source, kind, level, text, who), and the page reads with GET /api/events?after=SEQ.

Sources: ``operator`` (every command, refused ones too, with the client that sent it), ``mode`` (what is
flown and who chose it), ``flight`` (state changes, the outcome), ``selector`` (answers, failures, an
instruction that fits no mode), ``safety`` (the safety layer's actions), ``tuning`` (parameter edits),
``loop`` (a fault) and ``planner`` (the progress watch: stalls, recoveries, fallback routes). Another source
calls ``emit`` with its own name; nothing else needs to change.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from contextvars import ContextVar

from ..messages import ConsoleEvent, FlightTelemetry

# who sends the command being handled: set per request by the server (the page says so in X-Operator)
operator_client: ContextVar[str | None] = ContextVar("operator_client", default=None)


class EventLog:
    """Thread-safe ring buffer of ConsoleEvent; ``seq`` only grows, so a reader asks for what is newer."""

    def __init__(self, capacity: int = 500):
        self._events: deque[ConsoleEvent] = deque(maxlen=capacity)
        self._lock = threading.Lock()
        self._seq = 0

    @property
    def last_seq(self) -> int:
        return self._seq

    def emit(
        self, t: float | None, source: str, kind: str, text: str, level: str = "info", who: str | None = None
    ) -> ConsoleEvent:
        with self._lock:
            self._seq += 1
            ev = ConsoleEvent(
                seq=self._seq,
                t=None if t is None else round(float(t), 3),
                wall_time=round(time.time(), 3),
                source=source,
                kind=kind,
                level=level,
                text=text[:500],
                who=who,
            )
            self._events.append(ev)
        return ev

    def since(self, after: int = 0, limit: int = 200) -> list[ConsoleEvent]:
        with self._lock:
            newer = [e for e in self._events if e.seq > after]
        return newer[-limit:]


class TelemetryWatch:
    """Turns the loop's telemetry into events where it changes: the mode flown (and who chose it) and the flight
    state. Watching the published telemetry, rather than every place that sets a state, misses nothing the
    page could have seen and adds nothing to the loop."""

    def __init__(self, log: EventLog):
        self.log = log
        self._last: tuple | None = None

    def reset(self) -> None:
        self._last = None

    def see(self, tel: FlightTelemetry) -> None:
        now = (tel.mode, tel.mode_source, tel.flight_state)
        last = self._last
        self._last = now
        if last is None:
            return
        if now[:2] != last[:2]:
            why = f": {tel.mode_reason}" if tel.mode_reason else ""
            self.log.emit(tel.t, "mode", tel.mode_source, f"mode {tel.mode}{why}")
        if now[2] != last[2]:
            state = tel.flight_state
            level = "error" if state in ("fault", "collision") else "warning" if state == "holding" else "info"
            extra = ""
            if state == "holding" and tel.hold_reason:
                extra = f": {tel.hold_reason}"
            elif state == "fault" and tel.fault_reason:
                extra = f": {tel.fault_reason}"
            self.log.emit(tel.t, "flight", state, f"flight state {state}{extra}", level)
