"""MuJoCo physics for the Betaflight SITL: rigid body and rotors at 1 kHz in real time, in its own process.

The SITL (real firmware) is the flight controller. Each physics millisecond this process sends it one
``fdm_packet`` (gyro, specific force, attitude, velocity, position, pressure) on UDP 9003 and applies the
motor outputs it answers with (``servo_packet`` from UDP 9002). Odometry goes to the companion as MAVLink
ODOMETRY over UDP, as a VIO or LiDAR-odometry bridge would send it; contacts and rates as a status line.

Run by ``vehicle.betaflight.sitl`` as ``python -m vlmppi.sim.betaflight_bridge CONFIG_JSON``; it sends no
FDM packet before the line ``go`` arrives on stdin (the launcher sends it once the SITL's TCP 5761
accepts: an FDM packet before that can crash the firmware) and exits when stdin closes.

Clock: the SITL rescales its clock by (timestamp delta) / (arrival delta) of consecutive packets when the
timestamp delta is below 20 ms. On a busy machine two packets can arrive microseconds apart, and the ratio
jumps 4-1000x (RX loss, failsafe, a disarm mid-air). The timestamps here advance by ``FDM_TIMESTAMP_STEP_S``
per packet, above that threshold, so the firmware never rescales and its clock stays at 1x real time
(the timestamp feeds nothing else in the SITL: see ``updateState`` in src/platform/SIMULATOR/sitl.c).
"""

from __future__ import annotations

import json
import math
import os
import select
import socket
import struct
import sys
import threading
import time

import mujoco
import numpy as np

from ..vehicle import frames

FDM_FORMAT = "<d3d3d4d3d3dd"  # timestamp, gyro FRD, specific force FRD, quat NED<-FRD (wxyz), vel, pos, pressure
FDM_SIZE = struct.calcsize(FDM_FORMAT)  # 144
SERVO_FORMAT = "<4f"
FDM_TIMESTAMP_STEP_S = 0.05  # > the SITL's 0.02 s threshold: its clock ratio is never recomputed (stays 1)
# servo_packet order is ArduPilot's quad-X (front-right, rear-left, front-left, rear-right: sitl.c remaps
# Betaflight's motors 1-4 to it); ours (sim/quadrotor.py ROTORS) is front-right, front-left, back-left, back-right
SERVO_TO_ROTOR = (0, 2, 1, 3)
PORT_STATE, PORT_PWM = 9003, 9002
EARTH_RADIUS_M = 6378137.0


def isa_pressure_pa(alt_m: float) -> float:
    """International Standard Atmosphere (troposphere): what a barometer at this altitude reads."""
    return 101325.0 * (1.0 - 2.25577e-5 * alt_m) ** 5.25588


def fdm_packet(
    timestamp: float,
    R_world_body: np.ndarray,
    omega_body: np.ndarray,
    f_body: np.ndarray,
    p_world: np.ndarray,
    v_world: np.ndarray,
    home: tuple[float, float, float],
) -> bytes:
    """One fdm_packet. This build has USE_VIRTUAL_GPS (target.h), so position is (longitude, latitude,
    altitude) and velocity ENU, both from our world through vehicle/frames.py (x north, y west, z up)."""
    gyro = frames.body_to_frd(omega_body)
    accel = frames.body_to_frd(f_body)
    q = frames.quat_world_flu_to_ned_frd(frames.matrix_to_quat_wxyz(R_world_body))
    lat0, lon0, alt0 = home
    east, north, up = frames.world_to_enu(p_world)
    lat = lat0 + math.degrees(north / EARTH_RADIUS_M)
    lon = lon0 + math.degrees(east / (EARTH_RADIUS_M * math.cos(math.radians(lat0))))
    v_enu = frames.world_to_enu(v_world)
    alt = alt0 + up
    return struct.pack(FDM_FORMAT, timestamp, *gyro, *accel, *q, *v_enu, lon, lat, alt, isa_pressure_pa(alt))


class RotorModel:
    """Motor command u in [0, 1] -> thrust: first-order spin-up (tau) and thrust ~ u^2 (a propeller)."""

    def __init__(self, max_thrust_n: float, tau_s: float, dt: float):
        self.f_max = max_thrust_n
        self.alpha = 1.0 - math.exp(-dt / tau_s) if tau_s > 0 else 1.0
        self.u = np.zeros(4)

    def step(self, u_cmd: np.ndarray) -> np.ndarray:
        self.u += self.alpha * (np.clip(u_cmd, 0.0, 1.0) - self.u)
        return self.f_max * self.u * self.u


class Bridge:
    def __init__(self, cfg: dict):
        # the model comes compiled (MJB) from the launcher: no scene loading here, so no torch import
        self.model = mujoco.MjModel.from_binary_path(cfg["model_path"])
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        m, prefix = self.model, cfg.get("prefix", "drone/")
        self.body_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, prefix + "body")
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, prefix + "root")
        self.qpos_adr, self.qvel_adr = int(m.jnt_qposadr[jid]), int(m.jnt_dofadr[jid])
        self.actuator_ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{prefix}thrust{i}") for i in range(4)]
        self.dt = float(m.opt.timestep)
        self.rotors = RotorModel(float(cfg["max_thrust_per_rotor_n"]), float(cfg["motor_tau_s"]), self.dt)
        self.home = tuple(cfg["home"])
        self.motor_cmd = np.zeros(4)
        self.drone_geoms = {int(g) for g in np.nonzero(m.geom_bodyid == self.body_id)[0]}
        self.contacts: list[dict] = []
        self.touching: set[str] = set()
        self.odometry_addr = ("127.0.0.1", int(cfg["odometry_port"]))
        self.status_addr = ("127.0.0.1", int(cfg["status_port"]))
        self.odometry_every = max(1, round(1.0 / (float(cfg["odometry_hz"]) * self.dt)))
        self.max_catchup_steps = int(cfg.get("max_catchup_steps", 50))
        self.fdm = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.pwm = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.pwm.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.pwm.bind(("127.0.0.1", PORT_PWM))
        self.pwm.setblocking(False)
        self.out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        from pymavlink.dialects.v20 import common as mavlink

        self.mavlink = mavlink
        self.mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=mavlink.MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY)
        self.stop = threading.Event()
        self.go = threading.Event()
        # counters for the status line
        self.fdm_sent = 0
        self.servo_received = 0
        self.slips = 0  # times physics fell so far behind the wall clock that it skipped ahead
        self.slipped_s = 0.0
        self.stamp = 0.0

    # --- physics --------------------------------------------------------------------------------------

    def physics_step(self) -> None:
        d = self.data
        d.ctrl[self.actuator_ids] = self.rotors.step(self.motor_cmd[list(SERVO_TO_ROTOR)])
        mujoco.mj_step(self.model, d)
        if d.ncon:
            self._contacts()
        elif self.touching:
            self.touching.clear()

    def _contacts(self) -> None:
        d = self.data
        now = set()
        for i in range(d.ncon):
            g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
            if (g1 in self.drone_geoms) != (g2 in self.drone_geoms):
                other = g2 if g1 in self.drone_geoms else g1
                now.add(mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_GEOM, other) or f"#{other}")
        for name in now - self.touching:  # a new contact: reported once, when it begins
            self.contacts.append({"t": round(float(d.time), 4), "geom": name})
        self.touching = now

    def body_state(self):
        d = self.data
        qa, va = self.qpos_adr, self.qvel_adr
        R = d.xmat[self.body_id].reshape(3, 3).copy()
        p = d.qpos[qa : qa + 3].copy()
        v = d.qvel[va : va + 3].copy()
        omega = d.qvel[va + 3 : va + 6].copy()  # a free joint's angular velocity is in the body frame
        a = d.qacc[va : va + 3]
        f_body = R.T @ (a + np.array([0.0, 0.0, 9.81]))  # what an accelerometer reads: a - g
        return R, p, v, omega, f_body

    # --- wire -----------------------------------------------------------------------------------------

    def send_fdm(self) -> None:
        R, p, v, omega, f = self.body_state()
        self.stamp += FDM_TIMESTAMP_STEP_S
        pkt = fdm_packet(self.stamp, R, omega, f, p, v, self.home)
        try:
            self.fdm.sendto(pkt, ("127.0.0.1", PORT_STATE))
            self.fdm_sent += 1
        except OSError:
            pass

    def receive_motors(self) -> None:
        while True:
            try:
                data = self.pwm.recv(64)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                return
            if len(data) >= 16:
                self.motor_cmd = np.array(struct.unpack_from(SERVO_FORMAT, data), dtype=float)
                self.servo_received += 1

    def send_odometry(self) -> None:
        """MAVLink ODOMETRY: pose in local NED, velocity and rates in body FRD (what a VIO bridge sends)."""
        R, p, v, omega, _ = self.body_state()
        m = self.mavlink
        q = frames.quat_world_flu_to_ned_frd(frames.matrix_to_quat_wxyz(R))
        v_frd = frames.body_to_frd(R.T @ v)
        w_frd = frames.body_to_frd(omega)
        pos = frames.world_to_ned(p)
        nan21 = [float("nan")] * 21
        msg = m.MAVLink_odometry_message(
            int(self.data.time * 1e6),
            m.MAV_FRAME_LOCAL_NED,
            m.MAV_FRAME_BODY_FRD,
            *map(float, pos),
            list(map(float, q)),
            *map(float, v_frd),
            *map(float, w_frd),
            nan21,
            nan21,
            0,
            m.MAV_ESTIMATOR_TYPE_VIO,
            100,
        )
        try:
            self.out.sendto(msg.pack(self.mav), self.odometry_addr)
        except OSError:
            pass

    def send_status(self, wall_s: float) -> None:
        line = {
            "t": round(float(self.data.time), 4),
            "wall_s": round(wall_s, 4),
            "fdm_sent": self.fdm_sent,
            "servo_received": self.servo_received,
            "slips": self.slips,
            "slipped_s": round(self.slipped_s, 4),
            "motors": [round(float(x), 4) for x in self.motor_cmd],
            "contacts": self.contacts[-20:],
            "n_contacts": len(self.contacts),
            "touching": sorted(self.touching),
        }
        try:
            self.out.sendto(json.dumps(line).encode(), self.status_addr)
        except OSError:
            pass

    # --- the real-time loop ---------------------------------------------------------------------------

    def run(self) -> None:
        """Physics time follows the wall clock from the start: each tick runs the steps that are due (a few
        more after a late wake-up), then one FDM packet with the newest state. After a stall longer than
        max_catchup_steps, physics skips ahead instead of sprinting, and the slip is counted."""
        status_every = max(1, round(0.05 / self.dt))
        wall_start = wall0 = time.monotonic()
        steps = 0
        last_status = 0
        while not self.stop.is_set():
            now = time.monotonic()
            due = int((now - wall0) / self.dt) - steps
            if due > self.max_catchup_steps:
                self.slips += 1
                self.slipped_s += (due - 1) * self.dt
                wall0 += (due - 1) * self.dt
                due = 1
            self.receive_motors()
            for _ in range(due):
                self.physics_step()
                steps += 1
                if steps % self.odometry_every == 0:
                    self.send_odometry()
            if due and self.go.is_set():  # no FDM while the SITL is (re)booting: see the module docstring
                self.send_fdm()
            if steps - last_status >= status_every:
                last_status = steps
                self.send_status(now - wall_start)
            target = wall0 + (steps + 1) * self.dt
            pause = target - time.monotonic()
            if pause > 0:
                # wake on a motor packet or at the next physics tick, whichever is first
                select.select([self.pwm], [], [], pause)


def _watch_stdin(bridge: Bridge) -> None:
    for line in sys.stdin:
        word = line.strip()
        if word == "go":
            bridge.go.set()
        elif word == "pause":
            bridge.go.clear()
            bridge.motor_cmd = np.zeros(4)  # the FC that drove them is gone
        elif word == "quit":
            break
    bridge.stop.set()  # stdin closed: the launcher is gone


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    cfg = json.loads(argv[0])
    try:
        bridge = Bridge(cfg)
    except OSError as e:
        print(f"betaflight bridge: cannot bind UDP {PORT_PWM} (another simulator running?): {e}", file=sys.stderr)
        return 3
    print("ready", flush=True)
    threading.Thread(target=_watch_stdin, args=(bridge,), daemon=True).start()
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
