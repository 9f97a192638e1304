"""The camera from a stream: OpenCV reads the sim-vehicle's MJPEG in its own thread (newest frame wins), the
calibration YAML gives the projection, a stopped stream turns stale and comes back; bad calibrations are clear."""

import time

import httpx
import numpy as np
import pytest

from sim_vehicle import SimVehicle, until
from vlmppi.grounding.camera import PinholeCamera, project_to_pixels
from vlmppi.grounding.stream import CalibrationError, StreamCamera, load_calibration


def test_a_ros_style_calibration_gives_the_projection(tmp_path, settings):
    path = tmp_path / "cam.yaml"
    path.write_text(
        "image_width: 1280\nimage_height: 720\n"
        "camera_matrix: {rows: 3, cols: 3, data: [900.0, 0.0, 650.0, 0.0, 905.0, 350.0, 0.0, 0.0, 1.0]}\n"
        "distortion_coefficients: {rows: 1, cols: 5, data: [0.0, 0.0, 0.0, 0.0, 0.0]}\n"
        "t_bc_m: [0.1, 0.0, 0.05]\npitch_deg: 0.0\n"
    )
    cfg, cam, dist = load_calibration(path, settings.camera)
    assert (cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy) == (1280, 720, 900.0, 905.0, 650.0, 350.0)
    assert dist is None and cfg.width == 1280 and cfg.t_bc_m == (0.1, 0.0, 0.05)
    # a point 5 m straight ahead of the camera (pitch 0) lands on the principal point: eq. 12-14 use the file
    uv, ok = project_to_pixels(np.array([[5.1, 0.0, 1.05]]), np.eye(3), np.array([0.0, 0.0, 1.0]), cam)
    assert ok[0] and np.allclose(uv[0], [650.0, 350.0])


@pytest.mark.parametrize(
    "text,match",
    [
        ("image_width: 640\n", "image_width and image_height"),
        ("image_width: 640\nimage_height: 480\ncamera_matrix: [1, 2, 3]\n", "camera_matrix must hold 9"),
        ("image_width: 640\nimage_height: 480\ncamera_matrix: [0,0,1,0,0,1,0,0,1]\n", "focal lengths"),
        ("- a list\n", "expected a mapping"),
        ("image_width: [\n", "not valid YAML"),
    ],
)
def test_bad_calibrations_are_clear(tmp_path, settings, text, match):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(CalibrationError, match=match):
        load_calibration(path, settings.camera)


def test_the_stream_newest_frame_wins_goes_stale_when_stopped_and_comes_back(tmp_path, settings):
    with SimVehicle() as sv:
        calib = tmp_path / "sim.yaml"
        calib.write_text(httpx.get(sv.url + "/calibration.yaml", timeout=5).text)
        _, cam, dist = load_calibration(calib, settings.camera)
        assert cam.fx == settings.camera.fx and cam.R_CB.shape == (3, 3)
        stream = StreamCamera(sv.stream, cam, dist)
        try:
            f = until(stream.latest, 60, "the first frame")
            assert f.image.shape == (480, 640, 3) and f.image.dtype == np.uint8 and f.image.std() > 5
            s = until(lambda: (s := stream.status())["fps"] > 2 and s, 30, "a steady stream")
            assert s["status"] == "ok" and s["age_s"] < 1.0
            seq = stream.latest().seq
            time.sleep(1.0)
            assert stream.latest().seq > seq  # frames keep coming; only the newest is kept
            sv.fault(camera="stop")
            until(lambda: stream.status()["status"] in ("stale", "dead"), 30, "the stream going stale")
            assert stream.latest().age_s > 1.0 and "old" in stream.describe()
            sv.fault(camera="ok")
            until(lambda: stream.status()["status"] == "ok", 60, "the stream back")
            assert stream.latest().age_s < 1.0
        finally:
            stream.close()
        # a half-size calibration: frames are resized to it; another aspect ratio is named as the error
        small = PinholeCamera(320, 240, 190.0, 190.0, 160.0, 120.0, cam.R_CB, cam.t_BC)
        s2 = StreamCamera(sv.stream, small)
        square = PinholeCamera(480, 480, 380.0, 380.0, 240.0, 240.0, cam.R_CB, cam.t_BC)
        s3 = StreamCamera(sv.stream, square)
        try:
            assert until(s2.latest, 60, "a resized frame").image.shape == (240, 320, 3)
            until(lambda: "another aspect" in s3.status()["error"], 60, "the aspect error")
            assert s3.latest() is None
        finally:
            s2.close()
            s3.close()


def test_a_dead_source_is_reported_not_raised(settings):
    from fake_vlm import free_port

    stream = StreamCamera(f"http://127.0.0.1:{free_port()}/fpv.mjpg", PinholeCamera.from_config(settings.camera))
    try:
        s = until(lambda: (s := stream.status())["error"] and s, 30, "the open failure")
        assert s["status"] == "dead" and stream.latest() is None and "cannot open" in s["error"]
    finally:
        stream.close()
