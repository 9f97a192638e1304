"""A map from a scan: the apartment sampled as a noisy cloud (what `vlmppi scenes export-cloud` writes) gives an
ESDF that matches the closed-form one within a voxel in free space; PCD, STL and OBJ read; bad files are clear."""

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from sim_vehicle import vlmppi_env
from vlmppi.world.esdf import build_esdf
from vlmppi.world.scan import (
    MapError,
    esdf_from_points,
    load_or_build_map,
    load_scan_points,
    sample_scene_surfaces,
    write_cloud,
)


@pytest.fixture(scope="module")
def apartment_cloud(tmp_path_factory, apartment):
    path = tmp_path_factory.mktemp("scan") / "apartment.ply"
    # another seed than the other tests' clouds: nothing is tuned on this one
    write_cloud(path, sample_scene_surfaces(apartment, spacing_m=0.03, noise_m=0.01, seed=7))
    return path


def _nodes(esdf):
    axes = [esdf.origin[i] + esdf.voxel * np.arange(esdf.grid.shape[i]) for i in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


def test_the_sampled_cloud_esdf_matches_the_closed_form_within_a_voxel_in_free_space(apartment, apartment_cloud):
    exact = build_esdf(apartment, 0.1, 0.5)
    scan = esdf_from_points(load_scan_points(apartment_cloud), 0.1, 0.5)
    nodes = _nodes(exact)
    d_exact = exact.grid.reshape(-1)
    # free space inside the room (its walls at x = -1, 9 and y = +-2.5, floor 0, ceiling 3), away from surfaces
    inside = np.all((nodes > [-1.0, -2.5, 0.0]) & (nodes < [9.0, 2.5, 3.0]), axis=1)
    free = inside & (d_exact > 0.1)
    assert free.sum() > 100_000
    err = scan.query_planar_np(nodes[free].T) - d_exact[free]
    assert np.abs(err).max() <= 0.1  # within one voxel everywhere
    assert abs(err.mean()) < 0.02 and np.percentile(np.abs(err), 99) < 0.07  # and much closer on the whole


def test_the_map_is_cached_and_its_bounds_are_the_scan(apartment_cloud, tmp_path):
    m1 = load_or_build_map(apartment_cloud, 0.1, 0.5, tmp_path)
    assert len(list(tmp_path.glob("scan-*.npz"))) == 1
    m2 = load_or_build_map(apartment_cloud, 0.1, 0.5, tmp_path)
    assert np.array_equal(m1.esdf.grid, m2.esdf.grid) and m1.n_points == m2.n_points
    # the walls' outer faces and the floor plane's size bound the apartment's scan
    assert np.allclose(m1.lo, [-2.0, -3.5, 0.0], atol=0.06) and np.allclose(m1.hi, [10.0, 3.5, 3.1], atol=0.06)


def test_pcd_stl_and_obj_maps(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))  # a unit cube at the origin
    for suffix in (".stl", ".obj"):
        path = tmp_path / f"cube{suffix}"
        box.export(path)
        e = load_or_build_map(path, 0.05, 0.5, None, sample_m=0.02).esdf
        # the grid spans the points +- 0.5 m: 0.4 m from the +x face (at x = 0.5), 0.3 m above the top face
        assert abs(e.distance_at([0.9, 0.0, 0.0]) - 0.4) < 0.03
        assert abs(e.distance_at([0.1, 0.2, 0.8]) - 0.3) < 0.03
        assert e.distance_at([0.5, 0.0, 0.0]) <= 0.0  # on the surface
    pts = np.random.default_rng(3).uniform(-1, 1, (5000, 3))
    pts[:, 2] = 0.0  # a scanned floor patch
    write_cloud(tmp_path / "floor.pcd", pts)
    e = load_or_build_map(tmp_path / "floor.pcd", 0.1, 0.5, None).esdf
    assert abs(e.distance_at([0.0, 0.0, 0.4]) - 0.4) < 0.05


@pytest.mark.parametrize(
    "name,content,match",
    [
        ("missing.ply", None, "not found"),
        ("map.xyz", b"1 2 3\n", "unknown map format"),
        ("torn.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 99999\n", "cannot read|too few"),
        ("tiny.pcd", None, "too few"),
    ],
)
def test_bad_map_files_are_clear_errors(tmp_path, name, content, match):
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    elif name == "tiny.pcd":
        write_cloud(path, np.zeros((10, 3)))
    with pytest.raises(MapError, match=match):
        load_scan_points(path)


def _vlmppi(*args):
    return subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", *args], capture_output=True, text=True, env=vlmppi_env(), cwd=ROOT
    )


def test_export_cloud_and_fly_on_it(tmp_path):
    out = _vlmppi("scenes", "export-cloud", "office", str(tmp_path / "office.ply"), "--spacing", "0.05")
    assert out.returncode == 0, out.stderr
    assert "points of office" in out.stdout
    out = _vlmppi("fly", "--scene", "office", "--map", str(tmp_path / "office.ply"), "--mode", "left_hug", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["reached_goal"] and not res["collided"] and res["mean_lateral_offset_m"] > 0.3
    bad = _vlmppi("fly", "--map", str(tmp_path / "nope.ply"), "--json")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "no such file" in bad.stderr
    bad = _vlmppi("scenes", "export-cloud", "apartment", str(tmp_path / "x.txt"))
    assert bad.returncode == 2 and ".ply or .pcd" in bad.stderr
