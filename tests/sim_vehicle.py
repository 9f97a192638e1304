"""Start `vlmppi sim-vehicle` (the MuJoCo quadrotor as a PX4-like MAVLink vehicle) as a real process on free
loopback ports, wait until it answers, kill it at the end."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import httpx

from conftest import ROOT
from fake_vlm import free_port

# one thread per numeric library: the machine is shared and small
THREAD_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "VLMPPI_PLANNING__THREADS": "1", "MUJOCO_GL": "egl"}


def over_dining_table(x: float, y: float, margin: float = 0.1) -> bool:
    """Within the apartment's dining-table top (x 4.7..5.9, y -0.15..0.75) grown by the drone's radius."""
    return 4.7 - margin <= x <= 5.9 + margin and -0.15 - margin <= y <= 0.75 + margin


def until(pred, timeout: float, what: str):
    """pred()'s first truthy value, polled every 0.1 s for ``timeout`` seconds; else an AssertionError."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def vlmppi_env(extra: dict | None = None) -> dict:
    return dict(os.environ, PYTHONPATH=str(ROOT / "backend"), **THREAD_ENV, **(extra or {}))


class SimVehicle:
    """``params``: PX4 parameters (COM_OF_LOSS_T=...); ``args``: more sim-vehicle flags."""

    def __init__(self, *args: str, params: dict | None = None, camera: bool = True, scene: str = "apartment"):
        self.udp_port = free_udp_port()
        self.camera_port = free_port() if camera else 0
        cmd = [
            sys.executable,
            "-m",
            "vlmppi.cli",
            "sim-vehicle",
            "--scene",
            scene,
            "--mavlink",
            f"udpout:127.0.0.1:{self.udp_port}",
            "--camera-port",
            str(self.camera_port),
            *args,
        ]
        for k, v in (params or {}).items():
            cmd += ["--param", f"{k}={v}"]
        self.proc = subprocess.Popen(
            cmd, cwd=ROOT, env=vlmppi_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        self.connect = f"udpin:127.0.0.1:{self.udp_port}"  # what the companion (vlmppi, MAVSDK) listens on
        self.url = f"http://127.0.0.1:{self.camera_port}"
        self.stream = self.url + "/fpv.mjpg"

    def __enter__(self):
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"sim-vehicle exited: {self.proc.stderr.read()}")
            if not self.camera_port:
                if self.proc.stdout.readline().startswith("vlmppi sim-vehicle"):
                    return self
                continue
            try:
                if httpx.get(self.url + "/status", timeout=1).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.3)
        raise RuntimeError("sim-vehicle did not come up")

    def __exit__(self, *exc):
        self.kill()

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=10)

    def status(self) -> dict:
        return httpx.get(self.url + "/status", timeout=5).json()

    def fault(self, **faults) -> dict:
        r = httpx.post(self.url + "/fault", json=faults, timeout=5)
        assert r.status_code == 200, r.text
        return r.json()

    def wait_for(self, pred, timeout: float, what: str) -> dict:
        deadline = time.monotonic() + timeout
        s = None
        while time.monotonic() < deadline:
            s = self.status()
            if pred(s):
                return s
            time.sleep(0.2)
        raise AssertionError(f"timed out waiting for {what}; the sim-vehicle says {s}")
