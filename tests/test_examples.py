"""The examples are documentation: they must run."""

import json
import os
import subprocess
import sys

from conftest import ROOT
from console_server import ConsoleServer


def run(*args, timeout=300):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"))
    r = subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env, cwd=ROOT, timeout=timeout)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_fly_one_mode():
    r = run("examples/fly_one_mode.py", "right_hug")
    assert r["reached_goal"] and r["mean_lateral_offset_m"] < -0.3


def test_ground_one_prompt(tmp_path):
    r = run("examples/ground_one_prompt.py", "go over the boxes", str(tmp_path / "o.png"))
    assert r["key"] == "high_fly" and (tmp_path / "o.png").stat().st_size > 10000


def test_render_scene_picture(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"))
    r = subprocess.run(
        [sys.executable, "examples/render_scene_picture.py", "office", str(tmp_path / "p.png")],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "p.png").stat().st_size > 10000


def test_drive_console():
    with ConsoleServer("--time-scale", "1.0", "--latency", "1.0") as s:
        r = run("examples/drive_console.py", "--url", s.url, "--seconds", "4", "keep to the right")
        assert any(mode == "right_hug" and state == "flying" for _, mode, state in r["timeline"])
        assert s.state()["flight_state"] == "holding"


def test_read_a_record():
    r = run("examples/read_a_record.py")
    assert r["complete"] and r["outcome"]["outcome"] == "goal" and r["outcome"]["modes"] == ["high_fly"]
    assert abs(r["counts"]["/telemetry"] - (r["duration_s"] / 0.02 + 1)) <= 1  # 50 Hz from t = 0, and the end
    assert r["max_altitude_m"] > 1.8  # high_fly climbs
