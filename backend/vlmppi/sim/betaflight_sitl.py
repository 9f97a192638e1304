"""--vehicle betaflight-sitl: the real Betaflight 4.6 firmware (SITL build) flying MuJoCo's quadrotor.

Three processes: the SITL (the flight controller, its own folder for eeprom.bin), the physics bridge
(betaflight_bridge.py: rigid body and rotors at 1 kHz, FDM out, motors in, ODOMETRY to us) and this
one (the companion: MSP over TCP 5761, the outer loop, the planner).

Time: the bridge owns it. The firmware's clock is the FDM packets' timestamp (the lockstep patch in
firmware.py) and the firmware answers each packet with its motors, so physics and firmware advance
together in simulated time. After the FC setup this process steps them too, one outer-loop step
(1/rc_rate_hz) at a time: ``fly`` steps them from the mission loop's ``advance`` (a slow planner step
only slows the whole simulation: nothing flies on while it plans), ``serve`` from a thread paced to real
time (``betaflight.sitl_realtime``; on a slow machine the simulation runs slower than real time, the
firmware still sees consistent time). A real drone has no such luxury: its outer loop runs in wall time
(vehicle.py) and holds the last velocity between plans.

The firmware's failure modes are handled here:
- an FDM packet before TCP 5761 accepts can crash the firmware (its sensors are not initialised yet): the
  bridge sends none until we have connected to 5761, the firmware's main loop has answered an MSP request
  (TCP 5761 opens midway through init(); MSP is answered only once init() is done) and we told it ``go``;
- a boot can stall (the PID loop never runs: cycle time 0; the stock SITL's scheduler trap did it to 5-30 %
  of boots, patched in firmware.py; a frozen or starved process still can): a boot is healthy once
  MSP_STATUS_EX reports a cycle time > 0 and motor packets flow back; otherwise the SITL is killed and
  started again (``sitl_boot_attempts``), each restart logged;
- the clock-ratio jumps of the stock SITL: gone, its clock is the FDM timestamps (firmware.py).
The firmware's UDP/TCP ports are fixed, so one SITL runs per machine: a lock file says who has it.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import mujoco
import numpy as np

from ..vehicle import frames
from ..vehicle.base import VehicleError, VehicleStatus
from ..vehicle.betaflight import fc, msp
from ..vehicle.betaflight.firmware import FirmwareUnavailable, find_binary
from ..vehicle.betaflight.odometry import MavlinkOdometry
from ..vehicle.betaflight.vehicle import BetaflightVehicle

log = logging.getLogger(__name__)

MSP_PORT = 5761  # UART1 (MSP) of the SITL: BASE_PORT 5760 + 1
LOCK_PATH = Path(tempfile.gettempdir()) / "vlmppi-betaflight-sitl.lock"


class SitlError(VehicleError):
    """The SITL rig cannot start or died (the message says which part and why)."""


def _die_with_parent():
    """preexec for the firmware and the physics: they get SIGKILL when the companion dies, however it dies
    (a SITL left behind holds the fixed ports, and the next one cannot start). In lockstep they need no
    priority of their own: they keep the companion's niceness."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)

    def apply():
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG (Linux)

    return apply


def _port_taken(port: int) -> bool:
    try:
        socket.create_connection(("127.0.0.1", port), timeout=0.3).close()
        return True
    except OSError:
        return False


def quiet_env() -> dict:
    """One thread per numeric library: two processes spinning OpenMP threads slow each other 4-18x."""
    return dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")


class SitlLock:
    def __init__(self):
        self.fd = os.open(LOCK_PATH, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.lseek(self.fd, 0, 0)
            who = os.read(self.fd, 200).decode(errors="replace").strip() or "another process"
            os.close(self.fd)
            raise SitlError(
                f"a Betaflight SITL is already running on this machine ({who}); its ports (TCP 5761, UDP 9002-9004) "
                "are fixed by the firmware, so only one can run at a time"
            ) from None
        os.ftruncate(self.fd, 0)
        os.write(self.fd, f"pid {os.getpid()}".encode())

    def release(self) -> None:
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None


def ground_below(model: mujoco.MjModel, data: mujoco.MjData, p: np.ndarray, exclude_body: int = -1) -> float:
    """Height of the first surface straight below p (the floor, or furniture)."""
    geomid = np.zeros(1, dtype=np.int32)
    dist = mujoco.mj_ray(model, data, np.asarray(p, float), np.array([0.0, 0.0, -1.0]), None, 1, exclude_body, geomid)
    if dist < 0:
        raise SitlError(f"no ground below the start {np.round(p, 2).tolist()}: the drone must start on a surface")
    return float(p[2] - dist)


def connect_msp(sitl: subprocess.Popen, timeout_s: float) -> msp.MspClient:
    """An MSP client on the booting SITL process ``sitl``'s TCP 5761, retried until it accepts."""
    deadline = time.monotonic() + timeout_s
    while True:
        if sitl.poll() is not None:
            raise SitlError(f"the SITL exited with code {sitl.returncode} while booting")
        try:
            return msp.MspClient.connect(f"tcp:127.0.0.1:{MSP_PORT}")
        except OSError:
            if time.monotonic() > deadline:
                raise SitlError(f"the SITL's TCP {MSP_PORT} did not accept in {timeout_s:.0f} s") from None
            time.sleep(0.05)


def wait_for_main_loop(client: msp.MspClient, timeout_s: float) -> None:
    """TCP 5761 accepts midway through the firmware's init(); an MSP answer comes from the scheduler,
    which runs only once init() is done. FDM packets go out after that, never during init."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            client.request(msp.MSP_API_VERSION, timeout_s=0.3)
            return
        except msp.MspError as e:
            if time.monotonic() > deadline:
                raise SitlError(f"the SITL accepted TCP {MSP_PORT} but its main loop does not answer ({e})") from None


class SitlRig:
    """The SITL process and the physics bridge, booted healthy. ``client`` is the MSP link (TCP 5761)."""

    def __init__(self, scene, settings, yaw: float, start: np.ndarray | None = None, on_launch=None):
        """on_launch(attempt, process): called after each SITL launch (fault injection in the tests)."""
        self.on_launch = on_launch
        self.cfg = settings.betaflight
        self.binary = find_binary(self.cfg.sitl_binary)
        self.lock = SitlLock()
        self.dir = Path(tempfile.mkdtemp(prefix="vlmppi-sitl-"))
        self.sitl: subprocess.Popen | None = None
        self.bridge: subprocess.Popen | None = None
        self.client: msp.MspClient | None = None
        self.odometry: MavlinkOdometry | None = None
        self.boot_attempts = 0
        self.boot_log: list[str] = []
        self.last_status: dict = {}
        self._status_lock = threading.Lock()
        try:
            self._start(scene, settings, yaw, start)
        except BaseException:
            self.close()
            raise

    # --- start ----------------------------------------------------------------------------------------

    def _start(self, scene, settings, yaw, start) -> None:
        from .quadrotor import build_sim_model

        start = scene.mission.start if start is None else np.asarray(start, float)
        probe = build_sim_model(scene, settings, np.array([start[0], start[1], start[2] + 50.0]), yaw)
        pdata = mujoco.MjData(probe.model)
        mujoco.mj_forward(probe.model, pdata)
        floor = ground_below(probe.model, pdata, start, exclude_body=probe.body_id)
        self.ground_start = np.array([start[0], start[1], floor + 0.03])
        s = settings.model_copy(deep=True)
        s.physics.timestep_s = 1.0 / self.cfg.sitl_fdm_rate_hz
        self.sim = build_sim_model(scene, s, self.ground_start, yaw)
        model_path = self.dir / "model.mjb"
        mujoco.mj_saveModel(self.sim.model, str(model_path), None)
        self.odometry = MavlinkOdometry("udp:127.0.0.1:0")
        self.status_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.status_sock.bind(("127.0.0.1", 0))
        self.status_sock.settimeout(0.1)
        bridge_cfg = {
            "model_path": str(model_path),
            "max_thrust_per_rotor_n": settings.vehicle.max_thrust_per_rotor_n,
            "motor_tau_s": self.cfg.sitl_motor_tau_s,
            "home": list(self.cfg.sitl_home),
            "odometry_port": self.odometry.port,
            "status_port": self.status_sock.getsockname()[1],
            "odometry_hz": self.cfg.sitl_odometry_hz,
        }
        bridge_log = open(self.dir / "bridge.log", "w")  # noqa: SIM115 (the child keeps it open)
        self.bridge = subprocess.Popen(
            [sys.executable, "-m", "vlmppi.sim.betaflight_bridge", json.dumps(bridge_cfg)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=bridge_log,
            text=True,
            env=quiet_env(),
            preexec_fn=_die_with_parent(),
        )
        ready = self.bridge.stdout.readline().split()
        if len(ready) != 2 or ready[0] != "ready":
            err = (self.dir / "bridge.log").read_text()[-500:]
            raise SitlError(f"the physics bridge did not start: {err or 'no output'}")
        self.control_addr = ("127.0.0.1", int(ready[1]))
        self.control_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._status_thread = threading.Thread(target=self._read_status, daemon=True)
        self._status_thread.start()
        self.boot()

    def _read_status(self) -> None:
        while self.bridge is not None and self.bridge.poll() is None:
            try:
                data = self.status_sock.recv(65536)
            except TimeoutError:
                continue
            except OSError:
                return
            with self._status_lock:
                self.last_status = json.loads(data)

    def bridge_status(self) -> dict:
        with self._status_lock:
            return dict(self.last_status)

    def step_to(self, target_us: int) -> None:
        """Ask the bridge (in lockstep) to run physics and firmware up to target_us of simulated time."""
        self.control_sock.sendto(struct.pack("<q", int(target_us)), self.control_addr)

    def lockstep(self) -> None:
        self._tell_bridge("lockstep")

    def why_dead(self) -> str | None:
        if self.bridge is None or self.bridge.poll() is not None:
            return "the physics bridge exited: " + (self.dir / "bridge.log").read_text()[-300:]
        if self.sitl is None or self.sitl.poll() is not None:
            return "the SITL exited"
        return None

    def _tell_bridge(self, line: str) -> None:
        self.bridge.stdin.write(line + "\n")
        self.bridge.stdin.flush()

    def _launch_sitl(self) -> None:
        if _port_taken(MSP_PORT):
            raise SitlError(
                f"TCP {MSP_PORT} is taken by another process (a Betaflight SITL not started by vlmppi, or one left "
                f"behind): stop it first (`ss -ltnp | grep {MSP_PORT}` names it)"
            )
        (self.dir / "eeprom.bin").unlink(missing_ok=True)  # every boot from the firmware's defaults
        out = open(self.dir / f"sitl-{self.boot_attempts}.log", "w")  # noqa: SIM115 (the child keeps it open)
        self.sitl = subprocess.Popen(
            [str(self.binary)],
            cwd=self.dir,
            stdout=out,
            stderr=subprocess.STDOUT,
            env=quiet_env(),
            start_new_session=True,
            preexec_fn=_die_with_parent(),
        )

    def boot_is_healthy(self, client: msp.MspClient, timeout_s: float) -> tuple[bool, str]:
        """The PID loop runs (cycle time > 0) and motor packets come back for our FDM packets."""
        deadline = time.monotonic() + timeout_s
        servo0 = self.bridge_status().get("servo_received", 0)
        why = "no MSP_STATUS_EX answer"
        while time.monotonic() < deadline:
            try:
                st = fc.decode_status_ex(client.request(msp.MSP_STATUS_EX, timeout_s=0.3))
            except msp.MspError as e:
                why = str(e)
                time.sleep(0.1)
                continue
            servo = self.bridge_status().get("servo_received", 0) - servo0
            if st.cycle_time_us > 0 and servo > 50:
                return True, f"cycle time {st.cycle_time_us} us, {servo} motor packets"
            why = f"cycle time {st.cycle_time_us} us, {servo} motor packets"
            time.sleep(0.1)
        return False, why

    def boot(self) -> None:
        attempts = self.cfg.sitl_boot_attempts
        while True:
            self.boot_attempts += 1
            self._launch_sitl()
            if self.on_launch is not None:
                self.on_launch(self.boot_attempts, self.sitl)
            client = None
            try:
                client = connect_msp(self.sitl, timeout_s=self.cfg.sitl_boot_timeout_s + 4.0)
                wait_for_main_loop(client, timeout_s=5.0)
                self._tell_bridge("go")  # only now: FDM during the firmware's init can crash or stall it
                ok, why = self.boot_is_healthy(client, self.cfg.sitl_boot_timeout_s)
            except SitlError as e:
                ok, why = False, str(e)
            if ok:
                self.client = client
                self.boot_log.append(f"boot {self.boot_attempts}: healthy ({why})")
                log.info("betaflight SITL: %s", self.boot_log[-1])
                return
            self.boot_log.append(f"boot {self.boot_attempts}: stalled ({why}); restarting the SITL")
            log.warning("betaflight SITL: %s", self.boot_log[-1])
            self._tell_bridge("pause")
            if client is not None:
                client.close()
            self._kill_sitl()
            if self.boot_attempts >= attempts:
                raise SitlError(f"the SITL did not boot healthy in {attempts} attempts: " + "; ".join(self.boot_log))

    # --- stop -----------------------------------------------------------------------------------------

    def _kill_sitl(self) -> None:
        p, self.sitl = self.sitl, None
        if p is None or p.poll() is not None:
            return
        try:
            os.killpg(p.pid, signal.SIGTERM)
            p.wait(timeout=2.0)
        except (subprocess.TimeoutExpired, ProcessLookupError):
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(timeout=2.0)

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        self._kill_sitl()
        b, self.bridge = self.bridge, None
        if b is not None:
            try:
                b.stdin.close()
                b.wait(timeout=3.0)
            except (OSError, subprocess.TimeoutExpired):
                b.kill()
                b.wait(timeout=2.0)
        if self.odometry is not None:
            self.odometry.close()
            self.odometry = None
        for sock in ("status_sock", "control_sock"):
            if getattr(self, sock, None) is not None:
                getattr(self, sock).close()
        if self.lock is not None:
            self.lock.release()
            self.lock = None
        shutil.rmtree(self.dir, ignore_errors=True)


STEP_TIMEOUT_S = 10.0  # wall time for one outer-loop step of physics + firmware before the rig counts as dead


class BetaflightSitlVehicle(BetaflightVehicle):
    """BetaflightVehicle on the SITL rig, in simulated time, plus what only a simulator knows: contacts,
    and the FPV image rendered from the odometry pose."""

    def __init__(self, scene, settings, yaw: float = 0.0, start: np.ndarray | None = None, on_launch=None):
        self.rig = SitlRig(scene, settings, yaw, start, on_launch=on_launch)
        self.settings = settings
        self.realtime = bool(settings.betaflight.sitl_realtime)
        self.drives_time = not self.realtime  # fly: the caller's advance() steps the simulation
        self._step_lock = threading.Lock()
        self._target_us: int | None = None
        self._steps = 0
        self._contacts_at_start: int | None = None
        self.contact_geom: str | None = None
        self._renderer = None
        self._render_data = None
        self._dead: str | None = None
        self._pacer_behind_s = 0.0
        try:
            if self.rig.odometry.wait(5.0) is None:
                raise SitlError("no odometry from the physics bridge")
            super().__init__(
                self.rig.client,
                self.rig.odometry,
                settings.betaflight,
                kind="betaflight-sitl",
                firmware_note="SITL",
                # the MuJoCo frame's props turn the other way from Betaflight's default (props in)
                yaw_motors_reversed=True,
            )
        except BaseException:
            self.rig.close()
            raise

    # --- simulated time -------------------------------------------------------------------------------

    def clock(self) -> float:
        """Simulated time: the newest odometry's stamp (the bridge sends one at the end of every step)."""
        o = self.rig.odometry.latest() if self.rig.odometry is not None else None
        return 0.0 if o is None else o.time_usec * 1e-6

    def odometry_age_s(self, o=None) -> float | None:
        o = o or self.odometry.latest()
        return None if o is None else max(0.0, self.clock() - o.time_usec * 1e-6)

    def _start_stepping(self) -> None:
        """From here on the bridge runs only when asked: one outer-loop step at a time."""
        self.rig.lockstep()
        if self.realtime:
            self._thread = threading.Thread(target=self._pacer, name="betaflight-sitl-pacer", daemon=True)
            self._thread.start()

    def _step(self) -> None:
        """One outer-loop step: sticks from the odometry at time t, then physics and firmware to t + dt."""
        with self._step_lock:
            if self._dead is not None:
                raise VehicleError(f"betaflight-sitl: {self._dead}")
            now_us = round(self.clock() * 1e6)
            if self._target_us is None or self._target_us < now_us:
                self._target_us = now_us
            self._safe_step(self._steps)
            self._steps += 1
            self._target_us += round(self.dt * 1e6)
            self.rig.step_to(self._target_us)
            if self.rig.odometry.wait_newer(self._target_us - 500, STEP_TIMEOUT_S) is None:
                self._dead = self.rig.why_dead() or (
                    f"the physics bridge did not reach t = {self._target_us * 1e-6:.3f} s in {STEP_TIMEOUT_S:.0f} s"
                )
                raise VehicleError(f"betaflight-sitl: {self._dead}")

    def _run_until(self, t: float) -> None:
        while self.clock() < t - 1e-6:
            self._step()

    def _pacer(self) -> None:
        """serve: steps paced to real time (slower when the machine cannot keep up; never a sprint)."""
        next_t = time.monotonic()
        while not self._stop.is_set():
            try:
                self._step()
            except VehicleError as e:
                log.error("%s", e)
                return
            next_t += self.dt
            pause = next_t - time.monotonic()
            if pause > 0:
                time.sleep(pause)
            elif pause < -0.2:
                self._pacer_behind_s += -pause
                next_t = time.monotonic()

    def pause(self, dt: float) -> None:
        if self.realtime:
            self._wait_for_time(self.clock() + dt)
        else:
            self._run_until(self.clock() + dt)

    def advance(self, dt: float) -> None:
        """fly: run physics and firmware dt further (from the last call's target, so slices add up exactly);
        serve: wait until the pacer has got there."""
        target = getattr(self, "_advance_target", None)
        now = self.now()
        target = now + dt if target is None or target < now - 0.5 else target + dt
        self._advance_target = target
        if self.realtime:
            self._wait_for_time(self.epoch + target)
        else:
            self._run_until(self.epoch + target)

    def _wait_for_time(self, t: float) -> None:
        deadline = time.monotonic() + STEP_TIMEOUT_S + 10 * (t - self.clock())
        while self.clock() < t - 1e-6:
            if self._dead is not None or not self._thread.is_alive():
                raise VehicleError(f"betaflight-sitl: {self._dead or 'the simulation stopped'}")
            if time.monotonic() > deadline:
                raise VehicleError(f"betaflight-sitl: simulated time stands at {self.clock():.2f} s")
            time.sleep(0.002)

    def restart_clock(self) -> None:
        """t = 0 now, and from now on any new contact is a collision (the floor under the start was
        touched before the takeoff)."""
        super().restart_clock()
        self._contacts_at_start = self.rig.bridge_status().get("n_contacts", 0)
        self.contact_geom = None

    start_mission = restart_clock

    # --- what only a simulator knows ------------------------------------------------------------------

    def collided(self) -> bool:
        if self._contacts_at_start is None:
            return False
        st = self.rig.bridge_status()
        if st.get("n_contacts", 0) > self._contacts_at_start:
            if self.contact_geom is None:
                new = st["contacts"][-(st["n_contacts"] - self._contacts_at_start) :]
                self.contact_geom = new[0]["geom"] if new else "?"
            return True
        return False

    def status(self) -> VehicleStatus:
        s = super().status()
        b = self.rig.bridge_status()
        if self._dead is not None:
            s.link_ok = False
            s.flags = [*s.flags, "SIMULATION_STOPPED"]
        if b.get("missed_replies"):
            s.flags = [*s.flags, f"FDM_UNANSWERED:{b['missed_replies']}"]
        return s

    def sim_figures(self) -> dict:
        """The record's and the summary's SITL figures: simulated time over wall time (the whole flight,
        planner included; and physics + firmware alone), boots, FDM packets the firmware did not answer."""
        b = self.rig.bridge_status()
        out = {"sitl_boots": self.rig.boot_attempts, "sitl_clock": "realtime" if self.realtime else "lockstep"}
        if b.get("wall_s"):
            out["real_time_factor"] = round(b["t"] / b["wall_s"], 3)
        if b.get("busy_s"):
            out["rig_real_time_factor"] = round(b["t"] / b["busy_s"], 3)
        out["fdm_unanswered"] = b.get("missed_replies", 0)
        return out

    def render_fpv(self) -> np.ndarray:
        """The FPV camera at the odometry pose (a kinematic copy of the bridge's model)."""
        from .quadrotor import DRONE_PREFIX
        from .render import FpvRenderer

        if self._renderer is None:
            c = self.settings.camera
            self._render_data = mujoco.MjData(self.rig.sim.model)
            self._renderer = FpvRenderer(self.rig.sim.model, DRONE_PREFIX + "fpv", c.width, c.height, c.shadows)
        o = self._odo()
        d, qa = self._render_data, self.rig.sim.qpos_adr
        d.qpos[qa : qa + 3] = o.p
        d.qpos[qa + 3 : qa + 7] = frames.matrix_to_quat_wxyz(o.R)
        mujoco.mj_forward(self.rig.sim.model, d)
        return self._renderer.render(d)

    def close(self) -> None:
        try:
            super().close()
        finally:
            if self._renderer is not None:
                self._renderer.close()
                self._renderer = None
            self.rig.close()


def sitl_vehicle_or_error(scene, settings, yaw: float) -> BetaflightSitlVehicle:
    """The factory `--vehicle betaflight-sitl` uses."""
    try:
        return BetaflightSitlVehicle(scene, settings, yaw=yaw)
    except SitlError as e:
        raise SitlError(f"betaflight-sitl: {e}") from None
    except (FirmwareUnavailable, VehicleError, msp.MspError) as e:
        raise VehicleError(f"betaflight-sitl: {e}") from None
