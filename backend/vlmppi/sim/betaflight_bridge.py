"""MuJoCo physics for the Betaflight SITL: rigid body and rotors at 1 kHz, in its own process, in lockstep
with the firmware.

The SITL (real firmware, built with the lockstep patch of vehicle/betaflight/firmware.py) is the flight
controller; its clock is the timestamp of our newest ``fdm_packet``. Each physics millisecond this process
sends one (gyro, specific force, attitude, velocity, position, pressure; UDP 9003), waits for the one
``servo_packet`` the firmware answers it with (UDP 9002: its PID loop ran at that time), applies those motors
and steps. So this process owns time: the firmware sees exactly the simulated time, however slowly the
machine runs it. Odometry goes to the companion as MAVLink ODOMETRY over UDP (as a VIO or LiDAR-odometry
bridge would send it); contacts, counters and the real-time factor as a JSON status datagram.

Run by ``sim.betaflight_sitl`` as ``python -m vlmppi.sim.betaflight_bridge CONFIG_JSON``. Lines on stdin:
- ``go``: free-run, paced to real time at most (boot, the FC setup over MSP: the firmware needs time to pass
  to answer MSP). Nothing is sent before it: an FDM packet during the firmware's init can crash it;
- ``lockstep``: stop free-running; time advances only on a request on the control port (UDP, ``<q`` target
  time in microseconds): physics steps up to it as fast as the firmware answers, then sends ODOMETRY (its
  ``time_usec`` is the time reached: the companion's acknowledgement) and a status datagram;
- ``pause``: no FDM (the SITL is being restarted); stdin closed: exit.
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
SERVO_REPLY_TIMEOUT_S = 0.1  # no servo packet for an FDM packet by then: a missed reply (stall or restart)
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
        self.fdm = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.pwm = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.pwm.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.pwm.bind(("127.0.0.1", PORT_PWM))
        self.pwm.setblocking(False)
        self.control = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)  # lockstep requests from the companion
        self.control.bind(("127.0.0.1", int(cfg.get("control_port", 0))))
        self.control_port = self.control.getsockname()[1]
        self.out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        from pymavlink.dialects.v20 import common as mavlink

        self.mavlink = mavlink
        self.mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=mavlink.MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY)
        self.stop = threading.Event()
        self.go = threading.Event()  # FDM packets may flow (the firmware's init is done)
        self.lockstep = threading.Event()  # time advances only on the companion's requests
        self.wake = threading.Event()  # a word arrived on stdin
        # counters for the status line
        self.steps = 0
        self.fdm_sent = 0
        self.servo_received = 0
        self.missed_replies = 0  # FDM packets the firmware did not answer within SERVO_REPLY_TIMEOUT_S
        self.busy_s = 0.0  # wall time spent stepping (physics + the firmware's answers)
        self.wall_start: float | None = None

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
        """The state now, stamped with the simulated time: the (patched) firmware's clock becomes it."""
        R, p, v, omega, f = self.body_state()
        pkt = fdm_packet(float(self.data.time), R, omega, f, p, v, self.home)
        try:
            self.fdm.sendto(pkt, ("127.0.0.1", PORT_STATE))
            self.fdm_sent += 1
        except OSError:
            pass

    def receive_motors(self, timeout_s: float) -> bool:
        """The firmware's answer to the last FDM packet (older ones first are drained); False if none came."""
        got = False
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                data = self.pwm.recv(64)
            except (BlockingIOError, InterruptedError):
                if got:
                    return True
                left = deadline - time.monotonic()
                if left <= 0 or self.stop.is_set():
                    return False
                select.select([self.pwm], [], [], min(left, 0.02))
                continue
            except OSError:
                return got
            if len(data) >= 16:
                self.motor_cmd = np.array(struct.unpack_from(SERVO_FORMAT, data), dtype=float)
                self.servo_received += 1
                got = True

    def drain_motors(self) -> None:
        """Throw away servo packets from an earlier boot (they answer nothing we sent)."""
        self.receive_motors(0.0)

    def tick(self) -> None:
        """One simulated millisecond: FDM out, the firmware's motors back, physics steps."""
        self.send_fdm()
        if not self.receive_motors(SERVO_REPLY_TIMEOUT_S):
            self.missed_replies += 1
        self.physics_step()
        self.steps += 1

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
            round(self.data.time * 1e6),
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
            "busy_s": round(self.busy_s, 4),
            "missed_replies": self.missed_replies,
            "lockstep": self.lockstep.is_set(),
            "motors": [round(float(x), 4) for x in self.motor_cmd],
            "contacts": self.contacts[-20:],
            "n_contacts": len(self.contacts),
            "touching": sorted(self.touching),
        }
        try:
            self.out.sendto(json.dumps(line).encode(), self.status_addr)
        except OSError:
            pass

    # --- time ---------------------------------------------------------------------------------------

    def run(self) -> None:
        status_every = max(1, round(0.05 / self.dt))
        while not self.stop.is_set():
            if not self.go.is_set():  # before the firmware's init is done, or while it restarts
                self.wake.wait(0.05)
                self.wake.clear()
                continue
            if self.wall_start is None:
                self.wall_start = time.monotonic()
            if self.lockstep.is_set():
                self._serve_requests()
            else:
                self._free_run(status_every)

    def _free_run(self, status_every: int) -> None:
        """Paced to real time at most; slower when the machine is (the firmware's clock follows physics)."""
        wall0, step0 = time.monotonic(), self.steps
        while self.go.is_set() and not self.lockstep.is_set() and not self.stop.is_set():
            t0 = time.monotonic()
            self.tick()
            self.busy_s += time.monotonic() - t0
            if self.steps % self.odometry_every == 0:
                self.send_odometry()
            if self.steps % status_every == 0:
                self.send_status(time.monotonic() - self.wall_start)
            pause = wall0 + (self.steps - step0) * self.dt - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            elif pause < -0.2:
                wall0, step0 = time.monotonic(), self.steps  # behind: go on from here, no sprint

    def _serve_requests(self) -> None:
        self.control.settimeout(0.05)
        while self.go.is_set() and self.lockstep.is_set() and not self.stop.is_set():
            try:
                data, addr = self.control.recvfrom(64)
            except TimeoutError:
                continue
            except OSError:
                return
            if len(data) < 8:
                continue
            (target_us,) = struct.unpack_from("<q", data)
            t0 = time.monotonic()
            dt_us = self.dt * 1e6
            while round(self.data.time * 1e6) < target_us - dt_us / 2 and not self.stop.is_set():
                self.tick()
            self.busy_s += time.monotonic() - t0
            self.send_status(time.monotonic() - self.wall_start)
            self.send_odometry()  # last: its time_usec tells the companion the step is done


def _watch_stdin(bridge: Bridge) -> None:
    for line in sys.stdin:
        word = line.strip()
        if word == "go":
            bridge.drain_motors()
            bridge.go.set()
        elif word == "lockstep":
            bridge.lockstep.set()
        elif word == "pause":
            bridge.go.clear()
            bridge.motor_cmd = np.zeros(4)  # the FC that drove them is gone
        elif word == "quit":
            break
        bridge.wake.set()
    bridge.stop.set()  # stdin closed: the launcher is gone
    bridge.wake.set()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    cfg = json.loads(argv[0])
    try:
        bridge = Bridge(cfg)
    except OSError as e:
        print(f"betaflight bridge: cannot bind UDP {PORT_PWM} (another simulator running?): {e}", file=sys.stderr)
        return 3
    print(f"ready {bridge.control_port}", flush=True)
    threading.Thread(target=_watch_stdin, args=(bridge,), daemon=True).start()
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    sys.exit(main())
