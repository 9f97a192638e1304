"""A MAVLink vehicle (PX4 offboard, ArduPilot guided) behind the Vehicle interface, as a companion computer.

Two threads own the link: a reader (state from ODOMETRY, or LOCAL_POSITION_NED + ATTITUDE; heartbeat, battery,
acknowledgements) and a writer that streams the latest setpoint as SET_POSITION_TARGET_LOCAL_NED at
``mavlink.setpoint_hz`` (>= 20 Hz) plus our heartbeat at 1 Hz. The loop's body-frame velocity goes out in the
local NED frame (rotated by the heading it was computed with: PX4's and ArduPilot's body frames differ in what
they mean, LOCAL_NED means the same to both). A loop that stops commanding for ``command_max_age_s`` gets zero
velocity streamed in its place; a process that dies stops the stream, and the autopilot's own offboard-loss
failsafe takes over. Frames on the wire are converted in vehicle/frames.py only.

The vehicle's clock is the autopilot's: ``state().t`` is the odometry's timestamp (from ``restart_clock()``),
and ``advance(dt)`` waits dt of wall time.
"""

from __future__ import annotations

import collections
import logging
import math
import threading
import time

import numpy as np

from . import frames
from .base import VehicleError, VehicleState, VehicleStatus
from .mavlink_wire import ARDUCOPTER_NUMBER, RESULTS, connection, mavlink, mode_name, px4_custom_mode
from .safety import heading_to_world

log = logging.getLogger(__name__)

VELOCITY_MASK = 0b0000_0101_1100_0111  # use vx, vy, vz and yaw_rate (ignore position, acceleration, yaw)
POSITION_MASK = 0b0000_1001_1100_0000  # use position, velocity (feed-forward) and yaw
ODOMETRY_FRESH_S = 0.5  # ODOMETRY this recent is preferred over LOCAL_POSITION_NED + ATTITUDE


def _yaw(R: np.ndarray) -> float:
    return math.atan2(R[1, 0], R[0, 0])


def _euler_ned_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """ATTITUDE's Euler angles (NED, Z-Y-X) as R (NED <- FRD)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


class MavlinkVehicle:
    kind = "mavlink"

    def __init__(self, url: str, cfg, link_timeout_s: float = 1.0, clock=time.monotonic):
        self.url = url
        self.cfg = cfg
        self.link_timeout_s = link_timeout_s
        self._now = clock
        try:
            self.conn = connection(url, cfg.source_system, cfg.source_component)
        except Exception as e:
            raise VehicleError(f"cannot open the MAVLink connection {url!r}: {e}") from None
        self._send_lock = threading.Lock()
        self._lock = threading.Lock()
        self._ack = threading.Condition()
        self._acks: dict[int, tuple[int, float]] = {}  # command -> (result, time)
        self.target_system: int | None = None
        self.target_component = 1
        self.autopilot: int | None = None
        self._hb: dict | None = None
        self._last_hb = None
        self._last_rx = None
        self._first_rx = 0.0  # when the first message of the target came (the rate's window is no older)
        self._rx_times: collections.deque = collections.deque(maxlen=2000)
        self._odom = None  # (stamp_s, p_w, v_w, R_w, rx_time) from ODOMETRY
        self._lpos = None  # (stamp_s, p_w, v_w, rx_time) from LOCAL_POSITION_NED
        self._att = None  # (R_w, rx_time) from ATTITUDE / ATTITUDE_QUATERNION
        self._sample = None  # the newest state: (stamp, p, v, R)
        self._fresh_rx = None  # when the state's stamp last advanced
        self._t0: float | None = None
        self.battery_v: float | None = None
        self.battery_pct: float | None = None
        self._battery_status_seen = False
        self.landed_state: int | None = None
        self.firmware = ""
        self.messages: collections.deque = collections.deque(maxlen=50)  # (time, severity, text)
        self._crash: str | None = None
        self._setpoint_value = None  # ("velocity", v_w, yaw_rate, t) | ("position", p_w, yaw, v_ff_w) | None
        self._stream_since: float | None = None  # when the setpoint stream began
        self._climb = None  # (z_target, speed) while taking off
        self._stale_command = False
        self._hold_requested = False
        self._next_deadline: float | None = None
        self._stop = threading.Event()
        self._reader = threading.Thread(target=self._read_loop, name="mavlink-read", daemon=True)
        self._writer = threading.Thread(target=self._write_loop, name="mavlink-write", daemon=True)
        self._reader.start()
        self._writer.start()

    # --- connecting -------------------------------------------------------------------------------

    def connect(self, timeout_s: float | None = None) -> MavlinkVehicle:
        """Wait for an autopilot's heartbeat and the first state estimate; ask for the streams we read."""
        timeout_s = self.cfg.connect_timeout_s if timeout_s is None else timeout_s
        deadline = self._now() + timeout_s
        while self._now() < deadline and self.target_system is None:
            time.sleep(0.05)
        if self.target_system is None:
            raise VehicleError(
                f"no autopilot heartbeat on {self.url} within {timeout_s:.0f} s: is the autopilot sending there "
                "(PX4 SITL sends to udp 14540, a serial link needs the right baud)?"
            )
        for msg_id, hz in (
            (mavlink.MAVLINK_MSG_ID_ODOMETRY, 50),
            (mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 50),
            (mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION, 50),
            (mavlink.MAVLINK_MSG_ID_SYS_STATUS, 2),
            (mavlink.MAVLINK_MSG_ID_BATTERY_STATUS, 1),
            (mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, 2),
        ):
            self._send_command(mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id, 1e6 / hz)
        self._send_command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
        while self._now() < deadline and self._sample is None:
            time.sleep(0.05)
        if self._sample is None:
            raise VehicleError(
                f"the autopilot on {self.url} sends no local position (ODOMETRY or LOCAL_POSITION_NED + ATTITUDE) "
                f"within {timeout_s:.0f} s: offboard flight needs a position estimate (vision, mocap, flow, GPS)"
            )
        # which firmware, for the record: asked once more if the first answer was lost; not worth a longer wait
        for _ in range(2):
            wait_until = min(deadline, self._now() + 0.5)
            while self._now() < wait_until and not self.firmware:
                time.sleep(0.02)
            if self.firmware:
                break
            self._send_command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
        self.restart_clock()
        return self

    def restart_clock(self) -> None:
        """t = 0 now (the flight's start), on the autopilot's clock."""
        with self._lock:
            if self._sample is not None:
                self._t0 = self._sample[0]

    # --- the reader -------------------------------------------------------------------------------

    def _read_loop(self) -> None:
        while not self._stop.is_set():
            try:
                msg = self.conn.recv_match(blocking=True, timeout=0.05)
            except Exception as e:  # a serial device unplugged, a socket error: keep trying
                log.debug("mavlink read: %s", e)
                time.sleep(0.05)
                continue
            if msg is None:
                continue
            try:
                self._handle(msg)
            except Exception:
                log.exception("mavlink: cannot handle %s", msg.get_type())

    def _handle(self, msg) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            return
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        now = self._now()
        if self.target_system is None:
            if (
                kind == "HEARTBEAT"
                and msg.autopilot != mavlink.MAV_AUTOPILOT_INVALID
                and msg.type not in (mavlink.MAV_TYPE_GCS, mavlink.MAV_TYPE_ONBOARD_CONTROLLER)
            ):
                self.target_system, self.target_component = src
                self.autopilot = msg.autopilot
            else:
                return
        if src[0] != self.target_system:
            return
        if self._last_rx is None:
            self._first_rx = now
        self._last_rx = now
        self._rx_times.append(now)
        if kind == "HEARTBEAT":
            if src[1] != self.target_component:
                return
            self._last_hb = now
            self._hb = {
                "armed": bool(msg.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED),
                "mode": mode_name(self.autopilot, msg.custom_mode),
                "custom_mode": msg.custom_mode,
                "system_status": msg.system_status,
            }
        elif kind == "ODOMETRY":
            self._on_odometry(msg, now)
        elif kind == "LOCAL_POSITION_NED":
            p = frames.ned_to_world([msg.x, msg.y, msg.z])
            v = frames.ned_to_world([msg.vx, msg.vy, msg.vz])
            self._lpos = (msg.time_boot_ms * 1e-3, p, v, now)
            self._compose(now)
        elif kind == "ATTITUDE_QUATERNION":
            self._att = (
                frames.rotation_ned_frd_to_world_flu(frames.quat_wxyz_to_matrix([msg.q1, msg.q2, msg.q3, msg.q4])),
                now,
            )
        elif kind == "ATTITUDE":
            if self._att is None or now - self._att[1] > 0.2:  # the quaternion, when it comes, is preferred
                R = _euler_ned_to_matrix(msg.roll, msg.pitch, msg.yaw)
                self._att = (frames.rotation_ned_frd_to_world_flu(R), now)
        elif kind == "SYS_STATUS":
            if not self._battery_status_seen:
                self.battery_v = None if msg.voltage_battery in (0, 65535) else msg.voltage_battery / 1000.0
                self.battery_pct = None if msg.battery_remaining < 0 else float(msg.battery_remaining)
        elif kind == "BATTERY_STATUS":
            self._battery_status_seen = True
            cells = [c for c in msg.voltages if c != 65535]
            self.battery_v = round(sum(cells) / 1000.0, 3) if cells else None
            self.battery_pct = None if msg.battery_remaining < 0 else float(msg.battery_remaining)
        elif kind == "EXTENDED_SYS_STATE":
            self.landed_state = msg.landed_state
        elif kind == "COMMAND_ACK":
            with self._ack:
                self._acks[msg.command] = (msg.result, now)
                self._ack.notify_all()
        elif kind == "STATUSTEXT":
            text = msg.text if isinstance(msg.text, str) else msg.text.decode(errors="replace")
            text = text.rstrip("\x00")
            self.messages.append((now, msg.severity, text))
            level = logging.WARNING if msg.severity <= mavlink.MAV_SEVERITY_WARNING else logging.INFO
            log.log(level, "autopilot: %s", text)
            if msg.severity <= mavlink.MAV_SEVERITY_CRITICAL and "crash" in text.lower():
                self._crash = text  # ArduPilot's "Crash: Disarming", the sim-vehicle's contact report
        elif kind == "AUTOPILOT_VERSION":
            v = msg.flight_sw_version
            name = {mavlink.MAV_AUTOPILOT_PX4: "PX4", mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA: "ArduPilot"}.get(
                self.autopilot, "autopilot"
            )
            self.firmware = f"{name} v{(v >> 24) & 0xFF}.{(v >> 16) & 0xFF}.{(v >> 8) & 0xFF}"

    def _on_odometry(self, msg, now: float) -> None:
        if msg.frame_id not in (mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_FRAME_LOCAL_FRD):
            return  # a pose in some other frame is not ours to fly on
        R_nf = frames.quat_wxyz_to_matrix(msg.q)
        p = frames.ned_to_world([msg.x, msg.y, msg.z])
        v = np.array([msg.vx, msg.vy, msg.vz], dtype=float)
        if msg.child_frame_id in (mavlink.MAV_FRAME_BODY_FRD, mavlink.MAV_FRAME_BODY_NED):
            v = R_nf @ v  # the twist in the body frame (PX4's choice) -> NED
        self._odom = (msg.time_usec * 1e-6, p, frames.ned_to_world(v), frames.rotation_ned_frd_to_world_flu(R_nf), now)
        self._compose(now)

    def _compose(self, now: float) -> None:
        """The newest state: ODOMETRY when it flows, else LOCAL_POSITION_NED with the latest attitude."""
        if self._odom is not None and now - self._odom[4] < ODOMETRY_FRESH_S:
            stamp, p, v, R, _ = self._odom
        elif self._lpos is not None and self._att is not None:
            stamp, p, v, _ = self._lpos
            R = self._att[0]
        else:
            return
        with self._lock:
            if self._sample is None or stamp > self._sample[0] + 1e-9 or stamp < self._sample[0] - 5.0:
                self._fresh_rx = now  # the estimate moved on (a jump back of seconds: the autopilot rebooted)
                if self._t0 is not None and stamp < self._sample[0] - 5.0:
                    self._t0 = stamp
            self._sample = (stamp, p, v, R)

    # --- the writer -------------------------------------------------------------------------------

    @property
    def _setpoint(self):
        return self._setpoint_value

    @_setpoint.setter
    def _setpoint(self, value) -> None:
        if value is None:
            self._stream_since = None
        elif self._setpoint_value is None:
            self._stream_since = self._now()
        self._setpoint_value = value

    def _write_loop(self) -> None:
        period = 1.0 / self.cfg.setpoint_hz
        next_hb = 0.0
        next_t = self._now()
        while not self._stop.is_set():
            now = self._now()
            if now >= next_hb:
                next_hb = now + 1.0
                self._send(
                    "heartbeat_send",
                    mavlink.MAV_TYPE_ONBOARD_CONTROLLER,
                    mavlink.MAV_AUTOPILOT_INVALID,
                    0,
                    0,
                    mavlink.MAV_STATE_ACTIVE,
                )
            if self.target_system is not None:
                self._send_setpoint(now)
            next_t = max(next_t + period, now)
            self._stop.wait(max(0.0, next_t - self._now()))

    def _send_setpoint(self, now: float) -> None:
        sp = self._setpoint
        if sp is None:
            return
        boot_ms = int(now * 1000) & 0xFFFFFFFF
        if sp[0] == "velocity":
            _, v_w, rate, t_cmd = sp
            if now - t_cmd > self.cfg.command_max_age_s:
                if not self._stale_command:
                    log.warning("mavlink: no command for %.1f s: streaming zero velocity", now - t_cmd)
                self._stale_command = True
                v_w, rate = np.zeros(3), 0.0
            else:
                self._stale_command = False
            v = frames.world_to_ned(v_w)
            yaw_rate_ned = float(frames.body_to_frd([0.0, 0.0, rate])[2])
            self._send(
                "set_position_target_local_ned_send",
                boot_ms,
                self.target_system,
                self.target_component,
                mavlink.MAV_FRAME_LOCAL_NED,
                VELOCITY_MASK,
                0.0,
                0.0,
                0.0,
                float(v[0]),
                float(v[1]),
                float(v[2]),
                0.0,
                0.0,
                0.0,
                0.0,
                yaw_rate_ned,
            )
            return
        _, p_w, yaw, v_ff = sp
        if self._climb is not None and self._sample is not None:  # take-off: the target rises at the climb rate
            z_target, speed = self._climb
            dz = z_target - p_w[2]
            step = math.copysign(min(abs(dz), speed / self.cfg.setpoint_hz), dz)
            p_w = np.array([p_w[0], p_w[1], p_w[2] + step])
            v_ff = np.array([0.0, 0.0, speed if abs(dz) > 1e-3 else 0.0]) * math.copysign(1.0, dz)
            self._setpoint = ("position", p_w, yaw, v_ff)
        p = frames.world_to_ned(p_w)
        v = frames.world_to_ned(v_ff)
        self._send(
            "set_position_target_local_ned_send",
            boot_ms,
            self.target_system,
            self.target_component,
            mavlink.MAV_FRAME_LOCAL_NED,
            POSITION_MASK,
            float(p[0]),
            float(p[1]),
            float(p[2]),
            float(v[0]),
            float(v[1]),
            float(v[2]),
            0.0,
            0.0,
            0.0,
            frames.yaw_world_to_ned(yaw),
            0.0,
        )

    def _send(self, method: str, *args) -> None:
        try:
            with self._send_lock:
                getattr(self.conn.mav, method)(*args)
        except Exception as e:  # the link is down: the safety layer sees it from the silence
            log.debug("mavlink send %s: %s", method, e)

    # --- commands ---------------------------------------------------------------------------------

    def _send_command(self, command: int, *params: float, confirmation: int = 0) -> None:
        p = list(params) + [0.0] * (7 - len(params))
        self._send("command_long_send", self.target_system, self.target_component, command, confirmation, *p)

    def _command(self, command: int, *params: float, attempts: int = 3) -> int:
        """Send a COMMAND_LONG and return the autopilot's result (IN_PROGRESS waits on)."""
        name = mavlink.enums["MAV_CMD"][command].name if command in mavlink.enums["MAV_CMD"] else str(command)
        if self.target_system is None:
            raise VehicleError(f"{name}: no autopilot connected")
        for attempt in range(attempts):
            sent = self._now()
            self._send_command(command, *params, confirmation=attempt)
            deadline = sent + self.cfg.ack_timeout_s
            with self._ack:
                while True:
                    got = self._acks.get(command)
                    if got is not None and got[1] >= sent:
                        if got[0] == mavlink.MAV_RESULT_IN_PROGRESS:
                            deadline = self._now() + 5 * self.cfg.ack_timeout_s
                            self._acks.pop(command, None)
                        else:
                            return got[0]
                    left = deadline - self._now()
                    if left <= 0:
                        break
                    self._ack.wait(left)
        raise VehicleError(f"no answer to {name} from the autopilot after {attempts} tries: is the link up?")

    def _require(self, what: str, command: int, *params: float) -> None:
        since = self._now()
        result = self._command(command, *params)
        if result != mavlink.MAV_RESULT_ACCEPTED:
            deadline = self._now() + 0.3  # the autopilot's reason (a STATUSTEXT) may trail its answer

            def warnings():
                return [text for t, sev, text in list(self.messages) if t >= since - 0.5 and sev <= 4]

            while not warnings() and self._now() < deadline:
                time.sleep(0.02)
            said = warnings()
            extra = f" ({'; '.join(said[-2:])})" if said else ""
            raise VehicleError(f"the autopilot refused {what}: {RESULTS.get(result, result)}{extra}")

    def _wait(self, pred, timeout_s: float, what: str) -> None:
        deadline = self._now() + timeout_s
        while self._now() < deadline:
            if pred():
                return
            time.sleep(0.02)
        raise VehicleError(f"{what} (waited {timeout_s:.1f} s)")

    def _set_mode(self, name: str) -> None:
        armed = mavlink.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | armed
        if self.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA:
            ardu = {"OFFBOARD": "GUIDED", "AUTO.LOITER": "LOITER", "AUTO.LAND": "LAND"}.get(name, name)
            self._require(f"mode {ardu}", mavlink.MAV_CMD_DO_SET_MODE, base, ARDUCOPTER_NUMBER[ardu])
            target = ardu
        else:
            custom = px4_custom_mode(name)
            self._require(
                f"mode {name}", mavlink.MAV_CMD_DO_SET_MODE, base, (custom >> 16) & 0xFF, (custom >> 24) & 0xFF
            )
            target = name
        self._wait(lambda: self.mode == target, 2.0, f"the autopilot accepted {target} but does not report it")

    @property
    def armed(self) -> bool:
        return bool(self._hb and self._hb["armed"])

    @property
    def mode(self) -> str:
        return self._hb["mode"] if self._hb else ""

    @property
    def offboard_mode(self) -> str:
        return "GUIDED" if self.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA else "OFFBOARD"

    def _hold_here_setpoint(self) -> None:
        st = self.state()
        self._climb = None
        self._setpoint = ("position", st.p.copy(), st.yaw, np.zeros(3))

    def start_offboard(self) -> None:
        """Stream a hold-here setpoint first (PX4 refuses offboard without a stream), then switch."""
        if self._setpoint is None:
            self._hold_here_setpoint()
        warm = max(0.5, 10.0 / self.cfg.setpoint_hz)  # PX4 wants a stream, not one setpoint, before it switches
        left = (self._stream_since or self._now()) + warm - self._now()
        if left > 0:
            time.sleep(left)
        if self.mode != self.offboard_mode:
            try:
                self._set_mode(self.offboard_mode)
            except VehicleError as e:
                if "TEMPORARILY_REJECTED" not in str(e):
                    raise
                time.sleep(warm)  # once more: the stream may have only just reached the autopilot
                self._set_mode(self.offboard_mode)
        self._hold_requested = False

    # --- RealVehicle ------------------------------------------------------------------------------

    def arm(self) -> None:
        if self.armed:
            return
        self._require("arming", mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)
        self._wait(lambda: self.armed, 3.0, "the autopilot accepted arming but does not report armed")

    def takeoff(self, z_m: float) -> None:
        if not self.armed:
            raise VehicleError("take-off needs the motors armed: arm first")
        st = self.state()
        if self.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA:
            self._set_mode("GUIDED")
            self._require("take-off", mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, float("nan"), 0, 0, float(z_m - st.p[2]))
            self._setpoint = ("position", np.array([st.p[0], st.p[1], float(z_m)]), st.yaw, np.zeros(3))
            return
        self._setpoint = ("position", st.p.copy(), st.yaw, np.zeros(3))
        self._climb = None
        self.start_offboard()
        self._climb = (float(z_m), self.cfg.takeoff_speed_mps)

    def takeoff_reached(self, z_m: float, tolerance_m: float = 0.15) -> bool:
        st = self.state()
        return abs(st.p[2] - z_m) < tolerance_m and abs(st.v[2]) < 0.25

    def hold(self) -> None:
        self._hold_requested = True
        self._set_mode("AUTO.LOITER")

    def resume(self) -> None:
        """Back to offboard after a hold we asked for; a mode the pilot chose since is left alone."""
        hold = "LOITER" if self.autopilot == mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA else "AUTO.LOITER"
        if self.mode != hold:
            raise VehicleError(f"the autopilot is in {self.mode}, not the hold we asked for: not taking over")
        self._hold_here_setpoint()
        self.start_offboard()

    def land(self) -> None:
        self._require("landing", mavlink.MAV_CMD_NAV_LAND, 0, 0, 0, float("nan"), 0, 0, 0)
        self._setpoint = None
        self._climb = None

    def emergency_stop(self) -> None:
        self._setpoint = None
        self._climb = None
        self._require("the emergency stop", mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0.0, 21196.0)  # forced

    # --- Vehicle ----------------------------------------------------------------------------------

    def state(self) -> VehicleState:
        with self._lock:
            s = self._sample
            t0 = self._t0
        if s is None:
            raise VehicleError("no state estimate from the autopilot yet")
        stamp, p, v, R = s
        return VehicleState(
            t=stamp - (t0 if t0 is not None else stamp), p=p.copy(), v=v.copy(), yaw=_yaw(R), R=R.copy()
        )

    def command(self, v_body: np.ndarray, yaw_rate: float) -> None:
        with self._lock:
            s = self._sample
        yaw = _yaw(s[3]) if s is not None else 0.0
        self._climb = None
        self._setpoint = ("velocity", heading_to_world(np.asarray(v_body, float), yaw), float(yaw_rate), self._now())

    def advance(self, dt: float) -> None:
        """Wait until dt after the previous deadline (wall time); a loop far behind starts afresh."""
        now = self._now()
        if self._next_deadline is None or now - self._next_deadline > 0.25:
            self._next_deadline = now
        self._next_deadline += dt
        left = self._next_deadline - self._now()
        if left > 0:
            time.sleep(left)

    def collided(self) -> bool:
        return self._crash is not None

    @property
    def contact_geom(self) -> str | None:
        return self._crash

    def status(self) -> VehicleStatus:
        now = self._now()
        hb_age = None if self._last_hb is None else round(now - self._last_hb, 3)
        rx_age = None if self._last_rx is None else now - self._last_rx
        while self._rx_times and now - self._rx_times[0] > 2.0:
            self._rx_times.popleft()
        # the last 2 s, or the time since the first message when the link is younger (it read half the rate
        # a second after connecting)
        window = 2.0 if self._last_rx is None else min(2.0, max(now - self._first_rx, 0.5))
        flags = []
        if self.landed_state is not None:
            flags.append(
                {1: "on_ground", 2: "in_air", 3: "taking_off", 4: "landing"}.get(self.landed_state, "landed_unknown")
            )
        if self._hb and self._hb["system_status"] in (mavlink.MAV_STATE_CRITICAL, mavlink.MAV_STATE_EMERGENCY):
            flags.append("failsafe")
        if self._stale_command:
            flags.append("stale_command")
        return VehicleStatus(
            kind=self.kind,
            armed=self.armed,
            autopilot_mode=self.mode,
            link_ok=rx_age is not None and rx_age < self.link_timeout_s,
            heartbeat_age_s=hb_age,
            message_rate_hz=round(len(self._rx_times) / window, 1),
            odometry_age_s=None if self._fresh_rx is None else round(now - self._fresh_rx, 3),
            battery_v=self.battery_v,
            battery_pct=self.battery_pct,
            firmware=self.firmware,
            flags=flags,
        )

    def close(self) -> None:
        self._stop.set()
        for th in (self._writer, self._reader):
            if th.is_alive() and th is not threading.current_thread():
                th.join(timeout=1.0)
        try:
            self.conn.close()
        except Exception:
            pass
