"""One geom -> drawable helper and one rotation helper: known extents per kind, quaternions in both orders
against closed form, the bounds and the ESDF of a scene with every kind, the 3D view built from them."""

import math

import numpy as np
import pytest

from vlmppi.world.geometry import drawable, quat_wxyz, quat_xyzw, yaw_matrix
from vlmppi.world.scene import load_scene

EVERY_KIND = """<mujoco>
  <asset><mesh name="wedge" vertex="0 0 0  0.6 0 0  0 0.8 0  0.6 0.8 0  0 0 1.4  0.6 0 1.4"/></asset>
  <worldbody>
    <geom name="floor" type="plane" size="0 0 0.1"/>
    <geom name="box" type="box" size="0.5 0.2 0.1" pos="1 0 0.1" euler="0 0 90"/>
    <geom name="ball" type="sphere" size="0.3" pos="2 1 0.3"/>
    <geom name="egg" type="ellipsoid" size="0.1 0.2 0.3" pos="3 0 0.3"/>
    <geom name="post" type="cylinder" size="0.1 0.5" pos="4 0 0.5"/>
    <geom name="pill" type="capsule" size="0.1 0.4" pos="5 0 0.5"/>
    <geom name="wedge" type="mesh" mesh="wedge" pos="6 0 0"/>
  </worldbody>
</mujoco>"""


@pytest.fixture(scope="module")
def scene(tmp_path_factory, settings):
    path = tmp_path_factory.mktemp("kinds") / "kinds.xml"
    path.write_text(EVERY_KIND)
    return load_scene(str(path), settings.world.scenes_dir, start="0,0,1", goal="7,0,1")


def test_yaw_quaternions_in_both_orders():
    c, s = math.cos(math.pi / 4), math.sin(math.pi / 4)  # a yaw of 90 degrees: half-angle 45
    assert quat_wxyz(yaw_matrix(math.pi / 2)) == pytest.approx((c, 0.0, 0.0, s))
    assert quat_xyzw(yaw_matrix(math.pi / 2)) == pytest.approx((0.0, 0.0, s, c))
    assert yaw_matrix(math.pi / 2) @ np.array([1.0, 0, 0]) == pytest.approx([0.0, 1.0, 0.0])  # x turns to y (left)


def test_every_kind_as_a_drawable(scene):
    d = {g.name: drawable(g) for g in scene.geoms}
    assert {x.kind for x in d.values()} == {"plane", "box", "sphere", "ellipsoid", "cylinder", "capsule", "mesh"}
    assert d["box"].extents == pytest.approx([1.0, 0.4, 0.2])  # along its own axes
    assert d["box"].half_extent_world == pytest.approx([0.2, 0.5, 0.1], abs=1e-9)  # turned 90 degrees in the world
    assert d["ball"].extents == pytest.approx([0.6, 0.6, 0.6])
    assert d["egg"].extents == pytest.approx([0.2, 0.4, 0.6])
    assert d["post"].extents == pytest.approx([0.2, 0.2, 1.0]) and d["post"].length == pytest.approx(1.0)
    assert d["pill"].length == pytest.approx(1.0)  # 0.8 of cylinder and two 0.1 caps
    assert d["floor"].extents == pytest.approx([20.0, 20.0, 0.0])  # an infinite plane, drawn 20 m
    assert len(d["wedge"].hull_vertices) == 6 and len(d["wedge"].hull_faces) == 8  # a prism: 2 + 3 x 2 triangles
    assert d["box"].wxyz == pytest.approx(quat_wxyz(yaw_matrix(math.pi / 2)))


def test_bounds_and_esdf_from_the_same_geometry(scene, settings):
    lo, hi = scene.bounds()
    assert lo[:2] == pytest.approx([0.0, -0.5], abs=1e-6)  # the start at x = 0; the turned box's half length
    assert hi[:2] == pytest.approx([7.0, 1.3], abs=1e-6)  # the goal; the ball's side
    assert hi[2] >= 1.4 - 1e-6  # the wedge's top (a mesh's box is taken about its centre: conservative)
    from vlmppi.world.esdf import build_esdf

    esdf = build_esdf(scene, 0.05, 0.3)
    assert esdf.distance_at([2.0, 1.0, 1.0]) == pytest.approx(0.4, abs=0.02)  # 0.7 above the ball's centre
    assert esdf.distance_at([4.0, 0.4, 0.5]) == pytest.approx(0.3, abs=0.02)  # beside the post
    assert esdf.ground_below([2.0, 1.0, 1.5]) == pytest.approx(0.6, abs=0.02)  # the top of the ball
    assert esdf.ground_below([0.5, -1.0, 1.5]) == pytest.approx(0.0, abs=0.02)  # the floor


def test_the_3d_view_draws_every_kind(scene):
    import viser

    from fake_vlm import free_port
    from vlmppi.server.viser_bridge import add_scene

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        add_scene(server, scene)
    finally:
        server.stop()
