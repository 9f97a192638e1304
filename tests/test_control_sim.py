"""The PID tracker's step response, the flight controller in MuJoCo, contacts as collisions."""

import math

import numpy as np
import pytest

from vlmppi.control.pid import PidTracker, Reference
from vlmppi.sim.vehicle import MujocoVehicle
from vlmppi.world import load_scene


def hold_reference(p, yaw=0.0):
    return Reference(t0=0.0, times=np.array([0.0, 1e6]), states=np.array([[*p, 0, 0, 0, yaw]] * 2))


def test_pid_step_response_on_the_mujoco_quadrotor(settings, apartment):
    """A 1 m step in the reference position: the drone gets there, with little overshoot, no oscillation."""
    veh = MujocoVehicle(apartment, settings)
    pid = PidTracker(settings.control)
    target = apartment.mission.start + np.array([1.0, 0.0, 0.0])
    ref = hold_reference(target)
    xs, dt = [], 1.0 / settings.rates.pid_hz
    for _ in range(int(6.0 / dt)):
        st = veh.state()
        v, r = pid.update(st.t, st.p, st.yaw, ref, dt)
        veh.command(v, r)
        veh.advance(dt)
        xs.append(veh.state().p[0] - apartment.mission.start[0])
    xs = np.array(xs)
    t_reach = np.argmax(xs > 0.9) * dt
    assert 0.3 < t_reach < 2.5
    assert xs.max() < 1.15  # overshoot under 15 %
    assert abs(xs[-1] - 1.0) < 0.03  # settles
    assert not veh.collided()


def test_pid_yaw_and_body_frame():
    """Facing +y (yaw 90 deg), a reference ahead in +y is a forward (body x) command."""
    from vlmppi.config import ControlConfig

    pid = PidTracker(ControlConfig(ki_pos=0.0, kd_pos=0.0))
    v, r = pid.update(0.0, np.zeros(3), math.pi / 2, hold_reference([0, 1.0, 0], yaw=math.pi / 2), 0.02)
    assert v[0] > 0.5 and abs(v[1]) < 1e-9
    _, r = pid.update(0.0, np.zeros(3), 0.0, hold_reference([0, 0, 0], yaw=0.5), 0.02)
    assert r > 0  # turn left towards the reference heading


def test_quadrotor_mass_rotors_and_hover(settings, apartment):
    veh = MujocoVehicle(apartment, settings)
    m = veh.model
    assert float(m.body_subtreemass[veh.sim.body_id]) == pytest.approx(settings.vehicle.mass_kg)
    assert m.nu == 4 and m.opt.timestep == pytest.approx(0.002)
    veh.command(np.zeros(3), 0.0)
    veh.advance(2.0)
    st = veh.state()
    assert np.linalg.norm(st.p - apartment.mission.start) < 0.02 and np.linalg.norm(st.v) < 0.02
    thrusts = veh.data.ctrl[veh.sim.actuator_ids]
    assert thrusts.sum() == pytest.approx(settings.vehicle.mass_kg * 9.81, rel=0.02)


def test_velocity_commands_in_the_heading_frame(settings, apartment):
    veh = MujocoVehicle(apartment, settings, yaw=math.pi / 2)  # facing +y
    veh.command(np.array([0.8, 0.0, 0.0]), 0.0)
    veh.advance(2.0)
    st = veh.state()
    assert st.v[1] == pytest.approx(0.8, abs=0.08) and abs(st.v[0]) < 0.08
    veh.command(np.array([0.0, 0.0, 0.0]), 0.6)
    yaw0 = st.yaw
    veh.advance(1.0)
    assert veh.state().yaw - yaw0 == pytest.approx(0.6, abs=0.15)


def test_contact_with_the_world_is_a_collision(settings, apartment):
    veh = MujocoVehicle(apartment, settings)
    veh.command(np.array([0.0, -1.5, 0.0]), 0.0)  # straight into the right wall
    for _ in range(300):
        veh.advance(0.02)
        if veh.collided():
            break
    assert veh.collided() and veh.contact_geom == "wall_right"


def test_the_users_file_is_never_written(tmp_path, settings):
    path = tmp_path / "w.xml"
    text = '<mujoco><worldbody><geom type="box" size="1 1 .1" pos="0 0 -.1"/></worldbody></mujoco>'
    path.write_text(text)
    scene = load_scene(str(path), settings.world.scenes_dir, start="0,0,1", goal="1,0,1")
    before = path.stat().st_mtime_ns
    MujocoVehicle(scene, settings)
    assert path.read_text() == text and path.stat().st_mtime_ns == before
