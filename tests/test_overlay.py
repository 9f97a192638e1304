"""The overlay a selector chooses from: clipping at the near plane and the image border, hiding behind
nearer surfaces (depth), numbered markers at the far ends, the legend strip, thicker flown line, dashed
unavailable ones; and the legibility measures."""

import numpy as np
import pytest

from vlmppi.config import CameraConfig
from vlmppi.grounding import legibility
from vlmppi.grounding.camera import PinholeCamera, to_camera
from vlmppi.grounding.overlay import drawn_polylines, fpv_overlay, hex_rgb, legend_height, visible_polylines
from vlmppi.modes import MODES

# a level camera at the body origin: world x forward, y left, z up -> optical z forward, x right, y down
CAM = PinholeCamera.from_config(CameraConfig(pitch_deg=0.0, t_bc_m=(0.0, 0.0, 0.0)))
R, T = np.eye(3), np.zeros(3)


def line(a, b, n=33):
    return np.linspace(a, b, n)


def test_a_line_leaving_the_image_is_cut_exactly_at_the_border():
    # 4 m ahead, from the centre to 6 m left: u = 320 - 380 * y / x leaves the image at u = 0, i.e. y = 3.37 m
    pts = line([4.0, 0.0, 0.0], [4.0, 6.0, 0.0])
    polys = visible_polylines(pts, R, T, CAM)
    assert len(polys) == 1
    u = polys[0][:, 0]
    assert u[0] == pytest.approx(320.0) and u[-1] == pytest.approx(0.0, abs=1e-6)
    assert np.all(np.abs(polys[0][:, 1] - 240.0) < 1e-6)


def test_a_line_from_behind_the_camera_starts_at_the_near_plane():
    # from 1 m behind to 3 m ahead, 0.5 m below: only z_c > 0.05 is drawn, and it enters at the bottom border
    pts = line([-1.0, 0.0, -0.5], [3.0, 0.0, -0.5])
    polys = visible_polylines(pts, R, T, CAM)
    assert len(polys) == 1
    v = polys[0][:, 1]
    assert v[0] == pytest.approx(CAM.height - 1.0, abs=1e-6)  # cut at the border, not a few waypoints in
    assert v[-1] == pytest.approx(240 + 380 * 0.5 / 3.0, abs=1e-6)
    assert np.all(np.diff(v) < 0)  # walks up the image towards its far end


def test_the_part_behind_a_nearer_surface_is_hidden():
    # a line 4 m ahead running from the left to the right; the depth image says a wall stands at 2 m on the
    # left half of the picture: the left half of the line is behind it
    pts = line([4.0, 2.0, 0.0], [4.0, -2.0, 0.0])
    depth = np.full((CAM.height, CAM.width), 10.0, dtype=np.float32)
    depth[:, :320] = 2.0
    seen = visible_polylines(pts, R, T, CAM, depth)
    assert len(seen) == 1 and seen[0][:, 0].min() >= 320 - 7  # within one sub-segment of the wall's edge
    depth[:] = 4.02  # the surface just behind the line (it is drawn on it): within the tolerance, visible
    assert visible_polylines(pts, R, T, CAM, depth)[0][:, 0].min() < 200


def test_depth_rendered_by_mujoco_matches_the_projection(tmp_path):
    """MuJoCo's depth at the pixel where a box face projects equals the face's z in the camera frame."""
    from vlmppi.config import Settings
    from vlmppi.sim.vehicle import MujocoVehicle
    from vlmppi.world import load_scene

    path = tmp_path / "wall.xml"
    path.write_text(
        "<mujoco><worldbody>"
        '<geom type="plane" size="9 9 .1"/>'
        '<geom name="wall" type="box" size="0.05 3 2" pos="3.05 0 2"/>'
        "</worldbody></mujoco>"
    )
    settings = Settings()
    scene = load_scene(str(path), settings.world.scenes_dir, start="0,0,1", goal="2,0,1")
    veh = MujocoVehicle(scene, settings, yaw=0.0)
    depth = veh.render_fpv_depth()
    st = veh.state()
    veh.close()
    cam = PinholeCamera.from_config(settings.camera)
    p = np.array([[3.0, 0.3, 1.2]])  # a point on the wall's face
    (u, v), z = cam_pixel(p, st, cam)
    assert depth[int(round(v)), int(round(u))] == pytest.approx(z, abs=0.03)


def cam_pixel(p, st, cam):
    pc = to_camera(p, st.R, st.p, cam)[0]
    return (cam.fx * pc[0] / pc[2] + cam.cx, cam.fy * pc[1] / pc[2] + cam.cy), pc[2]


def colour_mask(img, hex_colour, tol=30):
    c = np.array(hex_rgb(hex_colour))
    return np.abs(img.astype(int) - c).max(axis=-1) < tol


def six_fanned_candidates():
    """Six straight 3 m candidates fanning out ahead of a level camera, each ending at its own place."""
    out = {}
    for k in range(6):
        y = (k - 2.5) * 0.5
        out[k] = line([0.3, 0.0, -0.3], [3.5, y, -0.3 + 0.1 * k])
    return out


def test_markers_legend_highlight_and_dashes():
    img = np.full((480, 640, 3), 128, np.uint8)
    cands = six_fanned_candidates()
    feasible = {k: k != 4 for k in cands}  # high_fly not on offer: dashed, hollow in the legend
    out = fpv_overlay(img, cands, feasible, R, T, CAM, line_width=4, highlight=2)
    lh = legend_height(480)
    body, strip = out[: 480 - lh], out[480 - lh :]
    assert strip.mean() < 100  # the dark strip along the bottom
    for m in MODES:
        assert colour_mask(strip, m.colour).sum() > 10, m.key  # every mode in the legend, in its colour
    polys = drawn_polylines(cands, feasible, R, T, CAM)
    for k in (0, 1, 3, 5):
        x, y = polys[k][-1][-1]
        x0, y0 = int(x), int(y)
        around = colour_mask(body[max(0, y0 - 14) : y0 + 14, max(0, x0 - 14) : x0 + 14], MODES[k].colour)
        assert around.sum() > 80, MODES[k].key  # a filled disc in the line's colour at its far end
    flown = colour_mask(body, MODES[2].colour).sum()
    other = colour_mask(body, MODES[3].colour).sum()
    assert flown > 1.3 * other  # the flown line is thicker (similar length, one more colour)
    # the dashed candidate: along its polyline, its colour comes and goes
    q = legibility.resample_by_arc_length(polys[4][0], 2.0)
    q = q[(q[:, 1] < 480 - lh - 3)][:-15]  # above the legend, short of the marker
    mask = colour_mask(out, MODES[4].colour)
    on = np.array([mask[int(round(b)), int(round(a))] for a, b in q], dtype=int)
    runs = np.count_nonzero(np.diff(on) != 0)
    assert runs >= 6  # several dashes, not one line


def test_markers_that_meet_are_moved_apart():
    img = np.zeros((480, 640, 3), np.uint8)
    end = [3.0, 0.0, 0.0]
    cands = {k: line([0.5, 0.3 * (k - 2.5), -0.2], end) for k in range(6)}  # all end at the same point
    out = fpv_overlay(img, cands, dict.fromkeys(cands, True), R, T, CAM, legend=False)
    for m in MODES:
        assert colour_mask(out, m.colour).sum() > 100, m.key  # six discs visible, none hidden under another


def test_legibility_measures():
    loop = np.array([[0, 0], [10, 0], [10, 10], [5, -5]], float)  # the last segment crosses the first
    assert legibility.self_intersects([loop])
    assert not legibility.self_intersects([np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)])
    assert not legibility.self_intersects([np.array([[0, 0], [5, 0]]), np.array([[6, 0], [9, 0]])])
    # a quarter circle of radius 1 m turns 90 degrees over pi/2 m: 57.3 deg/m
    a = np.linspace(0, np.pi / 2, 200)
    turn, length = legibility.turning(np.stack([np.cos(a), np.sin(a), 0 * a], 1))
    assert turn == pytest.approx(90.0, abs=3.0) and length == pytest.approx(np.pi / 2, rel=1e-3)
    # a straight line with millimetre jitter, as a hovering plan has: no turning at the 5 cm scale
    rng = np.random.default_rng(0)
    jitter = np.column_stack([np.linspace(0, 1, 400), rng.normal(0, 0.0005, 400), np.zeros(400)])
    fine = legibility.turning(jitter, spacing_m=0.002)[0]
    assert legibility.turning(jitter)[0] < 0.1 * fine
    recs = [{"mode": 0, "self_intersecting": True, "turning_deg": 30.0, "length_m": 1.0},
            {"mode": 1, "self_intersecting": False, "turning_deg": 10.0, "length_m": 3.0}]  # fmt: skip
    s = legibility.summarize(recs)
    assert s["self_intersecting_share"] == 0.5 and s["turning_deg_per_m"] == pytest.approx(10.0)  # 40 deg / 4 m
