"""BetaflightVehicle: a Betaflight FC flown over MSP by the companion computer, its state from odometry.

One control thread (``rc_rate_hz``) owns the sticks: it turns the latest command into ANGLE-mode sticks
(outer_loop.py) with the newest odometry and streams them as MSP_SET_RAW_RC without waiting for the acks;
every few frames it polls MSP_STATUS_EX (armed, flight modes, arming-disable flags). What happens when
something is lost:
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

from ..base import VehicleState, VehicleStatus
from . import fc, msp
from .odometry import MavlinkOdometry, Odometry
from .outer_loop import AngleOuterLoop, Sticks, centred

log = logging.getLogger(__name__)

COMMAND_STALE_S = 0.5
SPOOL_UP_PER_S = 0.12  # throttle ramp while waiting for lift-off
STATUS_PERIOD_S = 0.1  # MSP_STATUS_EX poll (armed, modes, flags)


class VehicleError(RuntimeError):
    """An action the vehicle cannot do now (arming refused, no odometry, link down); says why."""


class BetaflightVehicle:
    kind = "betaflight"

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
        self.epoch = time.monotonic()
        # the planner holds the GIL between torch ops; the RC and odometry threads must get it within 1 ms,
        # not the default 5 ms (a late odometry sample is a delay inside the outer loop)
        sys.setswitchinterval(min(sys.getswitchinterval(), 0.001))
        self._lock = threading.Lock()
        # what the control thread flies: "idle" (disarmed, sticks low), "velocity" (the loop's commands),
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
        self._sticks: Sticks = centred()
        self._status: fc.FcStatus | None = None
        self._status_t: float | None = None
        self._sent = deque(maxlen=100)
        self.events: list[tuple[float, str]] = []  # every action with its reason, for the record
        self.trace: deque = deque(maxlen=20000)  # (t, z, vz, hover, throttle_us) for tuning and tests
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._control_loop, name="betaflight-rc", daemon=True)
        self._thread.start()
        # status polls wait for a round trip (10-70 ms on a busy machine): never in the RC stream's thread
        self._status_thread = threading.Thread(target=self._status_loop, name="betaflight-status", daemon=True)
        self._status_thread.start()

    # --- time and state -------------------------------------------------------------------------------

    def now(self) -> float:
        return time.monotonic() - self.epoch

    def reset_clock(self) -> None:
        """The vehicle's clock reads 0 now (a mission's time starts after takeoff)."""
        self.epoch = time.monotonic()

    def _odo(self) -> Odometry:
        o = self.odometry.latest()
        if o is None:
            raise VehicleError(f"no odometry has arrived on {getattr(self.odometry, 'url', 'the odometry source')}")
        return o

    def state(self) -> VehicleState:
        o = self._odo()
        return VehicleState(t=self.now(), p=o.p.copy(), v=o.v.copy(), yaw=o.yaw, R=o.R.copy())

    def command(self, v_body: np.ndarray, yaw_rate: float) -> None:
        with self._lock:
            self._v_cmd = np.asarray(v_body, dtype=float).copy()
            self._r_cmd = float(yaw_rate)
            self._cmd_t = time.monotonic()
            if self._mode in ("hold", "climb") and self.armed:
                self._mode = "velocity"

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

    def collided(self) -> bool:
        return False  # a real drone has no contact sensor; the SITL vehicle reports MuJoCo's contacts

    # --- the control thread ---------------------------------------------------------------------------

    def _note(self, what: str) -> None:
        self.events.append((round(self.now(), 3), what))
        log.info("betaflight: %s", what)

    def _control_loop(self) -> None:
        n = 0
        next_t = time.monotonic()
        while not self._stop.is_set():
            next_t += self.dt
            try:
                self._control_step()
            except msp.MspError as e:
                if n % 50 == 0:
                    log.warning("betaflight: %s", e)
            except Exception:  # a bug must not silence the RC stream's owner without a word
                log.exception("betaflight control step failed")
            n += 1
            pause = next_t - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            elif pause < -0.2:
                next_t = time.monotonic()  # fell far behind (a stall): restart the schedule

    def _status_loop(self) -> None:
        while not self._stop.wait(STATUS_PERIOD_S):
            try:
                self._poll_status()
            except msp.MspError:
                pass  # the link watch (status().link_ok) reports it
            except Exception:
                log.exception("betaflight status poll failed")

    def _control_step(self) -> None:
        now = time.monotonic()
        o = self.odometry.latest()
        odo_ok = o is not None and now - o.received_monotonic < self.cfg.odometry_timeout_s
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
                v_cmd, r_cmd = self._point_velocity(o, np.array([hold_p[0], hold_p[1], target_z]), hold_yaw)
                v_cmd[2] = float(np.clip(v_cmd[2], -self.cfg.takeoff_speed_mps, self.cfg.takeoff_speed_mps))
                if not self._lifted:
                    # spool up slowly until the drone leaves the ground: the throttle it lifts at is the first
                    # real hover estimate (an integrator winding up on the ground would overshoot by metres)
                    if o.p[2] > hold_p[2] + 0.04 or o.v[2] > 0.15:
                        self._lifted = True
                        self.outer.hover *= 0.92  # the lift-off is seen late (motor lag, RC smoothing)
                        self.outer.hover_band = (0.85 * self.outer.hover, 1.15 * self.outer.hover)
                        self._note(f"lift-off at throttle {self.outer.hover:.2f}")
                    else:
                        self.outer.hover = min(self.outer.hover + SPOOL_UP_PER_S * self.dt, 0.9)
            elif mode == "descend":
                v_cmd, r_cmd = self._point_velocity(o, hold_p, hold_yaw)
                v_cmd[2] = -self.cfg.land_speed_mps
            # learn the hover throttle only in the air (on the ground the velocity error means nothing)
            airborne = self.armed and self._lifted and (mode != "descend" or abs(o.v[2]) > 0.05)
            sticks = self.outer.sticks(v_cmd, r_cmd, o.v, o.yaw, self.dt, learn=airborne)
        self._sticks = sticks
        if o is not None:
            z, vz = float(o.p[2]), float(o.v[2])
            self.trace.append((now - self.epoch, z, vz, self.outer.hover, sticks.throttle_us, mode))
        arm = self._arm_switch and mode != "kill"
        aux = [self.applied.arm_us if arm else self.applied.disarm_us, self.applied.angle_us, 1500, 1500]
        self.client.send(msp.MSP_SET_RAW_RC, fc.rc_frame(sticks.as_list() + aux, self.rc_map))
        with self._lock:
            self._sent.append(now)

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

    def _poll_status(self) -> None:
        self._status = fc.decode_status_ex(self.client.request(msp.MSP_STATUS_EX, timeout_s=0.5))
        self._status_t = time.monotonic()
        if self._mode not in ("idle", "kill") and not self.armed and self._arm_switch:
            self._note(f"the FC disarmed itself (flags: {', '.join(self._status.flags()) or 'none'})")
            with self._lock:
                self._mode = "idle"
                self._arm_switch = False

    # --- what the operator / safety layer can do ----------------------------------------------------

    @property
    def armed(self) -> bool:
        s = self._status
        return s is not None and fc.BOX_ARM in s.active_boxes(self.box_ids)

    def fc_status(self, fresh: bool = False) -> fc.FcStatus:
        """The latest MSP_STATUS_EX; fresh: one polled after this call (waits up to 2 s for it)."""
        t_asked = time.monotonic()
        deadline = t_asked + 2.0
        while self._status is None or (fresh and (self._status_t or 0) < t_asked):
            if time.monotonic() > deadline:
                raise VehicleError(f"no status from the FC for 2 s ({self.client.error or 'no answer'})")
            time.sleep(0.02)
        return self._status

    def _wait(self, cond, timeout_s: float, what: str) -> None:
        deadline = time.monotonic() + timeout_s
        while not cond():
            if time.monotonic() > deadline:
                raise VehicleError(what)
            time.sleep(0.02)

    def arm(self, timeout_s: float = 15.0) -> None:
        """Wait for the arming-disable flags to clear (boot grace, calibration, RX), then flip the ARM switch."""
        self._odo()
        with self._lock:
            self._mode, self._arm_switch = "idle", False

        def ready():
            try:
                flags = set(self.fc_status(fresh=True).flags()) - {"ARM_SWITCH"}
            except VehicleError:
                return False  # no status this time: ask again until the deadline
            return not flags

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
            self._wait(lambda: fc.BOX_ARM in self.fc_status(fresh=True).active_boxes(self.box_ids), 3.0, "")
        except VehicleError:
            flags = ", ".join(self.fc_status(fresh=True).flags())
            with self._lock:
                self._arm_switch = False
            raise VehicleError(f"the FC did not arm (flags: {flags or 'none'})") from None
        self.outer.hover = 0.5 * self.outer.hover0  # takeoff spools up from here
        self.outer.hover_band = (0.08, 0.9)
        self._lifted = False
        self._note("armed")

    def takeoff(self, z_m: float, timeout_s: float = 20.0) -> None:
        """Climb straight up to height z_m (world frame) and hold there."""
        if not self.armed:
            raise VehicleError("take off: not armed")
        o = self._odo()
        with self._lock:
            self._hold_p, self._hold_yaw, self._target_z = o.p.copy(), o.yaw, float(z_m)
            self._mode = "climb"
        self._note(f"take off to z = {z_m:.2f} m")
        self._wait(
            lambda: abs(self._odo().p[2] - z_m) < 0.15 and abs(self._odo().v[2]) < 0.2,
            timeout_s,
            f"take off: z = {z_m:.2f} m not reached in {timeout_s:.0f} s (at {self._odo().p[2]:.2f} m, "
            f"flags: {', '.join(self.status().flags) or 'none'})",
        )
        with self._lock:
            self._hold_p = np.array([self._hold_p[0], self._hold_p[1], z_m])
            self._mode = "hold"

    def hold(self) -> None:
        """Hold the current position and heading (the vehicle's own loop; the mission loop may resume)."""
        o = self._odo()
        with self._lock:
            self._hold_here(o, "hold")

    def land(self, timeout_s: float = 30.0) -> None:
        """Descend where we are at land_speed_mps; disarm once on the ground (no descent for 0.6 s)."""
        o = self._odo()
        with self._lock:
            self._hold_p, self._hold_yaw = o.p.copy(), o.yaw
            self._mode = "descend"
        self._note("land")
        still_since = [None]

        def landed():
            if not self.armed:
                return True
            vz = self._odo().v[2]
            if abs(vz) < 0.05:
                still_since[0] = still_since[0] or time.monotonic()
                return time.monotonic() - still_since[0] > 0.6
            still_since[0] = None
            return False

        self._wait(landed, timeout_s, f"land: still descending after {timeout_s:.0f} s")
        self.disarm("landed")

    def disarm(self, why: str = "disarm", wait_s: float = 2.0) -> None:
        """ARM switch off; returns once the FC reports disarmed (or after wait_s)."""
        with self._lock:
            self._mode, self._arm_switch = "idle", False
        self._note(why)
        deadline = time.monotonic() + wait_s
        while self.armed and self.client.alive and time.monotonic() < deadline:
            try:
                self.fc_status(fresh=True)
            except VehicleError:
                break

    def emergency_stop(self) -> None:
        """Motors off now (the ARM switch off): the drone falls. For a drone that is already down or
        about to hurt someone."""
        with self._lock:
            self._mode, self._arm_switch = "kill", False
        self._note("emergency stop: disarmed")

    # --- what the operator sees -----------------------------------------------------------------------

    def status(self) -> VehicleStatus:
        now = time.monotonic()
        s = self._status
        last = self.client.last_reply_monotonic
        link_age = None if last is None else now - last
        link_ok = self.client.alive and link_age is not None and link_age < self.cfg.link_timeout_s
        flags = s.flags() if s is not None else []
        boxes = s.active_boxes(self.box_ids) if s is not None else set()
        mode = "+".join(fc.BOX_NAMES[b] for b in sorted(boxes) if b in fc.BOX_NAMES and b != fc.BOX_ARM)
        odo_age = self.odometry.age_s()
        if odo_age is None or odo_age > self.cfg.odometry_timeout_s:
            flags = [*flags, "ODOMETRY_LOST"]
        if not link_ok:
            flags = [*flags, "MSP_LINK_LOST"]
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
            firmware=self.firmware,
            flags=flags,
        )

    def close(self) -> None:
        """Stop streaming RC (an armed FC then runs its failsafe) and close the link and the odometry."""
        if self.armed:
            self.disarm("closing the vehicle while armed: disarmed")
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._status_thread.join(timeout=2.0)
        self.client.close()
        if isinstance(self.odometry, MavlinkOdometry):
            self.odometry.close()
