"""Start `vlmppi serve` (or `vlmppi replay`) as a real process on free loopback ports and wait until it answers."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import httpx

from conftest import ROOT
from fake_vlm import free_port


class ConsoleServer:
    def __init__(
        self, *args: str, host: str = "127.0.0.1", env: dict | None = None, viser: bool = False, command: str = "serve"
    ):
        self.port = free_port()
        self.viser_port = free_port() if viser else 0
        self.host = host
        e = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), **(env or {}))
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "vlmppi.cli",
                command,
                "--host",
                host,
                "--port",
                str(self.port),
                "--viser-port",
                str(self.viser_port),
                *args,
            ],
            cwd=ROOT,
            env=e,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.url = f"http://127.0.0.1:{self.port}"

    def __enter__(self):
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"serve exited: {self.proc.stderr.read()}")
            try:
                if httpx.get(self.url + "/api/health", timeout=1).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.3)
        raise RuntimeError("serve did not come up")

    def __exit__(self, *exc):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()

    def state(self) -> dict:
        return httpx.get(self.url + "/api/state", timeout=5).json()

    def wait_for(self, pred, timeout: float = 30.0, what: str = "condition") -> dict:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            s = self.state()
            if pred(s):
                return s
            time.sleep(0.1)
        raise AssertionError(
            f"timed out waiting for {what}; last state: "
            f"{ {k: s[k] for k in ('t', 'flight_state', 'mode', 'mode_source', 'speed_mps')} }"
        )
