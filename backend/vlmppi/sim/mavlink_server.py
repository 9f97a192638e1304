"""`vlmppi sim-vehicle`: the MuJoCo quadrotor as a MAVLink vehicle, in real time, with its FPV camera over HTTP.

It speaks as PX4 SITL does (system 1, component 1, autopilot PX4; it sends to the companion's port, 14540 by
default): HEARTBEAT, SYS_STATUS and BATTERY_STATUS (a simulated 4S battery), ODOMETRY (pose NED, twist in body
FRD, as PX4 streams it), LOCAL_POSITION_NED, ATTITUDE(_QUATERNION), EXTENDED_SYS_STATE, GLOBAL_POSITION_INT and
HOME_POSITION (a fixed origin), COMMAND_ACK for every command, the PARAM protocol for its PX4 parameters,
SET_MESSAGE_INTERVAL and REQUEST_MESSAGE. The mode logic is sim/autopilot.py.

``--autopilot ardupilot`` makes it speak as ArduCopter does instead: autopilot ARDUPILOTMEGA with ArduCopter's
mode numbers, its parameters, no ODOMETRY stream (a companion reads LOCAL_POSITION_NED + ATTITUDE, and a
request for ODOMETRY is UNSUPPORTED), NAV_TAKEOFF's altitude above home.
"""

from __future__ import annotations

import logging
import math
import threading
import time

import numpy as np

from ..config import Settings
from ..vehicle import frames
from ..vehicle.mavlink_wire import ARDUCOPTER, ARDUCOPTER_NUMBER, connection, mavlink, px4_custom_mode, px4_mode_name
from ..world.scene import Scene
from .autopilot import SimAutopilot
from .http_camera import CameraServer, FrameBox
from .vehicle import MujocoVehicle

log = logging.getLogger(__name__)
ORIGIN = (47.397742, 8.545594, 488.0)  # lat, lon, alt AMSL of the world origin (PX4 SITL's default home)
PX4_VERSION = (1 << 24) | (15 << 16) | (0 << 8) | 255  # reported as v1.15.0 (release)
ARDUPILOT_VERSION = (4 << 24) | (5 << 16) | (7 << 8) | 255  # reported as ArduCopter 4.5.7 (official)
ARDUPILOT_UNSTREAMED = ("ODOMETRY", "ATTITUDE_QUATERNION")  # ArduCopter does not send these to a companion
REST_HEIGHT_M = 0.03  # the frame's lowest point is 25 mm below its centre
DEFAULT_RATES_HZ = {
    "HEARTBEAT": 1.0,
    "SYS_STATUS": 2.0,
    "BATTERY_STATUS": 1.0,
    "ODOMETRY": 30.0,
    "LOCAL_POSITION_NED": 30.0,
    "ATTITUDE": 30.0,
    "ATTITUDE_QUATERNION": 30.0,
    "EXTENDED_SYS_STATE": 2.0,
    "GLOBAL_POSITION_INT": 5.0,
    "GPS_RAW_INT": 1.0,
    "HOME_POSITION": 0.5,
    "VFR_HUD": 4.0,
}
SENSORS = (
    mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG
    | mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | mavlink.MAV_SYS_STATUS_SENSOR_GPS
    | mavlink.MAV_SYS_STATUS_SENSOR_VISION_POSITION
    | mavlink.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | mavlink.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | mavlink.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    | mavlink.MAV_SYS_STATUS_SENSOR_BATTERY
)


def calibration_yaml(settings: Settings) -> str:
    c = settings.camera
    return (
        "# vlmppi camera calibration: the sim-vehicle's FPV camera (ROS camera_info layout + extrinsics)\n"
        f"image_width: {c.width}\nimage_height: {c.height}\n"
        f"camera_matrix: {{rows: 3, cols: 3, data: [{c.fx}, 0.0, {c.cx}, 0.0, {c.fy}, {c.cy}, 0.0, 0.0, 1.0]}}\n"
        "distortion_model: plumb_bob\n"
        "distortion_coefficients: {rows: 1, cols: 5, data: [0.0, 0.0, 0.0, 0.0, 0.0]}\n"
        "# the camera in the body frame (x forward, y left, z up), metres; pitched down by pitch_deg\n"
        f"t_bc_m: [{c.t_bc_m[0]}, {c.t_bc_m[1]}, {c.t_bc_m[2]}]\npitch_deg: {c.pitch_deg}\n"
    )


class SimVehicleServer:
    def __init__(
        self,
        settings: Settings,
        scene: Scene,
        mavlink_url: str,
        camera_port: int | None,
        camera_host: str = "127.0.0.1",
        fps: float = 15.0,
        params: dict | None = None,
        refuse_offboard: bool = False,
        autopilot: str = "px4",
    ):
        self.settings = settings
        self.scene = scene
        m = scene.mission
        d = m.goal - m.start
        yaw = math.atan2(d[1], d[0])
        floor = self._floor_z(scene)
        start = np.array([m.start[0], m.start[1], floor + REST_HEIGHT_M])
        self.vehicle = MujocoVehicle(scene, settings, start=start, yaw=yaw)
        self.ap = SimAutopilot(self.vehicle, params=params, refuse_offboard=refuse_offboard, personality=autopilot)
        self.conn = connection(mavlink_url, 1, 1)
        self.url = mavlink_url
        self.rates = dict(DEFAULT_RATES_HZ)
        if self.ap.ardupilot:
            self.rates = {k: v for k, v in self.rates.items() if k not in ARDUPILOT_UNSTREAMED}
        self._next_send = {k: 0.0 for k in self.rates}
        self.fps = fps
        self.frames = FrameBox()
        self.camera = None
        if camera_port:
            self.camera = CameraServer(camera_host, camera_port, self.frames, self.status, calibration_yaml(settings))
        self._frozen = None  # the odometry sample a frozen estimator keeps sending
        self._stop = False
        self._next_frame = 0.0
        self._render_thread: threading.Thread | None = None
        self._pose_cond = threading.Condition()
        self._pose = None
        self.messages_in = 0

    @staticmethod
    def _floor_z(scene: Scene) -> float:
        import mujoco

        planes = [g.pos[2] for g in scene.geoms if g.type == mujoco.mjtGeom.mjGEOM_PLANE]
        return float(max(planes)) if planes else float(scene.bounds()[0][2])

    # --- the loop -----------------------------------------------------------------------------------

    def status(self) -> dict:
        return {**self.ap.status(), "mavlink": self.url, "messages_in": self.messages_in}

    def stop(self) -> None:
        self._stop = True

    def run(self) -> None:
        if self.camera is not None:
            self.camera.start()
        dt = self.vehicle.dt
        wall0, sim0 = time.monotonic(), self.vehicle.time
        try:
            while not self._stop:
                target = sim0 + (time.monotonic() - wall0)
                lag = target - self.vehicle.time
                if lag > 0.25:  # the machine stalled us: slow down (as a lockstep SITL would) instead of sprinting
                    wall0, sim0 = time.monotonic(), self.vehicle.time
                    lag = 0.0
                n = int(lag / dt)
                while n > 0:
                    k = min(n, 5)  # the mode logic at 100 Hz, the flight controller at every physics step
                    self.ap.step(k)
                    n -= k
                    self._receive()
                self._receive()
                self._send_streams()
                self._texts()
                self._render()
                time.sleep(0.001)
        finally:
            self._stop = True
            if self._render_thread is not None:
                with self._pose_cond:
                    self._pose_cond.notify_all()
                self._render_thread.join(timeout=2.0)
            if self.camera is not None:
                self.camera.stop()
            self.vehicle.close()
            try:
                self.conn.close()
            except Exception:
                pass

    def _render(self) -> None:
        """Hand the pose to the render thread when a frame is due (rendering and encoding take tens of ms: on
        this thread they would gap the odometry stream)."""
        if self.camera is None or self.frames.watchers <= 0 or self.camera.faults["camera"] != "ok":
            return
        now = time.monotonic()
        if now < self._next_frame:
            return
        self._next_frame = max(self._next_frame + 1.0 / self.fps, now - 1.0 / self.fps)
        if self._render_thread is None:
            self._render_thread = threading.Thread(target=self._render_loop, name="fpv-render", daemon=True)
            self._render_thread.start()
        with self._pose_cond:
            self._pose = (self.vehicle.data.qpos.copy(), self.vehicle.data.time)
            self._pose_cond.notify()

    def _render_loop(self) -> None:
        import mujoco

        from ..grounding.overlay import encode_jpeg
        from .quadrotor import DRONE_PREFIX
        from .render import FpvRenderer

        model = self.vehicle.model
        data = mujoco.MjData(model)
        c = self.settings.camera
        renderer = FpvRenderer(model, DRONE_PREFIX + "fpv", c.width, c.height, c.shadows)
        try:
            while not self._stop:
                with self._pose_cond:
                    self._pose_cond.wait_for(lambda: self._pose is not None or self._stop, timeout=0.5)
                    pose, self._pose = self._pose, None
                if pose is None:
                    continue
                data.qpos[:] = pose[0]
                data.time = pose[1]
                mujoco.mj_kinematics(model, data)
                mujoco.mj_camlight(model, data)
                self.frames.put(encode_jpeg(renderer.render(data), 85))
        finally:
            renderer.close()

    # --- receiving ----------------------------------------------------------------------------------

    @property
    def _muted(self) -> bool:
        return self.camera is not None and self.camera.faults["link"] != "ok"

    def _receive(self) -> None:
        for _ in range(200):
            try:
                msg = self.conn.recv_match(blocking=False)
            except Exception as e:
                log.debug("sim-vehicle recv: %s", e)
                return
            if msg is None:
                return
            if self._muted:
                continue
            self.messages_in += 1
            try:
                self._handle(msg)
            except Exception:
                log.exception("sim-vehicle: cannot handle %s", msg.get_type())

    def _for_us(self, msg) -> bool:
        ts = getattr(msg, "target_system", 1)
        tc = getattr(msg, "target_component", 1)
        return ts in (0, 1) and tc in (0, 1)

    def _handle(self, msg) -> None:
        kind = msg.get_type()
        if kind in ("COMMAND_LONG", "COMMAND_INT") and self._for_us(msg):
            self._command(msg, kind == "COMMAND_INT")
        elif kind == "SET_POSITION_TARGET_LOCAL_NED" and self._for_us(msg):
            self.ap.on_setpoint(
                msg.coordinate_frame,
                msg.type_mask,
                (msg.x, msg.y, msg.z),
                (msg.vx, msg.vy, msg.vz),
                msg.yaw,
                msg.yaw_rate,
            )
        elif kind == "HEARTBEAT":
            self.ap.heartbeat_from(msg.get_srcSystem())
        elif kind == "PARAM_REQUEST_LIST" and self._for_us(msg):
            for i, name in enumerate(self.ap.params):
                self._param_value(name, i)
        elif kind == "PARAM_REQUEST_READ" and self._for_us(msg):
            names = list(self.ap.params)
            name = (
                msg.param_id
                if msg.param_index < 0
                else (names[msg.param_index] if msg.param_index < len(names) else "")
            )
            name = name.rstrip("\x00") if isinstance(name, str) else name
            if name in self.ap.params:
                self._param_value(name, names.index(name))
        elif kind == "PARAM_SET" and self._for_us(msg):
            name = msg.param_id.rstrip("\x00") if isinstance(msg.param_id, str) else msg.param_id
            if name in self.ap.params:
                self.ap.params[name] = float(msg.param_value)
                self._param_value(name, list(self.ap.params).index(name))
        elif kind == "MISSION_REQUEST_LIST" and self._for_us(msg):
            self.conn.mav.mission_count_send(msg.get_srcSystem(), msg.get_srcComponent(), 0)
        elif kind == "TIMESYNC" and msg.tc1 == 0:
            self.conn.mav.timesync_send(time.monotonic_ns(), msg.ts1)

    def _param_value(self, name: str, index: int) -> None:
        self.conn.mav.param_value_send(
            name.encode(), self.ap.params[name], mavlink.MAV_PARAM_TYPE_REAL32, len(self.ap.params), index
        )

    def _command(self, msg, is_int: bool) -> None:
        cmd = msg.command
        p = [msg.param1, msg.param2, msg.param3, msg.param4]
        p7 = msg.z if is_int else msg.param7
        result, text = 3, ""  # UNSUPPORTED unless handled
        ap = self.ap
        if cmd == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            result, text = ap.arm() if p[0] >= 0.5 else ap.disarm(force=abs(p[1] - 21196) < 0.5)
        elif cmd == mavlink.MAV_CMD_DO_SET_MODE and ap.ardupilot:
            if int(p[1]) in ARDUCOPTER:
                result, text = ap.set_mode(ARDUCOPTER[int(p[1])])
            else:
                result, text = 4, f"Flight mode change failed: unknown mode {int(p[1])}"
        elif cmd == mavlink.MAV_CMD_DO_SET_MODE:
            if int(p[0]) & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
                name = px4_mode_name((int(p[1]) << 16) | (int(p[2]) << 24))
                result, text = ap.set_mode(name)
            else:
                result, text = 2, "only custom (PX4) modes are supported"
        elif cmd == mavlink.MAV_CMD_NAV_LAND:
            result, text = ap.land()
        elif cmd == mavlink.MAV_CMD_NAV_TAKEOFF and ap.ardupilot:  # ArduCopter: param7 is above home, m
            result, text = ap.takeoff(p7 if math.isfinite(p7) and p7 > 0 else None)
        elif cmd == mavlink.MAV_CMD_NAV_TAKEOFF:
            alt = None if not math.isfinite(p7) else p7 - ORIGIN[2] - ap.floor_z
            result, text = ap.takeoff(alt)
        elif cmd == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
            result = self._set_interval(int(p[0]), p[1])
        elif cmd in (mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES):
            which = mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION if cmd != mavlink.MAV_CMD_REQUEST_MESSAGE else int(p[0])
            result = 0 if self._send_one(which) else 3
        elif cmd == mavlink.MAV_CMD_GET_HOME_POSITION:
            result = 0 if self._send_one(mavlink.MAVLINK_MSG_ID_HOME_POSITION) else 4
        if text:  # the reason first, as PX4's commander logs it before it acknowledges
            ap.say(4 if result else 6, text)
            self._texts()
        self.conn.mav.command_ack_send(cmd, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())
        if result:
            log.info("sim-vehicle: refused command %s: %s", cmd, text or result)

    def _set_interval(self, msg_id: int, interval_us: float) -> int:
        name = mavlink.mavlink_map[msg_id].msgname if msg_id in mavlink.mavlink_map else None
        if name not in self.rates and name not in DEFAULT_RATES_HZ:
            return 3
        if self.ap.ardupilot and name in ARDUPILOT_UNSTREAMED:
            return 3
        if interval_us < 0:
            self.rates[name] = 0.0
        elif interval_us == 0:
            self.rates[name] = DEFAULT_RATES_HZ[name]
        else:
            self.rates[name] = min(100.0, 1e6 / interval_us)
        self._next_send[name] = 0.0
        return 0

    # --- sending -----------------------------------------------------------------------------------

    def _send_streams(self) -> None:
        if self._muted:
            return
        now = time.monotonic()
        for name, hz in self.rates.items():
            if hz <= 0 or now < self._next_send.get(name, 0.0):
                continue
            self._next_send[name] = max(self._next_send.get(name, 0.0) + 1.0 / hz, now - 1.0 / hz)
            self._send_one(mavlink.__dict__[f"MAVLINK_MSG_ID_{name}"])

    def _texts(self) -> None:
        while self.ap.texts:
            sev, text = self.ap.texts.pop(0)
            if not self._muted:
                self.conn.mav.statustext_send(sev, text[:50].encode())

    def _odometry_sample(self):
        st = self.vehicle.state()
        sample = (self.vehicle.time, st)
        faulty = self.camera is not None and self.camera.faults["odometry"] == "freeze"
        if faulty:
            if self._frozen is None:
                self._frozen = sample
            return self._frozen
        self._frozen = None
        return sample

    def _send_one(self, msg_id: int) -> bool:
        m = self.conn.mav
        ap = self.ap
        t, st = self._odometry_sample()
        boot_ms = int(t * 1000)
        R_nf = frames.rotation_world_flu_to_ned_frd(st.R)
        p_ned = frames.world_to_ned(st.p)
        v_ned = frames.world_to_ned(st.v)
        q = frames.quat_world_flu_to_ned_frd(frames.matrix_to_quat_wxyz(st.R))
        va = self.vehicle.sim.qvel_adr  # a free joint's angular velocity is in the body frame (FLU)
        omega_frd = frames.body_to_frd(np.array(self.vehicle.data.qvel[va + 3 : va + 6]))
        if msg_id == mavlink.MAVLINK_MSG_ID_HEARTBEAT:
            base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (mavlink.MAV_MODE_FLAG_SAFETY_ARMED if ap.armed else 0)
            state = mavlink.MAV_STATE_ACTIVE if ap.armed else mavlink.MAV_STATE_STANDBY
            if ap.failsafe:
                state = mavlink.MAV_STATE_CRITICAL
            if ap.ardupilot:
                base |= mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
                base |= mavlink.MAV_MODE_FLAG_GUIDED_ENABLED if ap.wire_mode == "GUIDED" else 0
                kind, custom = mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, ARDUCOPTER_NUMBER[ap.wire_mode]
            else:
                kind, custom = mavlink.MAV_AUTOPILOT_PX4, px4_custom_mode(ap.mode)
            m.heartbeat_send(mavlink.MAV_TYPE_QUADROTOR, kind, base, custom, state)
        elif msg_id == mavlink.MAVLINK_MSG_ID_SYS_STATUS:
            b = ap.battery
            health = SENSORS | mavlink.MAV_SYS_STATUS_PREARM_CHECK
            m.sys_status_send(
                SENSORS,
                SENSORS,
                health,
                200,
                int(b.voltage * 1000),
                int(b.current_a * 100),
                int(100 * b.remaining),
                0,
                0,
                0,
                0,
                0,
                0,
            )
        elif msg_id == mavlink.MAVLINK_MSG_ID_BATTERY_STATUS:
            b = ap.battery
            cell = int(b.voltage / b.cells * 1000)
            volts = [cell] * b.cells + [65535] * (10 - b.cells)
            m.battery_status_send(
                0,
                mavlink.MAV_BATTERY_FUNCTION_ALL,
                mavlink.MAV_BATTERY_TYPE_LIPO,
                2500,
                volts,
                int(b.current_a * 100),
                int(b.used_mah),
                -1,
                int(100 * b.remaining),
            )
        elif msg_id == mavlink.MAVLINK_MSG_ID_ODOMETRY:
            v_body_frd = R_nf.T @ v_ned  # PX4 streams the twist in the body frame
            nan21 = [float("nan")] + [0.0] * 20
            m.odometry_send(
                int(t * 1e6),
                mavlink.MAV_FRAME_LOCAL_NED,
                mavlink.MAV_FRAME_BODY_FRD,
                *map(float, p_ned),
                [float(x) for x in q],
                *map(float, v_body_frd),
                *map(float, omega_frd),
                nan21,
                nan21,
                0,
                mavlink.MAV_ESTIMATOR_TYPE_VIO,
            )
        elif msg_id == mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
            m.local_position_ned_send(boot_ms, *map(float, p_ned), *map(float, v_ned))
        elif msg_id == mavlink.MAVLINK_MSG_ID_ATTITUDE:
            roll = math.atan2(R_nf[2, 1], R_nf[2, 2])
            pitch = -math.asin(max(-1.0, min(1.0, R_nf[2, 0])))
            yaw = math.atan2(R_nf[1, 0], R_nf[0, 0])
            m.attitude_send(boot_ms, roll, pitch, yaw, *map(float, omega_frd))
        elif msg_id == mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION:
            m.attitude_quaternion_send(boot_ms, *map(float, q), *map(float, omega_frd))
        elif msg_id == mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE:
            m.extended_sys_state_send(mavlink.MAV_VTOL_STATE_MC, ap.landed_state)
        elif msg_id in (mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT, mavlink.MAVLINK_MSG_ID_GPS_RAW_INT):
            lat, lon = self._latlon(p_ned)
            alt_mm = int((ORIGIN[2] - p_ned[2]) * 1000)
            if msg_id == mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
                rel = int((-p_ned[2] - self.ap.floor_z) * 1000)
                hdg = int((math.degrees(math.atan2(R_nf[1, 0], R_nf[0, 0])) % 360) * 100)
                m.global_position_int_send(boot_ms, lat, lon, alt_mm, rel, *(int(x * 100) for x in v_ned), hdg)
            else:
                m.gps_raw_int_send(int(t * 1e6), 3, lat, lon, alt_mm, 80, 120, 0, 65535, 12)
        elif msg_id == mavlink.MAVLINK_MSG_ID_HOME_POSITION:
            lat, lon = self._latlon(np.zeros(3))
            m.home_position_send(lat, lon, int(ORIGIN[2] * 1000), 0.0, 0.0, 0.0, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0)
        elif msg_id == mavlink.MAVLINK_MSG_ID_VFR_HUD:
            hdg = int(math.degrees(math.atan2(R_nf[1, 0], R_nf[0, 0])) % 360)
            speed = float(np.linalg.norm(st.v[:2]))
            m.vfr_hud_send(speed, speed, hdg, 0, float(-p_ned[2]), float(-v_ned[2]))
        elif msg_id == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            caps = (
                mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
                | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
            )
            version = ARDUPILOT_VERSION if ap.ardupilot else PX4_VERSION
            m.autopilot_version_send(caps, version, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 1)
        else:
            return False
        return True

    @staticmethod
    def _latlon(p_ned) -> tuple[int, int]:
        lat0, lon0 = math.radians(ORIGIN[0]), ORIGIN[1]
        lat = ORIGIN[0] + math.degrees(p_ned[0] / 6378137.0)
        lon = lon0 + math.degrees(p_ned[1] / (6378137.0 * math.cos(lat0)))
        return int(lat * 1e7), int(lon * 1e7)
