"""Fast start and the hot paths rewritten for speed: commands that plan nothing import no torch, a
headless fly imports no torch either (the fused planner), and the flight controller written in
plain floats equals its matrix form."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

PROBE = """
import runpy, sys
sys.argv = ["vlmppi", *{args!r}]
try:
    runpy.run_module("vlmppi.cli", run_name="__main__")
except SystemExit:
    pass
heavy = [m for m in ("torch", "mujoco", "numba", "ray") if m in sys.modules]
print("HEAVY " + ",".join(heavy), file=sys.stderr)
"""


def _imports_after(*args, tmp_path=None) -> set[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), VLMPPI_PLANNING__BACKEND="fused")
    r = subprocess.run(
        [sys.executable, "-c", PROBE.format(args=list(args))], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    line = [x for x in r.stderr.splitlines() if x.startswith("HEAVY")][-1]
    return set(filter(None, line[6:].split(",")))


@pytest.mark.parametrize("args", [["--help"], ["config"], ["runs", "--json"], ["schema"], ["fly", "--help"]])
def test_commands_that_plan_nothing_import_no_torch_or_mujoco(args, tmp_path):
    assert _imports_after(*args, tmp_path=tmp_path) == set()


def test_replay_start_imports_no_torch(tmp_path):
    """Up to reading the record (here a missing one: the command stops there with its usage error)."""
    assert "torch" not in _imports_after("replay", str(tmp_path / "none.mcap"), tmp_path=tmp_path)


def test_a_headless_fly_imports_no_torch(tmp_path):
    heavy = _imports_after("fly", "--mode", "shortest", "--timeout", "0.2", "--no-record", tmp_path=tmp_path)
    assert "torch" not in heavy and {"mujoco", "numba"} <= heavy


def test_bench_reports_fused_and_reference_in_one_run():
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), VLMPPI_PLANNING__BACKEND="fused")
    env.pop("VLMPPI_PLANNING__THREADS", None)
    cmd = [sys.executable, "-m", "vlmppi.cli", "bench", "--json", "--iterations", "3", "--no-flight"]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT, timeout=900)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout.strip().splitlines()[-1])
    for key, backend in (("paper_size", "fused"), ("large", "fused"), ("paper_size_reference", "torch")):
        assert res[key]["backend"] == backend and res[key]["median_ms"] > 0
    assert res["large_reference"]["shape"] == res["large"]["shape"] == [6, 1024, 64]
    assert res["paper_size"]["state_steps_per_s"] > 0 and res["fused_speedup"]["paper_size"] > 0
    assert 0 < res["startup_s"] < 600
    assert res["threads"] == 1  # the default: one compute thread per process
    assert res["vectors"] in ("512-bit", "numba's default")  # what the fused kernels were compiled for
    if (os.cpu_count() or 1) > 1:  # and the same step with every core
        for key in ("paper_size_all_cores", "large_all_cores"):
            assert res[key]["threads"] == os.cpu_count() and res[key]["backend"] == "fused", res[key]


def _thrusts_matrix_form(fc, R, omega_body, v_world, v_cmd_body, yaw_rate_cmd, dt, yaw_sp):
    """The controller as the geometric-control papers write it (numpy matrices): the reference."""
    c, G = fc.cfg, 9.81
    yaw = math.atan2(R[1, 0], R[0, 0])
    yaw_sp += yaw_rate_cmd * dt
    err = math.atan2(math.sin(yaw_sp - yaw), math.cos(yaw_sp - yaw))
    if abs(err) > 0.5:
        yaw_sp = yaw + math.copysign(0.5, err)
    cy, sy = math.cos(yaw), math.sin(yaw)
    v_cmd = np.array([cy * v_cmd_body[0] - sy * v_cmd_body[1], sy * v_cmd_body[0] + cy * v_cmd_body[1], v_cmd_body[2]])
    a = c.k_vel * (v_cmd - v_world)
    axy = math.hypot(a[0], a[1])
    if axy > c.a_max_xy_mps2:
        a[0:2] *= c.a_max_xy_mps2 / axy
    a[2] = min(max(a[2], -c.a_max_z_mps2), c.a_max_z_mps2)
    F = fc.m * (a + np.array([0.0, 0.0, G]))
    F[2] = max(F[2], 0.1 * fc.m * G)
    fxy, fxy_max = math.hypot(F[0], F[1]), F[2] * math.tan(c.tilt_max_rad)
    if fxy > fxy_max:
        F[0:2] *= fxy_max / fxy
    b3 = F / np.linalg.norm(F)
    b2 = np.cross(b3, [math.cos(yaw_sp), math.sin(yaw_sp), 0.0])
    b2 /= np.linalg.norm(b2)
    Rd = np.column_stack([np.cross(b2, b3), b2, b3])
    E = Rd.T @ R - R.T @ Rd
    e_R = 0.5 * np.array([E[2, 1], E[0, 2], E[1, 0]])
    omega_d = -np.array([c.k_att, c.k_att, c.k_yaw]) * e_R + R.T @ np.array([0.0, 0.0, yaw_rate_cmd])
    tau = fc.J * c.k_rate * (omega_d - omega_body) + np.cross(omega_body, fc.J * omega_body)
    return np.clip(fc.mix_inv @ np.array([float(F @ R[:, 2]), *tau]), 0.0, fc.f_max)


def test_flight_controller_in_floats_equals_its_matrix_form(settings):
    from scipy.spatial.transform import Rotation

    from vlmppi.control.flight_controller import FlightController
    from vlmppi.sim.quadrotor import mixing_matrix

    v = settings.vehicle
    fc = FlightController(v.flight_controller, v.mass_kg, np.array([0.011, 0.012, 0.021]), mixing_matrix(v), 6.0)
    rng = np.random.default_rng(4)
    for i in range(300):  # near hover and arbitrary attitudes; gentle and saturating commands
        rot = Rotation.random(random_state=i) if i % 3 == 0 else Rotation.from_euler("xyz", rng.normal(0, 0.3, 3))
        R = rot.as_matrix()
        args = (R, rng.normal(0, 1, 3), rng.normal(0, 1, 3), rng.normal(0, 2, 3), float(rng.normal(0, 1)), 0.002)
        fc.yaw_sp = yaw_sp = float(rng.uniform(-3, 3))
        expected = _thrusts_matrix_form(fc, *args, yaw_sp)
        np.testing.assert_allclose(fc.thrusts(*args), expected, atol=1e-12)
