"""The mission loop: physics 500 Hz (inside the vehicle), PID 50 Hz, MPPI 20 Hz, on one Clock.

The loop advances in slices of the greatest common period of the rates; at each slice it runs what
is due. The planner always plans every registered mode; the tracker follows the selected one.
"""

from __future__ import annotations

import copy
import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..config import Settings
from ..control.pid import PidTracker, Reference
from ..messages import FlightTelemetry, SelectorTelemetry
from ..modes import MODES
from ..planning.progress import ProgressWatch, recovery_path
from ..planning.result import PlanResult
from ..vehicle.base import Vehicle, VehicleState
from ..world.esdf import Esdf
from ..world.landing import landing_reference, plan_landing
from ..world.scene import Scene
from .clock import SimClock
from .events import EventLog
from .recording import NullRecorder

if TYPE_CHECKING:  # the planner's backend is chosen at run time (planning/backend.py)
    from ..planning.ensemble import MppiEnsemble


@dataclass
class TrackSample:
    t: float
    p: np.ndarray
    v: np.ndarray
    yaw: float
    mode: int


@dataclass
class FlightResult:
    outcome: str  # "goal" | "collision" | "timeout"
    track: list[TrackSample]
    planner_ms: list[float]
    contact: str | None = None
    modes: list[dict] = field(default_factory=list)  # timeline of selected modes: {t, key, source}
    decisions: list[dict] = field(default_factory=list)  # the selector log
    events: list[dict] = field(default_factory=list)  # progress watch: {t, kind: stall | recovered, mode, message}
    routes: list[dict] = field(default_factory=list)  # each mode's route: exists, fallback, reason, length
    # |v - the velocity the PID commanded one PID tick earlier| while flying: how the vehicle flies its commands
    velocity_error_mps: list[float] = field(default_factory=list)

    @property
    def reached_goal(self) -> bool:
        return self.outcome == "goal"

    @property
    def collided(self) -> bool:
        return self.outcome == "collision"


@dataclass
class MissionLoop:
    settings: Settings
    scene: Scene
    esdf: Esdf
    vehicle: Vehicle
    planner: MppiEnsemble
    mode: int = 0
    clock: object = field(default_factory=SimClock)
    grounding: object | None = None  # a GroundingScheduler: language-conditioned flight
    query_planner: MppiEnsemble | None = None  # plans the candidates shown to the selector
    instructions: list = field(default_factory=list)  # [(t, text)] given to the selector at sim time t
    recorder: object = field(default_factory=NullRecorder)  # the flight record (runtime/recording.py)
    camera: object | None = None  # a streamed camera (grounding/stream.py); None: the vehicle renders its FPV
    # the console's one event list (the service passes its own): selector answers, safety actions, planner
    # stalls and recoveries, a fault
    event_log: EventLog = field(default_factory=EventLog)

    def __post_init__(self):
        s = self.settings
        self.tracker = PidTracker(s.control)
        dt_phys = s.physics.timestep_s
        self.pid_every = max(1, round(1.0 / (s.rates.pid_hz * dt_phys)))
        self.plan_every = max(1, round(1.0 / (s.rates.mppi_hz * dt_phys)))
        self.slice_steps = math.gcd(self.pid_every, self.plan_every)
        self.dt_phys = dt_phys
        self.step_count = 0
        self.plan: PlanResult | None = None
        self.plan_t = 0.0
        self.track: list[TrackSample] = []
        self.planner_ms: list[float] = []
        self.velocity_error_mps: list[float] = []
        self._v_cmd_world: np.ndarray | None = None
        self.outcome: str | None = None
        # "fixed" (fly --mode), "initial" (the default until the selector's first answer), "selector", "lock"
        self.mode_source = "fixed" if self.grounding is None else "initial"
        self.locked = False
        # with a selector the drone waits at the start for its first decision (paper: active time excludes it)
        self.flight_state = "flying" if self.grounding is None else "waiting"
        self.hold_point: np.ndarray | None = None
        self.hold_kind: str | None = None  # "operator" | "selector"
        self.hold_reason = ""
        self.enabled = [True] * len(MODES)  # modes on the selector's menu
        self.land_z = float(self.scene.bounds()[0][2]) + 0.15
        self.timeline: list[dict] = [{"t": 0.0, "key": MODES[self.mode].key, "source": self.mode_source}]
        self.mode_reason = "fly --mode: the mode given"
        if self.grounding is not None:
            self.mode_reason = "the default mode until the selector's first answer"
        self.fault_reason: str | None = None
        self._last_answer: tuple | None = None  # (outcome, key, locked) of the selector's last answer
        self._rtf_window: deque = deque()  # (wall monotonic, sim t) at PID ticks: the real-time factor
        self.safety = self.vehicle if hasattr(self.vehicle, "assess") else None  # vehicle/safety.py
        self._camera_stale = False
        # the progress watch (planning/progress.py): stalls and recoveries, and the flown mode's recovery
        pc = s.planning
        self.watch = ProgressWatch(self.planner.modes, pc.stall_s, pc.stall_progress_m, s.mission.goal_radius_m + 0.3)
        self.events: list[dict] = []  # this flight's planner events (its result's; each is in event_log too)
        self.recovery: dict | None = None  # {row, t0, reference} while the flown mode recovers
        self._routes_noted = False
        self.landing: Reference | None = None  # the descent (world/landing.py) while landing
        self.land_floor_z = self.land_z
        self._at_rest_since: float | None = None

    @property
    def row(self) -> int:
        return self.planner.modes.index(self.mode)

    def reference(self) -> Reference:
        if self.flight_state == "landing" and self.landing is not None:
            return self.landing
        if self.flight_state in ("waiting", "holding", "landing", "landed"):
            hover = np.concatenate([self.hold_point, [0.0, 0.0, 0.0], [self._hold_yaw]])
            return Reference(t0=0.0, times=np.array([0.0, 1e9]), states=np.stack([hover, hover]))
        if self.recovery is not None and self.recovery["row"] == self.row:
            return self.recovery["reference"]
        return Reference(t0=self.plan_t, times=self.plan.times, states=self.plan.states[self.row])

    # --- the progress watch -----------------------------------------------------------------------

    def route_info(self) -> list[dict]:
        rt = self.planner.route_tables
        return [] if rt is None else [r.info() for r in rt.routes]

    def _event(self, t: float, kind: str, mode: str, message: str, warn: bool) -> None:
        """A planner event: in the flight's result (eval counts them), its record (/log) and the event list."""
        self.events.append({"t": round(t, 3), "kind": kind, "mode": mode, "message": message})
        self.recorder.event(t, message, warn=warn)
        self.event_log.emit(t, "planner", kind, message, "warning" if warn else "info")

    def _watch(self, st: VehicleState) -> None:
        """Stalls and recoveries; a stalled mode's nominal restarts, the flown one descends its cost-to-go."""
        plan, pc = self.plan, self.settings.planning
        if not self._routes_noted:  # the modes whose route is a fallback, once, into the record and the events
            self._routes_noted = True
            for r in self.route_info():
                if r["fallback"]:
                    self._event(st.t, "fallback", r["key"], f"{r['key']} route fallback: {r['reason']}", True)
        flying = self.flight_state == "flying"
        for e in self.watch.update(st.t, plan.cost_to_go, plan.progress, self.row, flying):
            self._event(e.t, e.kind, e.mode, e.message, e.kind == "stall")
            row = [MODES[i].key for i in self.planner.modes].index(e.mode)
            if e.kind == "stall":
                self.planner.reset_mode(row)  # restart its nominal sequence from the bias alone
                rt = self.planner.route_tables
                if row == self.row and rt is not None and rt.routes[row].exists:
                    times, states = recovery_path(rt, row, st.p, st.yaw, pc.recover_speed_mps, pc.recover_s)
                    self.recovery = {"row": row, "t0": st.t, "reference": Reference(st.t, times, states)}
        if self.recovery is not None:
            if not flying or self.recovery["row"] != self.row or st.t - self.recovery["t0"] >= pc.recover_s:
                self.planner.reset_mode(self.recovery["row"])
                self.recovery = None
            else:  # the candidate shown for the flown mode is what it flies
                ref = self.recovery["reference"]
                plan.states[self.row] = np.array([ref.sample(st.t + tau) for tau in plan.times])
        plan.stalled = self.watch.stalled.copy()

    # --- mode changes -------------------------------------------------------------------------------

    def set_mode(self, index: int, source: str, t: float, reason: str = "") -> None:
        if index != self.mode or source != self.mode_source:
            self.timeline.append({"t": round(t, 3), "key": MODES[index].key, "source": source})
        self.mode, self.mode_source = index, source
        self.mode_reason = reason[:300]

    def fault(self, why: str) -> None:
        """The loop failed (an exception in a tick): the flight ends with outcome ``fault`` and the vehicle holds.
        A real vehicle goes into its autopilot's own hold; the sim is simply no longer stepped, so the drone stays
        exactly where it is. Never raises: it runs when something is already broken."""
        self.fault_reason = why[:500]
        self.outcome = "fault"
        self._rtf_window.clear()
        try:
            if hasattr(getattr(self.vehicle, "vehicle", self.vehicle), "arm"):  # an autopilot under the safety layer
                self.vehicle.hold()
            else:
                self.vehicle.command(np.zeros(3), 0.0)
        except Exception as e:
            self.fault_reason += f"; the vehicle's hold failed too ({type(e).__name__}: {e})"
        try:
            t = self.vehicle.state().t
        except Exception:
            t = self.step_count * self.dt_phys
        self.event_log.emit(t, "loop", "fault", f"mission loop fault, the vehicle holds: {self.fault_reason}", "error")
        self.recorder.event(t, f"fault: {self.fault_reason}", warn=True)

    def hold(self, st: VehicleState, why: str, kind: str = "selector", at: np.ndarray | None = None) -> None:
        if self.flight_state not in ("holding", "landing", "landed"):
            self.hold_point, self._hold_yaw = (st.p.copy() if at is None else np.asarray(at, float)), st.yaw
            self.flight_state = "holding"
        if self.flight_state == "holding":
            self.hold_kind, self.hold_reason = kind, why

    def resume(self) -> None:
        if self.flight_state in ("holding", "waiting"):
            self.flight_state = "flying"
            self.hold_kind, self.hold_reason = None, ""
            if self.grounding is not None:
                self.grounding.clear_hold()

    def land(self, st: VehicleState) -> str | None:
        """Safe land (world/landing.py): down at <= landing speed onto free floor below, or first sideways
        to the nearest free spot; refused (the drone holds, the reason returned) when there is none."""
        if self.flight_state in ("landing", "landed"):
            return None
        s = self.settings
        plan = plan_landing(self.esdf, st.p, s.vehicle.radius_m, rest_height_m=0.0)
        if not plan.ok:
            self.hold(st, f"land refused: {plan.reason}", kind="operator")
            return plan.reason
        times, states = landing_reference(plan, 0.5, s.mission.land_speed_mps, st.yaw)
        self.landing = Reference(t0=st.t, times=times, states=states)
        self.land_floor_z = plan.floor_z
        self.hold_point, self._hold_yaw = plan.waypoints[-1].copy(), st.yaw
        self.flight_state = "landing"
        self.hold_kind, self.hold_reason = (
            None,
            f"landing: moves {plan.moved_m:.1f} m to free floor" if plan.moved_m else "",
        )
        if hasattr(self.vehicle, "allow_touchdown"):
            self.vehicle.allow_touchdown(plan.floor_z + 0.08)
        return None

    def lock(self, index: int | None, t: float) -> None:
        """Operator lock of a mode (bypassing the selector), or None to return to automatic selection."""
        if index is None:
            self.locked = False
            if self.grounding is not None:
                self.set_mode(self.mode, "selector", t, "Auto: the selector chooses again (asked now)")
                self.grounding.request_query()
        else:
            self.locked = True
            self.set_mode(index, "lock", t, f"locked by the operator at t = {t:.1f} s")
            if self.flight_state == "waiting":
                self.resume()

    def _ground(self, st: VehicleState) -> None:
        g = self.grounding
        d = g.poll(st.t)
        if d is not None:
            self.recorder.answer(d)
            self._answered(st, d)
            if d.outcome == "ok":
                if not self.locked:
                    self.set_mode(d.index, "selector", st.t, f"selector: {d.reason}")
                if self.flight_state == "waiting" or (self.flight_state == "holding" and self.hold_kind == "selector"):
                    self.resume()
            elif d.outcome == "no_match":
                # answered once (the scheduler asks again only for a new instruction or menu): the drone flies on
                if not self.locked:
                    why = f"no mode fits the instruction: keeps {MODES[self.mode].key} ({d.reason})"
                    self.set_mode(self.mode, "fallback", st.t, why)
                if self.flight_state == "waiting":
                    self.resume()
            elif g.holding:
                self.hold(st, f"{g.failures_in_row} selector failures in a row, last: {d.outcome}: {d.reason}"[:300])
        if g.due(st.t):
            self._query(st)

    def _answered(self, st: VehicleState, d) -> None:
        """The selector's answer in the event list, with what it means for the flight. A re-query that gives the
        same answer as the last is not listed again (every answer is in the decision log and the record)."""
        same = (d.outcome, d.key, self.locked) == self._last_answer
        self._last_answer = (d.outcome, d.key, self.locked)
        if d.outcome == "ok" and same:
            return
        if d.outcome == "ok":
            lock = f" (not flown: {MODES[self.mode].key} is locked)" if self.locked else ""
            self.event_log.emit(st.t, "selector", "answer", f"selector chose {d.key}{lock}: {d.reason}")
        elif d.outcome == "no_match":
            self.event_log.emit(
                st.t,
                "selector",
                "no_match",
                f"no mode fits «{d.instruction[:120]}»: {d.reason}; the drone keeps flying {MODES[self.mode].key} "
                "(the selector is asked again when the instruction changes)",
                "warning",
            )
        else:
            self.event_log.emit(
                st.t, "selector", d.outcome, f"selector failed ({d.outcome}): {d.reason}; keeps the mode", "warning"
            )

    def _safety(self, st: VehicleState) -> None:
        """Act on what the safety layer saw: hold (keeping a hold the operator or selector already has), resume
        its own hold, or end the flight."""
        for ev in self.safety.assess(st):
            self.recorder.safety(ev)
            level = _SAFETY_LEVEL.get(ev.action, "info")
            self.event_log.emit(ev.t, "safety", ev.action, f"safety {ev.action} ({ev.cause}): {ev.reason}", level)
            if ev.action == "hold" and self.flight_state in ("waiting", "flying"):
                self.hold(st, f"safety: {ev.reason}"[:300], kind="safety", at=self.safety.hold_point(st))
            elif ev.action == "resume" and self.flight_state == "holding" and self.hold_kind == "safety":
                self.resume()
            elif ev.action == "end":
                self.outcome = ev.outcome

    def _fresh_frame(self, st: VehicleState):
        """The streamed camera's newest frame, or None when it is older than camera.max_age_s (then the selector
        is not asked: the candidates would be drawn on a view that is no longer there)."""
        frame = self.camera.latest()
        max_age = self.settings.camera.max_age_s
        stale = frame is None or frame.age_s > max_age
        if stale != self._camera_stale:
            self._camera_stale = stale
            why = (
                f"camera stale ({self.camera.describe()}): the selector is not asked until a frame newer than "
                f"{max_age:.1f} s arrives"
                if stale
                else "camera: fresh frames again"
            )
            if self.safety is not None:
                self.safety.note(st.t, "camera", why)
        return None if stale else frame

    _objects: tuple | None = None  # the loaded scene's named things (the selector's "over the table"), read once

    def _query(self, st: VehicleState) -> None:
        g = self.grounding
        frame = None
        if self.camera is not None:
            frame = self._fresh_frame(st)
            if frame is None:
                return  # still due: asked at the first plan tick with a fresh frame
        L = g.latency_estimate_s
        at_rest = self.flight_state in ("waiting", "holding")
        if at_rest:
            x_pred = np.concatenate([self.hold_point, [0.0, 0.0, 0.0], [self._hold_yaw]])
        else:
            x_pred = self.reference().sample(st.t + L)  # along the trajectory being flown
        qp = self.query_planner
        qp.U = copy.deepcopy(self.planner.U)  # a numpy array or a tensor, by backend
        if not at_rest:  # hovering, the plan L seconds on starts where this one does: no shift
            qp.shift(L)
        for _ in range(self.settings.grounding.query_iterations):
            cand = qp.step(x_pred)
        from ..grounding.selectors.base import Candidates
        from ..grounding.selectors.geometry import scene_objects

        if self._objects is None:
            self._objects = scene_objects(self.scene)
        m = self.scene.mission
        candidates = Candidates(
            states=cand.states,
            feasible=cand.feasible & np.array(self.enabled) & ~self.watch.stalled,  # a stalled mode is not offered
            min_gap=cand.min_gap,
            mission_start=m.start,
            n_lat=m.n_lat,
            n_long=m.n_long,
            objects=self._objects,
            notes={  # the menu says which modes fly a fallback route here, and why
                k: f"route fallback: {r['reason']}"
                for k, r in zip(self.planner.modes, self.route_info())
                if r["fallback"]
            },
        )
        image = depth = None
        if frame is not None:
            image = frame.image  # a streamed camera has no depth: the lines are drawn unhidden
        elif (g.selector.reads_image or g.always_render) and hasattr(self.vehicle, "render_fpv"):
            image = self.vehicle.render_fpv()
            if self.settings.camera.occlusion and hasattr(self.vehicle, "render_fpv_depth"):
                depth = self.vehicle.render_fpv_depth()
        d = g.query(st.t, candidates, image, st.R, st.p, x_pred, self.mode, depth=depth)
        extra = None if frame is None else {"camera": self.camera.source, "frame_age_s": round(frame.age_s, 3)}
        self.recorder.query(d, g.last_frame, extra)

    # --- the loop -----------------------------------------------------------------------------------

    def tick(self) -> None:
        """One slice: plan and track if due, then advance the vehicle."""
        st = self.vehicle.state()
        if self.hold_point is None:
            self.hold_point, self._hold_yaw = st.p.copy(), st.yaw
        while self.instructions and self.instructions[0][0] <= st.t:
            text = self.grounding.set_instruction(self.instructions.pop(0)[1])
            self.recorder.command(st.t, "instruction", {"text": text, "from": "script"}, True, "sent to the selector")
        if self.flight_state == "waiting" and self.grounding.instruction is None:
            self.resume()  # nothing to wait for: fly the default mode until an instruction comes
        if self.step_count % self.plan_every == 0:
            self.plan = self.planner.step(st.x, now_s=st.t)
            self.plan_t = st.t
            self.planner_ms.append(self.plan.compute_ms)
            self._watch(st)
            self.recorder.plan(st.t, self.plan, self.enabled, self.mode)
            if self.grounding is not None:
                self._ground(st)
        if self.step_count % self.pid_every == 0:
            if self.safety is not None:
                self._safety(st)
            v_b, r = self.tracker.update(st.t, st.p, st.yaw, self.reference(), self.pid_every * self.dt_phys)
            if self._v_cmd_world is not None and self.flight_state == "flying":
                self.velocity_error_mps.append(float(np.linalg.norm(st.v - self._v_cmd_world)))
            c, sn = np.cos(st.yaw), np.sin(st.yaw)  # the command is in the heading frame
            self._v_cmd_world = np.array([c * v_b[0] - sn * v_b[1], sn * v_b[0] + c * v_b[1], v_b[2]])
            self.vehicle.command(v_b, r)
            self.track.append(TrackSample(t=st.t, p=st.p, v=st.v, yaw=st.yaw, mode=self.mode))
            self._check_end(st)
            self._rtf_sample(st.t)
            self.recorder.telemetry(self.telemetry(st))
        self.vehicle.advance(self.slice_steps * self.dt_phys)
        self.step_count += self.slice_steps
        self.clock.pace(self.step_count * self.dt_phys)
        if self.vehicle.collided():
            self.outcome = "collision"

    def _check_end(self, st: VehicleState) -> None:
        if self.outcome is not None:  # the safety layer ended it
            return
        m = self.settings.mission
        slow = np.linalg.norm(st.v) < m.goal_speed_mps
        if self.flight_state == "flying" and np.linalg.norm(st.p - self.scene.mission.goal) < m.goal_radius_m and slow:
            self.outcome = "goal"
        elif self.flight_state == "landing":  # landed only at rest on the floor
            down = getattr(self.vehicle, "touched_down", False) or st.p[2] - self.land_floor_z < 0.06
            if down and np.linalg.norm(st.v) < 0.05:
                self._at_rest_since = st.t if self._at_rest_since is None else self._at_rest_since
                if st.t - self._at_rest_since >= 0.5:
                    self.flight_state = "landed"
                    self.outcome = "landed"
            else:
                self._at_rest_since = None
        elif st.t >= m.timeout_s:
            self.outcome = "timeout"

    def _rtf_sample(self, t: float) -> None:
        now = time.monotonic()
        w = self._rtf_window
        w.append((now, t))
        while len(w) > 2 and now - w[0][0] > 3.0:  # a moving window of the last 3 s of wall time
            w.popleft()

    def real_time_factor(self) -> float | None:
        """Sim time advanced over wall time in the window; None when the loop has not stepped for 0.5 s."""
        w = self._rtf_window
        if len(w) < 2 or time.monotonic() - w[-1][0] > 0.5:
            return None
        wall = w[-1][0] - w[0][0]
        return round((w[-1][1] - w[0][1]) / wall, 3) if wall > 0.2 else None

    def telemetry(self, st: VehicleState) -> FlightTelemetry:
        """What the loop knows at this instant: the flight record's telemetry and the core of the console's."""
        g = self.grounding
        selector = None
        if g is not None:
            last = g.decisions[-1] if g.decisions else None
            status = (
                "idle"  # the flight ended: nothing is asked any more
                if self.outcome is not None
                else "holding"
                if g.holding
                else "querying"
                if g.pending
                else "idle"
                if last is None
                else "ok"
                if last.outcome == "ok"
                else "failing"
            )
            selector = SelectorTelemetry(
                status=status, latency_estimate_s=round(g.latency_estimate_s, 3), failures_in_row=g.failures_in_row
            )
        return FlightTelemetry(
            t=round(st.t, 4),
            flight_state=self.flight_state if self.outcome in (None, "landed") else self.outcome,
            hold_reason=self.hold_reason,
            mode=MODES[self.mode].key,
            mode_index=self.mode,
            mode_source=self.mode_source,
            mode_reason=self.mode_reason,
            position=np.round(st.p, 4).tolist(),
            velocity=np.round(st.v, 4).tolist(),
            yaw=round(st.yaw, 4),
            speed_mps=round(float(np.linalg.norm(st.v)), 4),
            altitude_m=round(float(st.p[2]), 4),
            clearance_m=self._clearance(st.p),
            instruction=g.instruction if g is not None else None,
            planner_ms=round(self.planner_ms[-1], 3) if self.planner_ms else 0.0,
            planner_backend=getattr(self.planner, "backend", None),
            planner_fallback=getattr(self.planner, "fallback_reason", None),
            selector=selector,
            stalled=[MODES[k].key for k, bad in zip(self.planner.modes, self.watch.stalled) if bad],
            recovering=None if self.recovery is None else MODES[self.planner.modes[self.recovery["row"]]].key,
            route_fallbacks={r["key"]: r["reason"] for r in self.route_info() if r["fallback"]},
            fault_reason=self.fault_reason,
            real_time_factor=self.real_time_factor(),
            **self._vehicle_telemetry(),
        )

    def _clearance(self, p: np.ndarray) -> float:
        if not np.all(np.isfinite(p)):  # a broken state (the loop faults on it) must not break the telemetry too
            return 0.0
        return round(self.esdf.obstacles.distance_at(p) - self.settings.vehicle.radius_m, 4)  # not the fence

    def _vehicle_telemetry(self) -> dict:
        """The vehicle's status, the safety layer's state and the streamed camera's, for the console's vehicle
        panel and the record (kept out of the fields every telemetry consumer needs)."""
        from dataclasses import asdict

        out = {"vehicle": asdict(self.vehicle.status())}
        if self.safety is not None:
            out["safety"] = self.safety.summary()
        if self.camera is not None:
            out["camera"] = self.camera.status()
        return out

    def finish(self, if_unfinished: str = "aborted") -> FlightResult:
        """The flight's result; closes the selector and the record. A flight stopped before it ended (reset,
        console stopped) gets ``if_unfinished`` as its outcome."""
        st = self.vehicle.state()
        decisions = []
        if self.grounding is not None:
            self.grounding.close()
            for d in self.grounding.decisions:  # answers that never came back are recorded as such
                if d.outcome == "pending":
                    d.outcome, d.reason = "cancelled", "the flight ended before the answer came"
                    self.recorder.answer(d, st.t)
            decisions = [d.model_dump() for d in self.grounding.decisions]
        result = FlightResult(
            outcome=self.outcome or if_unfinished,
            track=self.track,
            planner_ms=self.planner_ms,
            contact=getattr(self.vehicle, "contact_geom", None),
            modes=self.timeline,
            decisions=decisions,
            events=self.events,
            routes=self.route_info(),
            velocity_error_mps=self.velocity_error_mps,
        )
        try:
            self.recorder.telemetry(self.telemetry(st))
        except Exception:  # a faulted loop may not make telemetry any more: the record still closes
            pass
        outcome = {
            "outcome": result.outcome,
            "time_s": round(st.t, 3),
            "modes": sorted({m["key"] for m in self.timeline}),
            "contact_with": result.contact,
        }
        if self.fault_reason:
            outcome["fault"] = self.fault_reason
        self.recorder.close(outcome, t=st.t)
        return result

    def run(self) -> FlightResult:
        while self.outcome is None:
            self.tick()
        st = self.vehicle.state()
        self.track.append(TrackSample(t=st.t, p=st.p, v=st.v, yaw=st.yaw, mode=self.mode))
        return self.finish()


_SAFETY_LEVEL = {"hold": "warning", "refuse": "warning", "land": "warning", "end": "error", "emergency_stop": "error"}
