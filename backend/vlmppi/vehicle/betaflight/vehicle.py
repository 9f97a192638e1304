"""BetaflightVehicle: a Betaflight FC flown over MSP by the companion computer, its state from odometry.

One control step (``rc_rate_hz``) owns the sticks: it turns the latest command into ANGLE-mode sticks
(outer_loop.py) with the newest odometry and sends them as MSP_SET_RAW_RC without waiting for the ack;
every ``STATUS_PERIOD_S`` it also asks for MSP_STATUS_EX (armed, flight modes, arming-disable flags) and
now and then MSP_BATTERY_STATE, whose answers the MSP reader hands back (no step waits for a round trip).
On a real drone a thread runs the steps in wall time, so between two plans of a slow planner the drone
keeps flying the last velocity (the outer loop holds attitude and climb rate). The SITL
(sim/betaflight_sitl.py) runs the same steps in simulated time instead. What happens when something is lost:
- odometry older than ``odometry_timeout_s``: the outer loop stops steering, levels the sticks and holds
  the last throttle (the FC keeps the drone level), ``status().flags`` says ODOMETRY_LOST;
- no MSP answer for ``link_timeout_s``: ``link_ok`` is False; the FC, receiving no RC, runs its own
  failsafe (set up in fc.py: sticks held ``failsafe_delay_s``, then AUTO-LAND and disarm);
- the loop's command older than 0.5 s (the mission loop stalled): the vehicle holds where it is.
"""

from __future__ import annotations

import logging
import math
import sys
import threading
import time
from collections import deque

import numpy as np

from ..base import VehicleError, VehicleState, VehicleStatus
from . import fc, msp
from .odometry import MavlinkOdometry, Odometry
from .outer_loop import AngleOuterLoop, Sticks, centred

log = logging.getLogger(__name__)

COMMAND_STALE_S = 0.5
SPOOL_UP_PER_S = 0.12  # throttle ramp while waiting for lift-off
STATUS_PERIOD_S = 0.1  # MSP_STATUS_EX (armed, modes, flags)
BATTERY_PERIOD_S = 1.0  # MSP_BATTERY_STATE
TAKEOFF_TOLERANCE_M = 0.05
LANDED_STILL_S = 0.6  # no descent for this long while landing: on the ground, disarm
CELL_EMPTY_V, CELL_FULL_V = 3.3, 4.2  # LiPo per cell, for battery_pct


class BetaflightVehicle:
    kind = "betaflight"
    # a real drone: a thread steps the outer loop in wall time; the SITL steps it in simulated time
    drives_time = False

    def __init__(
        self,
        client: msp.MspClient,
        odometry,
        cfg,
        kind: str = "betaflight",
        firmware_note: str = "",
        yaw_motors_reversed: bool | None = None,
    ):
        self.client = client
        self.odometry = odometry
        self.cfg = cfg
        self.kind = kind
        self.identity = fc.read_identity(client)
        self.firmware = self.identity.firmware + (f" ({firmware_note})" if firmware_note else "")
        self.rc_map = fc.read_rc_map(client)
        self.box_ids = fc.read_box_ids(client)
        setup = fc.Setup(
            roll_pitch_rate_dps=cfg.roll_pitch_rate_dps,
            yaw_rate_dps=cfg.yaw_rate_dps,
            angle_limit_deg=cfg.angle_limit_deg,
            level_p=cfg.level_p,
            failsafe_delay_ds=max(1, round(cfg.failsafe_delay_s * 10)),
            failsafe_procedure=cfg.failsafe_procedure,
            failsafe_landing_time_s=cfg.failsafe_landing_time_s,
            yaw_motors_reversed=yaw_motors_reversed,
        )
        self.applied = fc.apply_setup(client, setup, persist=cfg.persist_setup)
        self.outer = AngleOuterLoop.from_config(cfg, self.applied.angle_limit_deg, self.applied.yaw_rate_dps)
        self.dt = 1.0 / cfg.rc_rate_hz
        self.epoch = self.clock()
        self._lock = threading.Lock()
        # what the control step flies: "idle" (disarmed, sticks low), "velocity" (the loop's commands),
        # "hold" (a point), "climb"/"descend" (takeoff and landing), "kill" (arm switch off)
        self._mode = "idle"
        self._arm_switch = False
        self._v_cmd = np.zeros(3)
        self._r_cmd = 0.0
        self._cmd_t = 0.0
        self._hold_p: np.ndarray | None = None
        self._hold_yaw = 0.0
        self._target_z = 0.0
        self._lifted = False
        self._still_since: float | None = None
        self._sticks: Sticks = centred()
        self._status: fc.FcStatus | None = None
        self._status_t: float | None = None
        self._status_asked = -1e9
        self._battery_asked = -1e9
        self.battery_v: float | None = None
        self.battery_pct: float | None = None
        self._sent = deque(maxlen=200)
        self.events: list[tuple[float, str]] = []  # every action with its reason, for the record
        self.trace: deque = deque(maxlen=20000)  # (t, z, vz, hover, throttle_us, mode) for tuning and tests
        self._stop = threading.Event()
        client.clock = self.clock
        client.listen(msp.MSP_STATUS_EX, self._on_status)
        client.listen(msp.MSP_BATTERY_STATE, self._on_battery)
        self._thread: threading.Thread | None = None
        self._start_stepping()

    # --- time -----------------------------------------------------------------------------------------

    def clock(self) -> float:
        """The vehicle's monotonic clock (wall here; simulated time in the SITL)."""
        return time.monotonic()

    def now(self) -> float:
        return self.clock() - self.epoch

    def restart_clock(self) -> None:
        """The vehicle's time reads 0 now (a mission's time starts after takeoff)."""
        self.epoch = self.clock()
        self._advance_target = None

    def _start_stepping(self) -> None:
        # the planner holds the GIL between torch ops; the RC thread must get it within 1 ms, not the default
        # 5 ms (a late odometry sample is a delay inside the outer loop)
        sys.setswitchinterval(min(sys.getswitchinterval(), 0.001))
        self._thread = threading.Thread(target=self._rc_thread, name="betaflight-rc", daemon=True)
        self._thread.start()

    def _rc_thread(self) -> None:
        n = 0
        next_t = time.monotonic()
        while not self._stop.is_set():
            next_t += self.dt
            self._safe_step(n)
            n += 1
            pause = next_t - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            elif pause < -0.2:
                next_t = time.monotonic()  # fell far behind (a stall): restart the schedule

    def _safe_step(self, n: int) -> None:
        try:
            self._control_step()
        except msp.MspError as e:
            if n % 50 == 0:
                log.warning("betaflight: %s", e)
        except Exception:  # a bug must not silence the RC stream's owner without a word
            log.exception("betaflight control step failed")

    def pause(self, dt: float) -> None:
        """Let dt of the vehicle's time pass while waiting for something (arming, a climb)."""
        time.sleep(dt)

    def advance(self, dt: float) -> None:
        """A real vehicle's time passes on its own: wait until ``dt`` after the last call's target (the
        schedule re-anchors when the caller fell behind by more than 0.2 s, instead of sprinting)."""
        target = getattr(self, "_advance_target", None)
        now = self.now()
        target = now + dt if target is None or now - target > 0.2 else target + dt
        self._advance_target = target
        pause = target - self.now()
        if pause > 0:
            time.sleep(pause)

    # --- state ----------------------------------------------------------------------------------------

    def _odo(self) -> Odometry:
        o = self.odometry.latest()
        if o is None:
            raise VehicleError(f"no odometry has arrived on {getattr(self.odometry, 'url', 'the odometry source')}")
        return o

    def odometry_age_s(self, o: Odometry | None = None) -> float | None:
        """Since the newest odometry sample arrived (in the SITL: how old its simulated time is)."""
        o = o or self.odometry.latest()
        return None if o is None else time.monotonic() - o.received_monotonic

    def state(self) -> VehicleState:
        o = self._odo()
        return VehicleState(t=self.now(), p=o.p.copy(), v=o.v.copy(), yaw=o.yaw, R=o.R.copy())

    def command(self, v_body: np.ndarray, yaw_rate: float) -> None:
        with self._lock:
            self._v_cmd = np.asarray(v_body, dtype=float).copy()
            self._r_cmd = float(yaw_rate)
            self._cmd_t = self.clock()
            if self._mode in ("hold", "climb") and self.armed:
                self._mode = "velocity"

    def collided(self) -> bool:
        return False  # a real drone has no contact sensor; the SITL vehicle reports MuJoCo's contacts

    # --- the control step -----------------------------------------------------------------------------

    def _note(self, what: str) -> None:
        self.events.append((round(self.now(), 3), what))
        log.info("betaflight: %s", what)

    def _control_step(self) -> None:
        now = self.clock()
        o = self.odometry.latest()
        age = self.odometry_age_s(o)
        odo_ok = age is not None and age < self.cfg.odometry_timeout_s
        self._poll(now)
        with self._lock:
            mode = self._mode
            if mode == "velocity" and now - self._cmd_t > COMMAND_STALE_S and o is not None:
                self._hold_here(o, "the mission loop's commands stopped: holding")
                mode = "hold"
            v_cmd, r_cmd = self._v_cmd.copy(), self._r_cmd
            hold_p, hold_yaw, target_z = self._hold_p, self._hold_yaw, self._target_z
        if mode in ("idle", "kill"):
            sticks = centred(1000.0)
        elif not odo_ok:
            sticks = Sticks(1500.0, 1500.0, 1500.0, self._sticks.throttle_us)  # level, last throttle
        else:
            if mode == "hold":
                v_cmd, r_cmd = self._point_velocity(o, hold_p, hold_yaw)
            elif mode == "climb":
                v_cmd, r_cmd = self._climb(o, now, hold_p, hold_yaw, target_z)
            elif mode == "descend":
                v_cmd, r_cmd = self._point_velocity(o, hold_p, hold_yaw)
                v_cmd[2] = -self.cfg.land_speed_mps
                self._watch_touchdown(o, now)
            # learn the hover throttle only in the air (on the ground the velocity error means nothing)
            airborne = self.armed and self._lifted and (mode != "descend" or abs(o.v[2]) > 0.05)
            sticks = self.outer.sticks(v_cmd, r_cmd, o.v, o.yaw, self.dt, learn=airborne)
        self._sticks = sticks
        if o is not None:
            self.trace.append(
                (now - self.epoch, float(o.p[2]), float(o.v[2]), self.outer.hover, sticks.throttle_us, mode)
            )
        arm = self._arm_switch and self._mode != "kill"
        aux = [self.applied.arm_us if arm else self.applied.disarm_us, self.applied.angle_us, 1500, 1500]
        self.client.send(msp.MSP_SET_RAW_RC, fc.rc_frame(sticks.as_list() + aux, self.rc_map))
        with self._lock:
            self._sent.append(now)

    def _climb(self, o: Odometry, now: float, hold_p, hold_yaw: float, target_z: float):
        v_cmd, r_cmd = self._point_velocity(o, np.array([hold_p[0], hold_p[1], target_z]), hold_yaw)
        v_cmd[2] = float(np.clip(v_cmd[2], -self.cfg.takeoff_speed_mps, self.cfg.takeoff_speed_mps))
        if not self._lifted:
            # spool up slowly until the drone leaves the ground: the throttle it lifts at is the first real
            # hover estimate (an integrator winding up on the ground would overshoot by metres)
            if o.p[2] > hold_p[2] + 0.04 or o.v[2] > 0.15:
                self._lifted = True
                self.outer.hover *= 0.92  # the lift-off is seen late (motor lag, RC smoothing)
                self.outer.hover_band = (0.85 * self.outer.hover, 1.15 * self.outer.hover)
                self._note(f"lift-off at throttle {self.outer.hover:.2f}")
            else:
                self.outer.hover = min(self.outer.hover + SPOOL_UP_PER_S * self.dt, 0.9)
        elif self.takeoff_reached(target_z, o):
            with self._lock:
                if self._mode == "climb":
                    self._hold_p = np.array([hold_p[0], hold_p[1], target_z])
                    self._mode = "hold"
                    self._note(f"take-off done: holding at z = {target_z:.2f} m")
        return v_cmd, r_cmd

    def _watch_touchdown(self, o: Odometry, now: float) -> None:
        """Landing: no descent for LANDED_STILL_S means the ground; the ARM switch goes off."""
        if abs(o.v[2]) < 0.05:
            self._still_since = self._still_since if self._still_since is not None else now
            if now - self._still_since > LANDED_STILL_S:
                with self._lock:
                    self._mode, self._arm_switch = "idle", False
                self._note("landed: disarmed")
        else:
            self._still_since = None

    def _point_velocity(self, o: Odometry, p: np.ndarray, yaw: float) -> tuple[np.ndarray, float]:
        """A P loop to a point and heading, in the heading frame (what hold, takeoff and landing fly)."""
        e = np.asarray(p, dtype=float) - o.p
        v_w = np.clip(1.2 * e, -0.8, 0.8)
        cy, sy = math.cos(o.yaw), math.sin(o.yaw)
        v_b = np.array([cy * v_w[0] + sy * v_w[1], -sy * v_w[0] + cy * v_w[1], v_w[2]])
        err = math.atan2(math.sin(yaw - o.yaw), math.cos(yaw - o.yaw))
        return v_b, float(np.clip(1.5 * err, -1.0, 1.0))

    def _hold_here(self, o: Odometry, why: str) -> None:
        self._hold_p, self._hold_yaw = o.p.copy(), o.yaw
        self._mode = "hold"
        self._note(why)

    # --- what the FC tells us (answers arrive on the MSP reader's thread) ----------------------------

    def _poll(self, now: float) -> None:
        if now - self._status_asked >= STATUS_PERIOD_S:
            self._status_asked = now
            self.client.send(msp.MSP_STATUS_EX)
        if now - self._battery_asked >= BATTERY_PERIOD_S:
            self._battery_asked = now
            self.client.send(msp.MSP_BATTERY_STATE)

    def _on_status(self, frame: msp.MspFrame) -> None:
        if not frame.ok:
            return
        self._status = fc.decode_status_ex(frame.payload)
        self._status_t = self.clock()
        if self._mode not in ("idle", "kill") and not self.armed and self._arm_switch:
            self._note(f"the FC disarmed itself (flags: {', '.join(self._status.flags()) or 'none'})")
            with self._lock:
                self._mode = "idle"
                self._arm_switch = False

    def _on_battery(self, frame: msp.MspFrame) -> None:
        if not frame.ok:
            return
        b = fc.decode_battery_state(frame.payload)
        if b.voltage_v <= 0.1:  # no battery sensing (the SITL, a board without a voltage divider)
            self.battery_v = self.battery_pct = None
            return
        self.battery_v = round(b.voltage_v, 2)
        if b.cell_count > 0:
            cell = b.voltage_v / b.cell_count
            self.battery_pct = round(
                100.0 * float(np.clip((cell - CELL_EMPTY_V) / (CELL_FULL_V - CELL_EMPTY_V), 0, 1)), 1
            )

    # --- what the operator / safety layer can do ----------------------------------------------------

    @property
    def armed(self) -> bool:
        s = self._status
        return s is not None and fc.BOX_ARM in s.active_boxes(self.box_ids)

    def fc_status(self, fresh: bool = False, timeout_s: float = 2.0) -> fc.FcStatus:
        """The latest MSP_STATUS_EX; fresh: one that arrived after this call (waits up to timeout_s for it)."""
        t_asked = self.clock()
        if fresh:
            self._status_asked = -1e9  # ask at the next step
        self._wait(
            lambda: self._status is not None and (not fresh or (self._status_t or -1e9) > t_asked),
            timeout_s,
            f"no status from the FC for {timeout_s:.0f} s ({self.client.error or 'no answer'})",
        )
        return self._status

    def _wait(self, cond, timeout_s: float, what: str) -> None:
        """Until cond(), in the vehicle's time (the SITL's steps run meanwhile); VehicleError(what) after timeout_s."""
        deadline = self.clock() + timeout_s
        while not cond():
            if self.clock() > deadline:
                raise VehicleError(what)
            if not self.client.alive:
                raise VehicleError(f"the MSP link is down: {self.client.error or 'closed'}")
            self.pause(0.02)

    def arm(self, timeout_s: float = 15.0) -> None:
        """Wait for the arming-disable flags to clear (boot grace, calibration, RX), then flip the ARM switch."""
        if self.armed:
            return
        self._odo()
        with self._lock:
            self._mode, self._arm_switch = "idle", False

        def ready():
            st = self._status
            return st is not None and (self._status_t or -1e9) > t0 and not (set(st.flags()) - {"ARM_SWITCH"})

        t0 = self.clock()
        try:
            self._wait(ready, timeout_s, "")
        except VehicleError:
            st = self._status
            why = ", ".join(st.flags()) if st is not None else f"no status ({self.client.error or 'no answer'})"
            raise VehicleError(
                f"arming refused: the FC's arming-disable flags did not clear in {timeout_s:.0f} s: {why}"
            ) from None
        o = self._odo()
        with self._lock:
            self._hold_p, self._hold_yaw = o.p.copy(), o.yaw
            self._arm_switch = True
        try:
            self._wait(lambda: self.armed, 3.0, "")
        except VehicleError:
            flags = ", ".join(self._status.flags()) if self._status is not None else "no status"
            with self._lock:
                self._arm_switch = False
            raise VehicleError(f"the FC did not arm (flags: {flags or 'none'})") from None
        self.outer.hover = 0.5 * self.outer.hover0  # takeoff spools up from here
        self.outer.hover_band = (0.08, 0.9)
        self._lifted = False
        self._note("armed")

    def takeoff(self, z_m: float, timeout_s: float = 30.0) -> None:
        """Climb straight up to height z_m (world frame), then hold there. Returns once the climb has begun
        (a real drone; the console), or once it holds at z_m when this process steps the vehicle's time."""
        if not self.armed:
            raise VehicleError("take off: not armed (arm first)")
        o = self._odo()
        with self._lock:
            self._hold_p, self._hold_yaw, self._target_z = o.p.copy(), o.yaw, float(z_m)
            self._mode = "climb"
        self._note(f"take off to z = {z_m:.2f} m")
        if self.drives_time:
            self._wait(
                lambda: self._mode != "climb",
                timeout_s,
                f"take off: z = {z_m:.2f} m not reached in {timeout_s:.0f} s (at {self._odo().p[2]:.2f} m, "
                f"flags: {', '.join(self.status().flags) or 'none'})",
            )

    def takeoff_reached(self, z_m: float, o: Odometry | None = None, tolerance_m: float = TAKEOFF_TOLERANCE_M) -> bool:
        o = o or self._odo()
        return self._lifted and abs(o.p[2] - z_m) < tolerance_m and abs(o.v[2]) < 0.1

    def hold(self) -> None:
        """Hold the current position and heading (the vehicle's own loop; the mission loop may resume)."""
        o = self._odo()
        with self._lock:
            if self._mode in ("idle", "kill", "descend"):
                return  # nothing to hold on the ground, and a landing goes on
            self._hold_here(o, "hold")

    def resume(self) -> None:
        """Leave a hold: the mission loop's next command flies again."""
        with self._lock:
            if self._mode == "hold" and self.armed:
                self._cmd_t = self.clock()
                self._mode = "velocity"

    def land(self, timeout_s: float = 40.0) -> None:
        """Descend where we are at land_speed_mps; disarm on the ground (no descent for 0.6 s). Returns at
        once on a real drone (the descent goes on); waits for the touchdown when this process steps time."""
        o = self._odo()
        with self._lock:
            if self._mode in ("idle", "kill"):
                return
            self._hold_p, self._hold_yaw = o.p.copy(), o.yaw
            self._mode = "descend"
            self._still_since = None
        self._note("land")
        if self.drives_time:
            self.wait_landed(timeout_s)

    def wait_landed(self, timeout_s: float = 40.0) -> None:
        self._wait(lambda: self._mode != "descend", timeout_s, f"land: still descending after {timeout_s:.0f} s")
        self._wait(lambda: not self.armed, 3.0, "landed, but the FC still reports armed")

    def disarm(self, why: str = "disarm", wait_s: float = 2.0) -> None:
        """ARM switch off; returns once the FC reports disarmed (or after wait_s)."""
        with self._lock:
            self._mode, self._arm_switch = "idle", False
        self._note(why)
        try:
            self._wait(lambda: not self.armed, wait_s, "")
        except VehicleError:
            pass

    def emergency_stop(self) -> None:
        """Motors off now (the ARM switch off): the drone falls. For a drone that is already down or
        about to hurt someone."""
        with self._lock:
            self._mode, self._arm_switch = "kill", False
        self._note("emergency stop: disarmed")

    # --- what the operator sees -----------------------------------------------------------------------

    def status(self) -> VehicleStatus:
        now = self.clock()
        s = self._status
        last = self.client.last_reply_t
        link_age = None if last is None else max(0.0, now - last)
        link_ok = self.client.alive and link_age is not None and link_age < self.cfg.link_timeout_s
        flags = s.flags() if s is not None else []
        boxes = s.active_boxes(self.box_ids) if s is not None else set()
        mode = "+".join(fc.BOX_NAMES[b] for b in sorted(boxes) if b in fc.BOX_NAMES and b != fc.BOX_ARM)
        odo_age = self.odometry_age_s()
        if odo_age is None or odo_age > self.cfg.odometry_timeout_s:
            flags = [*flags, "ODOMETRY_LOST"]
        if not link_ok:
            flags = [*flags, "MSP_LINK_LOST"]
        if self._mode in ("idle", "kill") or not self._lifted:
            flags = [*flags, "on_ground"]  # the console refuses a mission until the drone is up
        with self._lock:
            sent = [t for t in self._sent if now - t < 1.0]
        return VehicleStatus(
            kind=self.kind,
            armed=fc.BOX_ARM in boxes,
            autopilot_mode=mode or "ACRO",
            link_ok=link_ok,
            heartbeat_age_s=None if link_age is None else round(link_age, 3),
            message_rate_hz=float(len(sent)),
            odometry_age_s=None if odo_age is None else round(odo_age, 3),
            battery_v=self.battery_v,
            battery_pct=self.battery_pct,
            firmware=self.firmware,
            flags=flags,
        )

    def _stop_stepping(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)

    def close(self) -> None:
        """Finish a landing under way, disarm, stop streaming RC (an armed FC would run its failsafe), and
        close the link and the odometry."""
        try:
            if self._mode == "descend" and self.client.alive:
                self.wait_landed()
        except VehicleError as e:
            log.warning("betaflight: %s", e)
        if self.armed and self.client.alive:
            self.disarm("closing the vehicle while armed: disarmed")
        self._stop_stepping()
        self.client.close()
        if isinstance(self.odometry, MavlinkOdometry):
            self.odometry.close()


def connect_betaflight(url: str, cfg, odometry_timeout_s: float = 10.0) -> BetaflightVehicle:
    """`--vehicle betaflight --connect URL`: the FC over MSP, its state from MAVLink ODOMETRY on cfg.odometry."""
    try:
        client = msp.MspClient.connect(url)
    except (OSError, ValueError) as e:
        raise VehicleError(f"cannot open the MSP link {url}: {e}") from None
    try:
        odometry = MavlinkOdometry(cfg.odometry)
    except (OSError, ValueError) as e:
        client.close()
        raise VehicleError(f"cannot listen for odometry on {cfg.odometry}: {e}") from None
    try:
        if odometry.wait(odometry_timeout_s) is None:
            raise VehicleError(
                f"no MAVLink ODOMETRY on {odometry.url} within {odometry_timeout_s:.0f} s: Betaflight has no position; "
                "a VIO or LiDAR-odometry bridge must send it there (README: Flying a real Betaflight drone)"
            )
        return BetaflightVehicle(client, odometry, cfg)
    except msp.MspError as e:
        client.close()
        odometry.close()
        raise VehicleError(f"the flight controller on {url} does not answer MSP: {e}") from None
    except BaseException:
        client.close()
        odometry.close()
        raise
