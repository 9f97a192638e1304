"""The 3D view in viser: the scene's obstacles, the drone, every mode's candidate in its colour (the
flown one thicker), the flown trail, start and goal, and the FPV frustum. It reads the service's
telemetry only; it never touches the loop."""

from __future__ import annotations

import logging
import threading
import time

import numpy as np

from ..grounding.overlay import hex_rgb
from ..world.geometry import drawable, quat_wxyz, yaw_matrix
from ..world.scene import Scene

log = logging.getLogger(__name__)


def add_scene(server, scene: Scene, root: str = "/scene") -> None:
    """Each static geom as the closest viser primitive (boxes, spheres, cylinders; hulls for meshes); a world
    that is a scan (--map, no MJCF) as its points."""
    api = server.scene
    if not scene.geoms and scene.extent is not None and scene.path.is_file():
        from ..world.scan import MapError, load_scan_points

        try:
            pts = load_scan_points(scene.path)
        except MapError as e:
            log.warning("3D view: %s", e)
            return
        pts = pts[:: max(1, len(pts) // 150_000)].astype(np.float32)  # enough to see the room, light to send
        api.add_point_cloud(f"{root}/scan", points=pts, colors=(175, 165, 150), point_size=0.02)
    for i, g in enumerate(scene.geoms):
        d = drawable(g)
        name = f"{root}/{g.name or 'geom'}_{i}"
        rgb = (175, 165, 150)
        pos, wxyz = tuple(map(float, d.pos)), d.wxyz
        if d.kind == "box":
            op = 0.25 if d.is_ceiling else None  # see into the room from above
            api.add_box(name, color=rgb, dimensions=tuple(map(float, d.extents)), position=pos, wxyz=wxyz, opacity=op)
        elif d.kind in ("sphere", "ellipsoid"):
            scale = tuple(map(float, d.extents / 2))
            api.add_icosphere(name, radius=1.0, color=rgb, position=pos, wxyz=wxyz, scale=scale)
        elif d.kind in ("cylinder", "capsule"):
            api.add_cylinder(name, radius=d.radius, height=d.length, color=rgb, position=pos, wxyz=wxyz)
        elif d.kind == "mesh" and d.mesh_vertices is not None:
            v, faces = d.hull_vertices.astype(np.float32), d.hull_faces.astype(np.uint32)
            api.add_mesh_simple(name, vertices=v, faces=faces, color=rgb)
        elif d.kind == "plane":
            w, h, _ = map(float, d.extents)
            api.add_grid(name, width=w, height=h, position=pos, wxyz=wxyz)


class ViserBridge:
    def __init__(self, service, host: str = "127.0.0.1", port: int = 8080, rate_hz: float = 10.0):
        import viser

        self.service = service
        self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.gui.configure_theme(
            control_layout="collapsible",
            control_width="small",
            dark_mode=True,
            show_logo=False,
            show_share_button=False,
        )
        self.rate_hz = rate_hz
        self._scene_name = None
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, name="viser-bridge", daemon=True)

    def start(self) -> None:
        self.thread.start()

    def stop(self) -> None:
        self._stop.set()
        self.thread.join(timeout=3)
        self.server.stop()

    def _static(self) -> None:
        sc = self.service.scene
        api = self.server.scene
        add_scene(self.server, sc)
        api.add_icosphere(
            "/mission/start", radius=0.12, color=(60, 200, 90), position=tuple(map(float, sc.mission.start))
        )
        api.add_icosphere(
            "/mission/goal", radius=0.12, color=(230, 60, 50), position=tuple(map(float, sc.mission.goal))
        )
        self._scene_name = sc.name
        # look at the mission from behind and above the start
        m = sc.mission
        back = m.start - 3.0 * m.n_long + np.array([0.0, 0.0, 4.0]) - 2.0 * m.n_lat
        ic = self.server.initial_camera
        ic.position = tuple(map(float, back))
        ic.look_at = tuple(map(float, 0.5 * (m.start + m.goal)))
        ic.up = (0.0, 0.0, 1.0)
        self.drone = api.add_frame("/drone", axes_length=0.25, axes_radius=0.012)
        api.add_box("/drone/body", color=(220, 60, 30), dimensions=(0.2, 0.2, 0.05))
        cam = self.service.camera
        fov = 2 * np.arctan(0.5 * cam.height / cam.fy)
        # the frustum looks down its +z: the camera's optical frame in the body frame
        self.frustum = api.add_camera_frustum(
            "/drone/fpv",
            fov=float(fov),
            aspect=cam.width / cam.height,
            scale=0.25,
            position=tuple(map(float, cam.t_BC)),
            wxyz=quat_wxyz(cam.R_CB.T),
            color=(40, 40, 40),
        )

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        while not self._stop.is_set():
            try:
                self.update()
            except Exception:
                log.exception("viser update failed")
            time.sleep(period)

    def update(self) -> None:
        snap = self.service.snapshot()
        if snap is None:
            return
        if self._scene_name != snap.scene:
            self.server.scene.reset()
            self._static()
        api = self.server.scene
        p = snap.position
        yaw = snap.yaw
        self.drone.position = tuple(p)
        self.drone.wxyz = quat_wxyz(yaw_matrix(yaw))
        for c in snap.candidates:
            pts = np.asarray(c.points, dtype=np.float32)
            if len(pts) < 2:
                continue
            segs = np.stack([pts[:-1], pts[1:]], axis=1)  # (M-1, 2, 3): one batched line-segment call each
            flown = c.index == snap.mode_index
            colour = hex_rgb(c.colour) if c.feasible and c.enabled else (120, 120, 120)
            api.add_line_segments(f"/candidates/{c.key}", points=segs, colors=colour, thickness=0.05 if flown else 0.02)
        trail = self.service.trail()
        if len(trail) >= 2:
            t = trail[:: max(1, len(trail) // 400)].astype(np.float32)
            api.add_line_segments(
                "/trail", points=np.stack([t[:-1], t[1:]], axis=1), colors=(30, 30, 30), thickness=0.015
            )
