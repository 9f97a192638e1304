"""The safety layer: the same for every vehicle, sim or real, between the mission loop and the vehicle.

- odometry: the newest state estimate is older than ``odometry_max_age_s`` (0.3 s) -> hold (the autopilot's own
  hold where it has one: our state is stale, so setpoints computed from it mean nothing); resume once it has been
  fresh for ``resume_after_s``; still stale after ``link_lost_land_s``: land, the flight ends ``odometry_lost``.
- link: nothing heard from the vehicle for ``link_timeout_s`` (1 s) -> hold; back within ``link_lost_land_s``:
  resume; otherwise land, the flight ends ``link_lost``.
- geofence: a command that would cross the fence (the map's bounds less a margin, and a ceiling) within
  ``geofence_lookahead_s`` has its outward part refused (the drone stops at the fence); more than 0.1 m outside
  the fence: hold at the nearest point inside, resume once back.
- operator: the emergency stop disarms at once; the flight ends ``emergency_stop``.

Every action is a ``SafetyEvent`` the loop puts in telemetry, the event log and the flight record. Actions the
autopilot must acknowledge run on a worker thread, so a dead link never stalls the loop.
"""

from __future__ import annotations

import logging
import math
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import asdict, dataclass

import numpy as np

from .base import VehicleError, VehicleState, VehicleStatus

log = logging.getLogger(__name__)
# refused velocities arrive at the fence, and the flight controller's lag carries a few centimetres past it:
# only beyond this is the drone outside (and held)
OUTSIDE_TOLERANCE_M = 0.1


@dataclass
class SafetyEvent:
    t: float  # the vehicle's time
    action: str  # hold | resume | land | refuse | end | emergency_stop | note
    cause: str  # odometry | link | geofence | operator | camera
    reason: str
    outcome: str | None = None  # with action "end": the flight's outcome

    def as_dict(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v is not None}


@dataclass(frozen=True)
class Geofence:
    """An axis-aligned box the drone's centre must stay in (world frame); hi[2] is the ceiling."""

    lo: np.ndarray
    hi: np.ndarray

    @classmethod
    def from_bounds(cls, lo, hi, margin_m: float, ceiling_m: float | None = None) -> Geofence:
        lo = np.asarray(lo, dtype=float) + margin_m
        hi = np.asarray(hi, dtype=float) - margin_m
        lo[2] = -np.inf  # no floor to the fence: the floor is the ground, and landing must stay possible
        thin = hi[:2] <= lo[:2]  # a map thinner than twice the margin does not bound that axis
        lo[:2][thin], hi[:2][thin] = -np.inf, np.inf
        if ceiling_m is not None:
            hi[2] = min(hi[2], float(ceiling_m))
        if np.any(hi <= lo):
            raise ValueError(
                f"the geofence is empty: the map's bounds less the {margin_m:.2f} m margin (and the ceiling) "
                f"leave {_fmt(lo)} .. {_fmt(hi)}"
            )
        return cls(lo=lo, hi=hi)

    def contains(self, p, tolerance_m: float = 0.0) -> bool:
        p = np.asarray(p, dtype=float)
        return bool(np.all(p >= self.lo - tolerance_m - 1e-9) and np.all(p <= self.hi + tolerance_m + 1e-9))

    def clip(self, p) -> np.ndarray:
        return np.minimum(np.maximum(np.asarray(p, dtype=float), self.lo), self.hi)

    def why_outside(self, p) -> str:
        """What is wrong with p, in words (empty when inside)."""
        p = np.asarray(p, dtype=float)
        for i, axis in enumerate("xyz"):
            if p[i] > self.hi[i] + 1e-9:
                if i == 2:
                    return f"altitude {p[2]:.2f} m is above the ceiling {self.hi[2]:.2f} m"
                return f"{axis} = {p[i]:.2f} m is beyond the fence at {self.hi[i]:.2f} m"
            if p[i] < self.lo[i] - 1e-9:
                if i == 2:
                    return f"altitude {p[2]:.2f} m is below the fence's floor {self.lo[2]:.2f} m"
                return f"{axis} = {p[i]:.2f} m is beyond the fence at {self.lo[i]:.2f} m"
        return ""

    def limit_velocity(self, p, v_world, lookahead_s: float) -> tuple[np.ndarray, str]:
        """The velocity with its outward part cut so that p + v t stays inside for t <= lookahead_s (it
        slows to a stop at the fence), and the reason when something was cut."""
        p = np.asarray(p, dtype=float)
        v = np.array(v_world, dtype=float)
        why = ""
        for i, axis in enumerate("xyz"):
            room_hi = max(0.0, self.hi[i] - p[i]) / lookahead_s
            room_lo = min(0.0, self.lo[i] - p[i]) / lookahead_s
            if v[i] > room_hi + 1e-9:
                v[i] = room_hi
                why = why or (
                    f"climb refused at the ceiling {self.hi[2]:.2f} m"
                    if i == 2
                    else f"motion in +{axis} refused at the fence {axis} = {self.hi[i]:.2f} m"
                )
            elif v[i] < room_lo - 1e-9:
                v[i] = room_lo
                why = why or (
                    f"descent refused at the fence's floor {self.lo[2]:.2f} m"
                    if i == 2
                    else f"motion in -{axis} refused at the fence {axis} = {self.lo[i]:.2f} m"
                )
        return v, why

    def as_dict(self) -> dict:
        def side(a):
            return [round(float(x), 3) if np.isfinite(x) else None for x in a]

        return {"lo": side(self.lo), "hi": side(self.hi)}


def _fmt(p) -> str:
    return "(" + ", ".join(f"{float(x):.2f}" for x in p) + ")"


def heading_to_world(v_b, yaw: float) -> np.ndarray:
    """Our heading-frame velocity (x forward along yaw, y left, z up) -> world."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v_b[0] - s * v_b[1], s * v_b[0] + c * v_b[1], v_b[2]])


def world_to_heading(v_w, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v_w[0] + s * v_w[1], -s * v_w[0] + c * v_w[1], v_w[2]])


class SafetyLayer:
    """Wraps any Vehicle (it is one itself); the loop calls ``assess(st)`` at its PID rate and acts on the events."""

    def __init__(self, vehicle, cfg, fence: Geofence | None = None, clock=time.monotonic):
        self.vehicle = vehicle
        self.cfg = cfg
        self.fence = fence
        self._now = clock
        self.events: list[SafetyEvent] = []
        self._new: list[SafetyEvent] = []
        self._active: dict[str, float] = {}  # cause -> monotonic time it began
        self._clear_since: float | None = None  # all causes gone since
        self._holding = False  # we told the loop to hold
        self._autopilot_held = False  # we asked the autopilot for its hold (to leave it again on resume)
        self._ended: str | None = None
        self._fence_refusing_since: float | None = None
        self._last_fence_refusal = -1e9
        self._last: VehicleState | None = None
        self._pool: ThreadPoolExecutor | None = None
        self._pending: list[tuple[str, str, Future]] = []

    # --- the Vehicle protocol ------------------------------------------------------------------

    def state(self) -> VehicleState:
        st = self.vehicle.state()
        self._last = st
        return st

    def command(self, v_body: np.ndarray, yaw_rate: float) -> None:
        st = self._last
        if self.fence is not None and st is not None:
            v_w = heading_to_world(v_body, st.yaw)
            v_lim, why = self.fence.limit_velocity(st.p, v_w, self.cfg.geofence_lookahead_s)
            now = self._now()
            if why:
                if now - self._last_fence_refusal > 2.0:  # once per episode, not at 50 Hz
                    self._emit(st.t, "refuse", "geofence", why)
                self._last_fence_refusal = now
                v_body = world_to_heading(v_lim, st.yaw)
        self.vehicle.command(v_body, yaw_rate)

    def advance(self, dt: float) -> None:
        self.vehicle.advance(dt)

    def collided(self) -> bool:
        return self.vehicle.collided()

    def status(self) -> VehicleStatus:
        return self.vehicle.status()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)
        self.vehicle.close()

    def __getattr__(self, name):  # render_fpv, contact_geom, restart_clock, ...: what the vehicle has
        if name == "vehicle":
            raise AttributeError(name)
        return getattr(self.vehicle, name)

    # --- operator actions, checked -------------------------------------------------------------

    def arm(self) -> None:
        self._real("arm").arm()

    def takeoff(self, z_m: float) -> None:
        v = self._real("take off")
        if self.fence is not None:
            st = self._last or self.vehicle.state()
            target = np.array([st.p[0], st.p[1], float(z_m)])
            why = self.fence.why_outside(target)
            if why:
                self._emit(st.t, "refuse", "geofence", f"take-off to {z_m:.2f} m refused: {why}")
                raise VehicleError(f"take-off to {z_m:.2f} m refused by the geofence: {why}")
        v.takeoff(z_m)

    def hold(self) -> None:
        self._real("hold").hold()

    def land(self) -> None:
        self._real("land").land()

    def emergency_stop(self) -> None:
        v = self._real("stop the motors of")
        t = self._last.t if self._last is not None else 0.0
        self._emit(t, "emergency_stop", "operator", "emergency stop: motors disarmed by the operator")
        v.emergency_stop()
        self._ended = "emergency_stop"
        self._emit(t, "end", "operator", "the flight ends: emergency stop", outcome="emergency_stop")

    def _real(self, what: str):
        if not hasattr(self.vehicle, "arm"):
            kind = self.vehicle.status().kind
            raise VehicleError(f"cannot {what} the {kind} vehicle: it has no autopilot (it starts in the air)")
        return self.vehicle

    # --- the checks, at the loop's PID rate ----------------------------------------------------

    def assess(self, st: VehicleState) -> list[SafetyEvent]:
        """Check link, odometry and the fence; return the events since the last call (the loop acts on them)."""
        self._last = st
        self._collect()
        if self._ended is not None:
            return self._drain()
        c = self.cfg
        status = self.vehicle.status()
        now = self._now()
        causes: dict[str, str] = {}
        if not status.link_ok:
            age = status.heartbeat_age_s
            causes["link"] = "link lost: nothing heard from the vehicle for " + (
                f"{age:.1f} s" if age is not None else f"over {c.link_timeout_s:.1f} s"
            )
        elif status.odometry_age_s is not None and status.odometry_age_s > c.odometry_max_age_s:
            causes["odometry"] = f"odometry stale: the newest state is {status.odometry_age_s:.2f} s old"
        if self.fence is not None and not self.fence.contains(st.p, OUTSIDE_TOLERANCE_M):
            causes["geofence"] = "outside the geofence: " + self.fence.why_outside(st.p)
        for cause, reason in causes.items():
            if cause not in self._active:
                self._active[cause] = now
                self._begin(st, cause, reason)
        for cause in [k for k in self._active if k not in causes]:
            del self._active[cause]
            self._emit(st.t, "note", cause, f"{cause}: back to normal")
        if causes:
            self._clear_since = None
            for cause in ("link", "odometry"):
                if cause in self._active and now - self._active[cause] >= c.link_lost_land_s:
                    self._give_up(st, cause, causes[cause])
                    break
        elif self._holding:
            if self._clear_since is None:
                self._clear_since = now
            if now - self._clear_since >= c.resume_after_s:
                self._resume(st)
        return self._drain()

    def _begin(self, st: VehicleState, cause: str, reason: str) -> None:
        if cause == "geofence":
            hold_at = self.fence.clip(st.p)
            self._emit(st.t, "hold", cause, f"{reason}; holding at {_fmt(hold_at)}")
        elif cause == "odometry" and hasattr(self.vehicle, "hold"):
            self._emit(st.t, "hold", cause, f"{reason}; the autopilot holds position")
            self._autopilot_held = True
            self._background("hold", cause, self.vehicle.hold)
        else:
            land_in = self.cfg.link_lost_land_s
            self._emit(st.t, "hold", cause, f"{reason}; holding, landing in {land_in:.1f} s unless it recovers")
        self._holding = True

    def _resume(self, st: VehicleState) -> None:
        self._holding = False
        self._clear_since = None
        if self._autopilot_held and hasattr(self.vehicle, "resume"):
            self._autopilot_held = False
            self._background("resume", "odometry", self.vehicle.resume)
        self._emit(st.t, "resume", "safety", "the cause has cleared: flying on")

    def _give_up(self, st: VehicleState, cause: str, reason: str) -> None:
        outcome = f"{cause}_lost"
        self._emit(st.t, "land", cause, f"{reason} for {self.cfg.link_lost_land_s:.1f} s: landing")
        if hasattr(self.vehicle, "land"):
            self._background("land", cause, self.vehicle.land)
        self._ended = outcome
        self._emit(st.t, "end", cause, f"the flight ends: {reason}", outcome=outcome)

    def hold_point(self, st: VehicleState) -> np.ndarray:
        """Where the loop should hold for a safety hold: inside the fence."""
        return self.fence.clip(st.p) if self.fence is not None else st.p.copy()

    def reset(self) -> None:
        """A new mission: no cause active, no hold of ours, not ended (the event log is kept)."""
        self._active.clear()
        self._clear_since = None
        self._holding = False
        self._autopilot_held = False
        self._ended = None

    # --- plumbing --------------------------------------------------------------------------------

    def _emit(self, t: float, action: str, cause: str, reason: str, outcome: str | None = None) -> None:
        ev = SafetyEvent(t=round(float(t), 3), action=action, cause=cause, reason=reason, outcome=outcome)
        self.events.append(ev)
        self._new.append(ev)
        log.warning("safety: %s (%s): %s", action, cause, reason)

    def note(self, t: float, cause: str, reason: str) -> None:
        """An event from elsewhere (the camera stream) that belongs in the same log."""
        self._emit(t, "note", cause, reason)

    def _drain(self) -> list[SafetyEvent]:
        out, self._new = self._new, []
        return out

    def _background(self, what: str, cause: str, fn) -> None:
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="safety")
        self._pending.append((what, cause, self._pool.submit(fn)))

    def _collect(self) -> None:
        """Report how the autopilot took the actions sent in the background."""
        t = self._last.t if self._last is not None else 0.0
        still = []
        for what, cause, fut in self._pending:
            if not fut.done():
                still.append((what, cause, fut))
                continue
            try:
                fut.result()
            except Exception as e:
                self._emit(t, "note", cause, f"the autopilot did not take the {what}: {e}")
            else:
                self._emit(t, "note", cause, f"the autopilot took the {what}")
        self._pending = still

    @property
    def ended(self) -> str | None:
        return self._ended

    def summary(self) -> dict:
        """The telemetry's ``safety`` object."""
        if self._ended is not None:
            state = "ended"
        elif self._holding:
            state = "holding"
        else:
            state = "ok"
        last = self.events[-1] if self.events else None
        return {
            "state": state,
            "causes": sorted(self._active),
            "reason": last.reason if last is not None and state != "ok" else "",
            "events": [e.as_dict() for e in self.events[-5:]],
            "geofence": self.fence.as_dict() if self.fence is not None else None,
        }
