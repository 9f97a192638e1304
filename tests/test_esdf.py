"""The ESDF against analytic distances, its mesh path, its cache and its trilinear lookup."""

import numpy as np
import pytest
import torch

from vlmppi.world import build_esdf, load_or_build_esdf, load_scene

SCENE = """<mujoco><asset>{asset}</asset><worldbody>{geoms}</worldbody></mujoco>"""


def scene_file(tmp_path, geoms, asset="", name="w.xml"):
    path = tmp_path / name
    path.write_text(SCENE.format(asset=asset, geoms=geoms))
    return path


def box_distance(p, c, h):
    q = np.abs(p - c) - h
    return np.linalg.norm(np.maximum(q, 0), axis=-1) + np.minimum(q.max(axis=-1), 0)


@pytest.fixture
def rng():
    return np.random.default_rng(0)


def test_box_and_sphere_match_closed_form(tmp_path, settings, rng):
    path = scene_file(
        tmp_path, '<geom type="box" size="0.5 0.3 0.4" pos="1 0 1"/><geom type="sphere" size="0.4" pos="-1 0.5 1"/>'
    )
    scene = load_scene(str(path), settings.world.scenes_dir, start="0,0,1", goal="2,0,1")
    esdf = build_esdf(scene, voxel=0.05, padding=0.5)
    pts = rng.uniform(esdf.lo + 0.05, esdf.hi - 0.05, size=(2000, 3))
    exact = np.minimum(
        box_distance(pts, np.array([1, 0, 1.0]), np.array([0.5, 0.3, 0.4])),
        np.linalg.norm(pts - np.array([-1, 0.5, 1.0]), axis=1) - 0.4,
    )
    got = esdf.query_np(pts)
    # trilinear interpolation of an exact field: error bounded by the field's curvature over a voxel
    assert np.abs(got - exact).max() < 0.03
    assert np.abs(got - exact).mean() < 0.005
    # signs: inside negative, outside positive
    assert esdf.query_np(np.array([[1, 0, 1.0]]))[0] == pytest.approx(-0.3, abs=1e-3)
    assert esdf.query_np(np.array([[-1, 0.5, 1.0]]))[0] == pytest.approx(-0.4, abs=0.01)


def test_lookup_is_exact_at_nodes_and_linear_between(tmp_path, settings):
    path = scene_file(tmp_path, '<geom type="box" size="0.5 0.5 0.5" pos="0 0 0"/>')
    scene = load_scene(str(path), settings.world.scenes_dir, start="1,0,0", goal="-1.2,0,0")
    esdf = build_esdf(scene, voxel=0.1, padding=0.3)
    i, j, k = 3, 4, 5
    node = esdf.origin + 0.1 * np.array([i, j, k])
    assert esdf.query_np(node[None])[0] == pytest.approx(esdf.grid[i, j, k], abs=1e-6)
    mid = node + np.array([0.05, 0, 0])
    assert esdf.query_np(mid[None])[0] == pytest.approx(0.5 * (esdf.grid[i, j, k] + esdf.grid[i + 1, j, k]), abs=1e-6)
    # the one-point numpy path agrees with the batched torch path
    for q in (mid, node + np.array([0.033, 0.071, 0.012]), np.array([-5.0, 0.0, 0.0])):
        assert esdf.distance_at(q) == pytest.approx(float(esdf.query_np(q[None])[0]), abs=1e-5)
    # batched shapes come back as given
    pts = torch.zeros(2, 3, 4, 3)
    assert esdf.query(pts).shape == (2, 3, 4)


def test_capsule_cylinder_ellipsoid_and_mesh(tmp_path, settings):
    cube = " ".join(f"{x} {y} {z}" for x in (-0.3, 0.3) for y in (-0.3, 0.3) for z in (-0.3, 0.3))
    path = scene_file(
        tmp_path,
        '<geom type="capsule" size="0.1 0.3" pos="0 2 1"/>'
        '<geom type="cylinder" size="0.2 0.3" pos="0 -2 1"/>'
        '<geom type="ellipsoid" size="0.3 0.2 0.1" pos="2 2 1"/>'
        '<geom type="mesh" mesh="cube" pos="2 -2 1"/>',
        asset=f'<mesh name="cube" vertex="{cube}"/>',
    )
    scene = load_scene(str(path), settings.world.scenes_dir, start="0,0,1", goal="3,0,1")
    esdf = build_esdf(scene, voxel=0.05, padding=0.5)
    q = lambda *p: float(esdf.query_np(np.array([p]))[0])  # noqa: E731
    assert q(0, 2.5, 1) == pytest.approx(0.4, abs=0.01)  # capsule side
    assert q(0, 2, 1.8) == pytest.approx(0.4, abs=0.01)  # capsule cap
    assert q(0, -2.6, 1) == pytest.approx(0.4, abs=0.01)  # cylinder side
    assert q(0, -2, 1.7) == pytest.approx(0.4, abs=0.01)  # cylinder top
    assert q(2.7, 2, 1) == pytest.approx(0.4, abs=0.01)  # ellipsoid along its long axis
    assert q(2, 2, 1) < 0
    # the mesh is its convex hull, a 0.6 m cube: inside exact, outside within a voxel
    assert q(2, -2, 1) == pytest.approx(-0.3, abs=0.01)
    assert q(2.8, -2, 1) == pytest.approx(0.5, abs=0.05)
    assert q(2, -2, 1.5) == pytest.approx(0.2, abs=0.05)


def test_cache_is_keyed_by_content(tmp_path, settings):
    a = scene_file(tmp_path, '<geom type="box" size="0.2 0.2 0.2" pos="1 0 1"/>', name="a.xml")
    scene = load_scene(str(a), settings.world.scenes_dir, start="0,0,1", goal="2,0,1")
    cache = tmp_path / "cache"
    e1 = load_or_build_esdf(scene, 0.1, 0.5, cache)
    files = list(cache.iterdir())
    assert len(files) == 1
    e2 = load_or_build_esdf(scene, 0.1, 0.5, cache)
    assert np.array_equal(e1.grid, e2.grid) and list(cache.iterdir()) == files
    # the same geometry under another file name shares the entry; other geometry gets its own
    b = scene_file(tmp_path, '<geom type="box" size="0.2 0.2 0.2" pos="1 0 1"/>', name="b.xml")
    load_or_build_esdf(load_scene(str(b), settings.world.scenes_dir, start="0,0,1", goal="2,0,1"), 0.1, 0.5, cache)
    assert len(list(cache.iterdir())) == 1
    c = scene_file(tmp_path, '<geom type="box" size="0.3 0.2 0.2" pos="1 0 1"/>', name="c.xml")
    load_or_build_esdf(load_scene(str(c), settings.world.scenes_dir, start="0,0,1", goal="2,0,1"), 0.1, 0.5, cache)
    assert len(list(cache.iterdir())) == 2
    # a torn cache file is rebuilt, not trusted
    files[0].write_bytes(b"not an npz")
    e3 = load_or_build_esdf(scene, 0.1, 0.5, cache)
    assert np.array_equal(e1.grid, e3.grid)


def test_apartment_has_both_passages_and_room_to_overfly(apartment_esdf, settings):
    r = settings.vehicle.radius_m + settings.planning.collision.eps_nom_m
    q = lambda *p: float(apartment_esdf.query_np(np.array([p]))[0])  # noqa: E731
    assert q(2.8, 0.0, 1.0) < 0  # the boxes block the axis at cruise height
    assert q(2.8, 0.8, 1.0) > r  # left passage
    assert q(2.8, -1.7, 1.0) > r  # right passage
    assert q(2.8, -0.4, 2.2) > r  # over the boxes, under the ceiling
