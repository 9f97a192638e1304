"""The mission as a long-running service under WallClock: what `vlmppi serve` runs behind the API.

One thread owns everything that steps or renders (MuJoCo, torch, the GL context): the loop thread.
Other threads (HTTP handlers, the viser bridge) only read the latest telemetry snapshot and FPV frame,
and send commands, which the loop thread runs between slices. A command returns once it has run.

The loop is supervised: an exception in a tick ends the flight with the state ``fault`` and its reason (the
vehicle holds, the record closes with it, /api/health answers 503) until Reset or Start.

What Reset keeps: the scene and its mission (start, goal), the instruction (Start flies it) and the event list.
What it restores: the drone at the start, idle; every mode on the menu; every parameter at its configured value
(config, environment, command line); Auto selection; no selector answers; no fault. A new Start after a mission
ended keeps the menu and the tuned parameters (only Reset restores them) and begins in Auto.
"""

from __future__ import annotations

import json
import logging
import queue
import threading
import time
from concurrent.futures import Future
from pathlib import Path

import numpy as np

from ..config import Settings
from ..grounding.camera import PinholeCamera
from ..grounding.overlay import encode_jpeg, fpv_overlay
from ..grounding.scheduler import GroundingScheduler, InstructionError, check_instruction
from ..grounding.selectors import make_selector
from ..messages import ConsoleEvent, Decision, ModeInfo, Telemetry
from ..modes import BY_KEY, KEYS, MODES, ModeError, resolve_mode
from ..planning.backend import make_ensemble
from ..planning.result import heading_to_goal
from ..vehicle.base import VehicleError
from ..world.scene import Scene, SceneError, load_scene
from .clock import SimClock, WallClock
from .events import EventLog, TelemetryWatch, operator_client
from .flight import check_mission, world_for
from .mission import MissionLoop
from .recording import open_recorder
from .snapshot import FrameSource, candidates_out, console_snapshot, mode_out
from .summary import mission_summary
from .vehicles import is_real, make_camera, make_vehicle, with_start

log = logging.getLogger(__name__)

# Start and Reset rebuild the flight (world, planners and their route tables): seconds on a busy machine, more
# than a command's usual 10 s; a command that times out still runs later, so the answer must wait for it
BUILD_TIMEOUT_S = 120.0


class CommandError(ValueError):
    """A command refused with a message for the operator (the API answers 4xx)."""

    def __init__(self, message: str, status: int = 409):
        super().__init__(message)
        self.status = status


class MissionService(FrameSource):
    def __init__(
        self,
        settings: Settings,
        scene: str | None = "apartment",
        start: str | None = None,
        goal: str | None = None,
        selector: str | None = None,
        time_scale: float = 1.0,
        fpv_hz: float = 12.0,
        vehicle: str = "sim",
        connect: str | None = None,
        camera: str | None = None,
        calibration=None,
    ):
        self.settings = settings
        self.selector = make_selector(settings, selector)  # a missing key fails here, at start-up
        self.vehicle_kind = vehicle
        self.real = is_real(vehicle)
        self.time_scale = 1.0 if self.real else float(time_scale)  # a real vehicle lives in real time
        self.fpv_period = 1.0 / fpv_hz
        self.stream, self.camera = make_camera(settings, camera, calibration)  # a stream: frames from it
        if self.stream is None:
            self.camera = PinholeCamera.from_config(settings.camera)
        self._real_vehicle = None
        self._cmds: queue.Queue = queue.Queue()
        self._snapshot: tuple[Telemetry, str] | None = None
        self._seq = 0
        self._init_frames()
        self._last_render = 0.0
        self._stop = threading.Event()
        self._closed = False
        self.active = False  # the loop is stepping (a mission was started and has not ended)
        self._instruction: str | None = None
        self._early_commands: list[tuple] = []  # commands before the first start, for the record
        self.events = EventLog()  # the console's event list: every source writes here
        self._watch = TelemetryWatch(self.events)
        self._landing: threading.Thread | None = None  # a real vehicle moving to free floor before LAND
        self.modes_rev = 0  # a mode's menu entry or parameters changed: the page reloads /api/modes
        self._summary = None  # the mission that ended (MissionSummary), until the next start or reset
        # the parameters the console started with: what Reset restores
        self._configured_params = {m.key: settings.modes.params(m.key) for m in MODES}
        if scene is None:  # a real vehicle on a scan, no MJCF: the world is the map
            from ..world.scene import parse_point
            from .vehicles import map_scene

            if settings.world.map_file is None or goal is None:
                raise VehicleError("without --scene, give --map FILE and --goal x,y,z")
            g = parse_point(goal, "--goal")
            first = map_scene(settings.world.map_file, settings, g, g)
        else:
            first = load_scene(scene, settings.world.scenes_dir, start=start, goal=goal)
        if self.real:  # one link for the console's life; every mission starts where the drone is
            self._real_vehicle = make_vehicle(vehicle, settings, first, connect=connect)
            first = with_start(first, self._real_vehicle.state().p)
        self._build(first)
        self.thread = threading.Thread(target=self._run, name="mission-loop", daemon=True)

    # --- construction (loop thread, or before it starts) --------------------------------------------

    def _build(self, scene: Scene, keep_menu: bool = False) -> None:
        s = self.settings
        # a real drone's start is where it is: checked at Start
        esdf = world_for(scene, s, check=not self.real, vehicle=self.vehicle_kind)
        if self.real:
            check_mission(scene, esdf, s.vehicle.radius_m, which=("goal",))
        old = getattr(self, "loop", None)
        if old is not None:
            try:
                old.finish(if_unfinished="reset")  # closes its selector and its flight record
            except Exception:  # a loop that faulted may fail to finish: the new one must still be built
                log.exception("finishing the last flight failed")
            if not self.real:
                try:
                    old.vehicle.close()
                except Exception:
                    log.exception("closing the last sim vehicle failed")
        r = s.vehicle.radius_m
        if self.real:
            vehicle = self._real_vehicle
        else:
            vehicle = make_vehicle("sim", s, scene, yaw=heading_to_goal(scene.mission))
        grounding = GroundingScheduler(
            s.grounding,
            self.selector,
            self.camera,
            sim_time=self.time_scale <= 0 and not self.real,
            line_width=s.camera.line_width_px,
        )
        self.loop = MissionLoop(
            settings=s,
            scene=scene,
            esdf=esdf,
            vehicle=vehicle,
            planner=make_ensemble(s.planning, s.modes, esdf, scene.mission, r),
            clock=SimClock() if self.real else WallClock(self.time_scale),  # a real vehicle's advance() waits
            grounding=grounding,
            query_planner=make_ensemble(s.planning, s.modes, esdf, scene.mission, r, seed=7919),
            camera=self.stream,
            event_log=self.events,
        )
        if keep_menu and old is not None and len(old.enabled) == len(self.loop.enabled):
            self.loop.enabled = list(old.enabled)
        if self._instruction:
            grounding.set_instruction(self._instruction)
        self.scene = scene
        self.active = False
        self._summary = None
        self._watch.reset()
        self.loop.plan = self.loop.planner.step(vehicle.state().x)  # candidates to show before the start
        self._publish()

    # --- the loop thread -----------------------------------------------------------------------------

    def start_thread(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self.thread.is_alive():
            self.thread.join(timeout=10)  # the loop thread closes the flight and its GL context itself
        else:
            self._close()

    def _close(self) -> None:
        """Close the record with the outcome "stopped" and free the renderer, on the thread that owns them
        (the GL context is current on the loop thread: another thread gets EGL_BAD_ACCESS)."""
        if not self._closed:
            self._closed = True
            self.loop.finish(if_unfinished="stopped")
            self.loop.vehicle.close()
            if self.stream is not None:
                self.stream.close()

    def _run(self) -> None:
        try:
            self._loop_until_stopped()
        finally:
            self._close()

    def _loop_until_stopped(self) -> None:
        pid_every = self.loop.pid_every
        while not self._stop.is_set():
            self._drain_commands()
            loop = self.loop
            try:
                if self.active and loop.outcome is None:
                    loop.tick()
                    if loop.step_count % pid_every == 0:
                        self._publish()
                else:
                    loop.clock.reanchor()  # pacing starts afresh when stepping resumes
                    time.sleep(0.02)
                    self._publish()
                self._maybe_render()
            except Exception as e:  # a bug must not kill the console, nor leave the drone flying blind
                self._fault(loop, e)
            if self.active and loop.outcome is not None:
                self._end(loop)
            if self.time_scale <= 0 and self.active:
                time.sleep(0)  # let the HTTP threads have the GIL

    def _fault(self, loop: MissionLoop, e: Exception) -> None:
        if not self.active or loop.outcome is not None:  # idle or ended: nothing flies; say it once a while
            now = time.monotonic()
            if now - getattr(self, "_last_idle_error", 0.0) > 10.0:
                self._last_idle_error = now
                log.exception("console loop error while no mission flies")
            time.sleep(0.02)
            return
        log.exception("mission loop failed: the vehicle holds, the flight state is fault")
        where = ""
        tb = e.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        if tb is not None:
            where = f" (at {Path(tb.tb_frame.f_code.co_filename).name}:{tb.tb_lineno})"
        loop.fault(f"{type(e).__name__}: {e}{where}")

    def _end(self, loop: MissionLoop) -> None:
        """The flight has its outcome: close its record now (not at the next reset) and keep its summary."""
        self.active = False
        record = self.record_path
        try:
            loop.finish()
        except Exception:
            log.exception("closing the flight failed")
        try:
            self._summary = mission_summary(loop, record)
        except Exception:
            log.exception("the mission summary failed")
        self._publish()

    def _drain_commands(self) -> None:
        while True:
            try:
                fn, fut = self._cmds.get_nowait()
            except queue.Empty:
                return
            try:
                fut.set_result(fn())
            except Exception as e:
                fut.set_exception(e)
            self._publish()

    def call(self, fn, timeout: float = 10.0):
        """Run fn on the loop thread and return its result (or raise its exception)."""
        if not self.thread.is_alive():
            return fn()
        fut: Future = Future()
        self._cmds.put((fn, fut))
        return fut.result(timeout=timeout)

    # --- FPV ----------------------------------------------------------------------------------------

    def _maybe_render(self) -> None:
        """Render the FPV while someone watches it, and once at the start whoever does: /api/fpv.jpg
        then always has a frame to answer with (the latest, its X-Frame-Id says which), even while the
        loop thread is busy for longer than the request waits (a new mission's routes, a planner built)."""
        now = time.monotonic()
        if not (self.fpv_wanted() or self._frame_id == 0) or now < self._last_render + self.fpv_period:
            return
        # keep a steady schedule (not "period after the last one"), without bursts after a pause
        self._last_render = max(self._last_render + self.fpv_period, now - self.fpv_period)
        loop = self.loop
        st = loop.vehicle.state()
        if self.stream is not None:
            frame = self.stream.latest()
            if frame is None:
                return
            image = frame.image
        elif hasattr(loop.vehicle, "render_fpv"):
            image = loop.vehicle.render_fpv()
        else:  # a real vehicle without --camera: say so where the image would be
            if self._frame_id == 0:
                from .replay import _placeholder_jpeg

                c = self.settings.camera
                self._put_frame(_placeholder_jpeg(c.width, c.height, "no camera: serve --camera URL shows its FPV"))
            return
        plan = loop.plan
        cands, feas = {}, {}
        if plan is not None:
            for row, k in enumerate(plan.modes):
                cands[k] = plan.states[row, :, 0:3]
                offered = loop.enabled[k] and not loop.watch.stalled[row]
                feas[k] = bool(plan.feasible[row]) and (offered or k == loop.mode)  # the flown one always shows
        overlay = fpv_overlay(
            image, cands, feas, st.R, st.p, self.camera, self.settings.camera.line_width_px, highlight=loop.mode
        )
        jpeg = encode_jpeg(overlay, 80)
        if self.active:
            loop.recorder.fpv(st.t, jpeg)
        self._put_frame(jpeg)

    # --- telemetry ----------------------------------------------------------------------------------

    def _publish(self) -> None:
        try:
            self._publish_snapshot()
        except Exception:
            loop = self.loop
            if loop.outcome != "fault" or self._snapshot is None:
                raise
            # the loop faulted and its state cannot be read any more: the last snapshot, saying so
            self._seq += 1
            snap = self._snapshot[0].model_copy(
                update=dict(
                    seq=self._seq,
                    flight_state="fault",
                    fault_reason=loop.fault_reason,
                    real_time_factor=None,
                    events_seq=self.events.last_seq,
                    summary=self._summary,
                )
            )
            self._snapshot = (snap, snap.model_dump_json())

    def _publish_snapshot(self) -> None:
        loop = self.loop
        tel = loop.telemetry(loop.vehicle.state())
        if not self.active and loop.outcome is None:
            tel.flight_state = "idle"
        self._watch.see(tel)
        plan = loop.plan
        g = loop.grounding
        self._seq += 1
        m = self.scene.mission
        snap = console_snapshot(
            self._seq,
            tel,
            self.scene.name,
            m.start,
            m.goal,
            self.selector.name,
            self.selector.reads_image,
            g.decisions[-1] if g.decisions else None,
            [] if plan is None else candidates_out(plan.modes, plan.states, plan.feasible, loop.enabled, plan.stalled),
            self._frame_id,
        ).model_copy(
            update={
                "time_scale": self.time_scale,
                "events_seq": self.events.last_seq,
                "modes_rev": self.modes_rev,
                "summary": self._summary,
            }
        )
        self._snapshot = (snap, snap.model_dump_json())  # one object, so readers see a matching pair

    def snapshot(self) -> Telemetry:
        return self._snapshot[0]

    def snapshot_json(self) -> tuple[int, str]:
        """(seq, the snapshot as JSON): what the WebSocket sends, serialised once for every viewer."""
        snap, text = self._snapshot
        return snap.seq, text

    def decisions(self) -> list[Decision]:
        return list(self.loop.grounding.decisions)

    def events_since(self, after: int = 0, limit: int = 200) -> list[ConsoleEvent]:
        return self.events.since(after, limit)

    @property
    def fault_reason(self) -> str | None:
        snap = self.snapshot()
        return snap.fault_reason if snap.flight_state == "fault" else None

    def trail(self) -> np.ndarray:
        tr = self.loop.track
        return np.array([s.p for s in tr[-2000:]]) if tr else np.zeros((0, 3))

    # --- the flight record ----------------------------------------------------------------------------

    def _open_record(self) -> None:
        """A mission that starts flying gets its record; commands given before it (an instruction) go in."""
        loop = self.loop
        if not loop.recorder.dead:
            return
        loop.recorder = open_recorder(
            self.settings, self.scene, "serve", {"selector": self.selector.name, "time_scale": self.time_scale}
        )
        for name, args, ok, message in self._early_commands:
            loop.recorder.command(0.0, name, args, ok, message)
        self._early_commands.clear()

    def _note(self, name: str, args: dict, ok: bool, message: str, who: str | None = None) -> None:
        loop = self.loop
        t = loop.vehicle.state().t
        if loop.recorder.dead and not self.active:
            self._early_commands = (self._early_commands + [(name, args, ok, message)])[-100:]
        else:
            loop.recorder.command(t, name, args, ok, message)
        what = _command_text(name, args)
        text = f"{what}: {message}" if message and message not in what else what
        if not ok:
            text = f"{what} refused: {message}"
        self.events.emit(t, "operator", name, text, "info" if ok else "warning", who)

    def _recorded(self, name: str, args: dict, fn, check=None, timeout: float = 10.0):
        """Run command ``fn`` on the loop thread and put it in the flight record, refused or not.
        ``check`` validates first, off the loop thread; what it returns is passed to ``fn``."""
        who = operator_client.get()
        if check is not None:
            try:
                checked = check()
            except Exception as e:
                why = str(e)
                self.call(lambda: self._note(name, args, False, why, who))
                raise
        else:
            checked = None

        def body():
            try:
                res = fn() if check is None else fn(checked)
            except Exception as e:
                self._note(name, args, False, str(e), who)
                raise
            self._note(name, args, True, "" if res is None else _ack_text(res), who)
            return res

        return self.call(body, timeout=timeout)

    # --- commands (API threads) ---------------------------------------------------------------------

    def start_mission(self, scene: str | None = None, start=None, goal=None) -> str:
        def check():
            if self.real and start is not None:
                raise CommandError("a real vehicle starts where it is: give a goal, not a start", 422)
            if scene is None and start is None and goal is None:
                return None
            # validated here, before anything changes: an unknown scene or a start in an obstacle is a 4xx
            m = self.scene.mission
            s0 = m.start if start is None and scene is None else start  # a new start or goal keeps the other
            g0 = m.goal if goal is None and scene is None else goal
            st = None if s0 is None else ",".join(map(str, s0))
            gl = None if g0 is None else ",".join(map(str, g0))
            if self.scene.extent is not None and scene is None:  # a scan's world: only the goal changes
                from dataclasses import replace

                from ..world.scene import Mission, parse_point

                new = replace(self.scene, mission=Mission(start=self.scene.mission.start, goal=parse_point(gl, "goal")))
            else:
                new = load_scene(scene or self.scene.name, self.settings.world.scenes_dir, start=st, goal=gl)
            world_for(new, self.settings)
            return new

        def fn(new):
            if self.active:
                raise CommandError("a mission is already flying: hold, land or reset it first")
            if self._landing is not None and self._landing.is_alive():
                raise CommandError("the drone is moving to free floor to land: wait for the landing")
            if self.real:
                self._start_real(new or self.scene)
            elif new is not None:
                self._build(new, keep_menu=True)
            elif self.loop.outcome is not None:
                self._build(self.scene, keep_menu=True)  # the last mission ended: fly it again from the start
            self._summary = None
            self.active = True  # with no instruction yet the loop flies the default mode at once
            self._open_record()
            return "waiting" if self.loop.grounding.instruction else "flying"

        args = {k: v for k, v in (("scene", scene), ("start", start), ("goal", goal)) if v is not None}
        args = {k: list(v) if isinstance(v, tuple) else v for k, v in args.items()}
        return self._recorded("start", args, fn, check, timeout=BUILD_TIMEOUT_S)

    def _start_real(self, scene: Scene) -> None:
        """A real vehicle's mission starts where it flies now, in offboard: armed and in the air first."""
        v = self._real_vehicle
        st = v.status()
        if not st.link_ok:
            raise CommandError("the link to the vehicle is down: no mission until it is back")
        if not st.armed:
            raise CommandError("the drone is disarmed: Arm and Take off first")
        if "on_ground" in st.flags:
            raise CommandError("the drone is on the ground: Take off first")
        here = with_start(scene, v.state().p)
        self._build(here, keep_menu=True)
        try:
            check_mission(here, self.loop.esdf, self.settings.vehicle.radius_m, which=("start",))
        except SceneError as e:
            raise CommandError(f"cannot start here: {e}") from None
        v.reset()  # the safety layer starts afresh with the mission (an earlier one may have ended it)
        try:
            if hasattr(v, "start_offboard"):
                v.start_offboard()
        except VehicleError as e:
            raise CommandError(str(e)) from None
        v.restart_clock()

    # --- the vehicle's own actions (a real one) ---------------------------------------------------------

    def _vehicle_action(self, name: str, args: dict, action) -> str:
        if not self.real:
            raise CommandError(
                f"{name}: the sim vehicle has no autopilot (it starts in the air and Start flies it); "
                "serve --vehicle mavlink for a real one"
            )

        def fn():
            try:
                return action(self._real_vehicle)
            except VehicleError as e:
                raise CommandError(str(e)) from None

        return self._recorded(name, args, fn)

    def arm(self) -> str:
        def act(v):
            v.arm()
            return "armed"

        return self._vehicle_action("arm", {}, act)

    def takeoff(self, z_m: float | None, confirm: bool) -> str:
        z = float(self.scene.mission.goal[2]) if z_m is None else float(z_m)
        if not confirm:
            raise CommandError(f'take-off to {z:.2f} m needs {{"confirm": true}}: the drone will climb', 422)

        def act(v):
            if self.active:
                raise VehicleError("a mission is flying: the drone is in the air already")
            v.takeoff(z)
            return f"taking off to {z:.2f} m"

        return self._vehicle_action("takeoff", {"z_m": z}, act)

    def emergency_stop(self, confirm: bool) -> str:
        """Disarm now. Runs on the calling thread (a stuck loop must not delay it), then goes in the record."""
        if not confirm:
            raise CommandError(
                'the emergency stop needs {"confirm": true}: it stops the motors in the air and the drone falls', 422
            )
        if not self.real:
            return self._vehicle_action("emergency_stop", {}, lambda v: None)
        # into the record first, from this thread (the recorder locks): the stop ends the flight, and the loop
        # closes the record as soon as it sees that
        who = operator_client.get()
        self._note("emergency_stop", {}, True, "sent: disarming the motors", who)
        try:
            self._real_vehicle.emergency_stop()
        except VehicleError as e:
            why = str(e)
            self._note("emergency_stop", {}, False, why, who)
            raise CommandError(why) from None
        return "motors disarmed"

    def hold(self) -> str:
        def fn():
            self._require_flying()
            self.loop.hold(self.loop.vehicle.state(), "operator hold", kind="operator")
            return self.loop.flight_state

        return self._recorded("hold", {}, fn)

    def resume(self) -> str:
        def fn():
            self._require_flying()
            if self.loop.flight_state != "holding":
                raise CommandError(f"nothing to resume: the drone is {self.loop.flight_state}")
            self.loop.resume()
            return self.loop.flight_state

        return self._recorded("resume", {}, fn)

    def land(self) -> str:
        def fn():
            if self.real:  # the autopilot's land over free floor, flown or not: the mission (if any) ends with it
                return self._land_real()
            self._require_flying()
            refused = self.loop.land(self.loop.vehicle.state())
            if refused:
                raise CommandError(f"land refused: {refused}; the drone holds")
            return self.loop.flight_state

        return self._recorded("land", {}, fn)

    def _land_real(self) -> str:
        """The autopilot's LAND, where the map shows free floor below; above a table or boxes the drone first
        moves at its altitude to the nearest free spot (real_flight.land_safely, on its own thread: the loop
        goes on publishing); with none within reach it is refused and the drone holds."""
        from .real_flight import land_safely, landing_plan

        if self._landing is not None and self._landing.is_alive():
            return "landing"
        v = self._real_vehicle
        plan = landing_plan(v, self.loop.esdf, self.settings)
        if not plan.ok:
            if self.active:
                self.loop.hold(v.state(), f"land refused: {plan.reason}", kind="operator")
            raise CommandError(f"land refused: {plan.reason}; the drone holds")
        if self.active:
            self.loop.outcome = "landed"  # the loop stops commanding: the landing is the autopilot's (and ours)
        if plan.moved_m <= 0:
            try:
                v.land()
            except VehicleError as e:
                raise CommandError(str(e)) from None
            return "landing"

        def move_then_land():
            try:
                land_safely(v, self.loop.esdf, self.settings, note=self._safety_note, plan=plan)
            except Exception as e:  # the move failed (link, timeout): the autopilot's own land, where it is
                self._safety_note(f"moving to free floor failed ({e}): the autopilot lands here", "warning")
                try:
                    v.land()
                except Exception:
                    log.exception("the autopilot's land failed")

        self._landing = threading.Thread(target=move_then_land, name="land-safely", daemon=True)
        self._landing.start()
        return "landing"

    def _safety_note(self, text: str, level: str = "info") -> None:
        """What the landing does outside a mission's loop, in the event list (and the log)."""
        log.log(logging.WARNING if level == "warning" else logging.INFO, "land: %s", text)
        self.events.emit(None, "safety", "land", text, level)

    def reset(self) -> str:
        who = operator_client.get()

        def fn():
            self._note("reset", {}, True, "reset to the start", who)  # into the record of the flight it ends
            restored = self._restore_configured_params()
            self._build(self.scene)
            self.modes_rev += 1
            if restored:
                self.events.emit(
                    0.0, "tuning", "restore", f"reset: configured parameters restored for {', '.join(restored)}"
                )
            return "idle"

        return self.call(fn, timeout=BUILD_TIMEOUT_S)

    def _restore_configured_params(self) -> list[str]:
        restored = []
        for key, params in self._configured_params.items():
            if self.settings.modes.params(key) != params:
                self.settings.modes.set_params(key, params)
                restored.append(key)
        return restored

    def command(self, text: str) -> str:
        def check():
            limit = self.settings.grounding.instruction_max_chars
            if len(str(text)) > limit:  # as sent (the schema's maxLength), before the whitespace is tidied
                raise InstructionError(f"the instruction has {len(str(text))} characters; the limit is {limit}")
            return check_instruction(text, limit)  # InstructionError -> 422

        def fn(text):
            self._instruction = text
            self.loop.grounding.set_instruction(text)
            if self.loop.locked:
                return "instruction stored; a mode is locked, so the selector's choice waits for Auto"
            return "instruction sent to the selector"

        return self._recorded("instruction", {"text": str(text)[:500]}, fn, check)

    def lock_mode(self, mode) -> str | None:
        def check():
            if isinstance(mode, str) and mode not in BY_KEY:  # the API takes exact keys (the schema's enum)
                choices = f"choose one of {', '.join(KEYS)} or an index 0-{len(MODES) - 1}"
                raise ModeError(f"unknown mode {mode!r}; {choices}")
            return None if mode is None else resolve_mode(mode).index  # ValueError -> 422

        def fn(index):
            self.loop.lock(index, self.loop.vehicle.state().t)
            return None if index is None else MODES[index].key

        return self._recorded("lock" if mode is not None else "auto", {"mode": mode}, fn, check)

    def patch_mode(self, key: str, enabled: bool | None, params: dict | None) -> dict:
        mode = resolve_mode(key)
        current = self.settings.modes.params(mode.key)

        def check():
            if not params:
                return None
            unknown = sorted(set(params) - set(type(current).model_fields))
            if unknown:
                raise CommandError(
                    f"unknown parameter(s) for {mode.key}: {', '.join(unknown)}; "
                    f"known: {', '.join(type(current).model_fields)}",
                    422,
                )
            # strictly, as JSON: a string is not a number and 1 is not true; ranges -> ValidationError (422)
            merged = {**current.model_dump(mode="json"), **params}
            return type(current).model_validate_json(json.dumps(merged), strict=True)

        def fn(new):
            loop = self.loop
            t = loop.vehicle.state().t
            if enabled is not None:
                if not enabled and sum(loop.enabled) == 1 and loop.enabled[mode.index]:
                    raise CommandError("at least one mode must stay enabled")
                if loop.enabled[mode.index] != bool(enabled):
                    loop.enabled[mode.index] = bool(enabled)
                    loop.grounding.request_query()
                    self.modes_rev += 1
            if new is not None:
                before = current.model_dump(mode="json")
                self.settings.modes.set_params(mode.key, new)
                try:
                    loop.planner.refresh_mode_params()
                    loop.query_planner.refresh_mode_params()
                except Exception as e:  # the planner cannot take them: the flight keeps the ones it had
                    self.settings.modes.set_params(mode.key, current)
                    loop.planner.refresh_mode_params()
                    loop.query_planner.refresh_mode_params()
                    why = f"the planner refused {mode.key}'s parameters ({type(e).__name__}: {e})"
                    raise CommandError(why, 422) from None
                after = new.model_dump(mode="json")
                changed = [f"{k} {before[k]} → {after[k]}" for k in after if after[k] != before.get(k)]
                if changed:
                    self.modes_rev += 1
                    self.events.emit(t, "tuning", "params", f"{mode.key}: {', '.join(changed)} (applied live)")
            return self.mode_info(mode.index)

        return self._recorded("patch_mode", {"mode": mode.key, "enabled": enabled, "params": params}, fn, check)

    def mode_info(self, index: int) -> ModeInfo:
        return mode_out(self.settings, index, self.loop.enabled[index])

    # --- what the console asks of a live mission besides commands -------------------------------------

    is_replay = False

    @property
    def record_path(self) -> str | None:
        rec = self.loop.recorder
        return None if rec.dead else str(rec.path)

    def replay_state(self):
        raise CommandError(
            "the console is flying live, not replaying a record (start it with `vlmppi replay FILE`)", 404
        )

    def replay_control(self, action: str, t: float | None = None, speed: float | None = None):
        return self.replay_state()

    def _require_flying(self) -> None:
        if not self.active:
            raise CommandError(f"no mission is flying (state: {self.snapshot().flight_state}); start one first")


def _command_text(name: str, args: dict) -> str:
    """An operator command as the event list says it: "lock high_fly", "instruction «keep left»"."""
    if name == "instruction":
        return f"instruction «{str(args.get('text', ''))[:120]}»"
    if name == "lock":
        return f"lock {args.get('mode')}"
    if name == "patch_mode":
        parts = [str(args.get("mode"))]
        if args.get("enabled") is not None:
            parts.append("on the menu" if args["enabled"] else "off the menu")
        if args.get("params"):
            parts.append("params " + ", ".join(f"{k}={v}" for k, v in args["params"].items()))
        return "mode " + " ".join(parts)
    if args:
        return f"{name} " + ", ".join(f"{k}={v}" for k, v in args.items())
    return name


def _ack_text(res) -> str:
    return res.key if isinstance(res, ModeInfo) else str(res)
