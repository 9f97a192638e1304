"""Seeded generated rooms: MJCF of static geoms plus a mission, for testing the modes on rooms nobody tuned on.

A room is a box of walls, floor and ceiling with 4-10 obstacles drawn from a catalogue of what makes a
room hard: obstacles centred on the start-goal axis (every geom type, meshes too), shelves along the
walls, tables (a top that overhangs its legs), a board sticking out of a wall at head height, two
obstacles leaving a narrow gap, a partition with one doorway, a partition with one opening (a window),
and loose clutter. One room in four is turned by 90 degrees (its mission runs along +y).
``route_exists`` in the mission is a grid search on the ESDF (fast marching over the cells where the
drone fits with the planner's loosest margin).

Everything is a function of the seed: ``generate_room(seed)`` always gives the same room.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

GEOM_TYPES = ("box", "cylinder", "capsule", "sphere", "ellipsoid", "mesh")


@dataclass
class Room:
    seed: int
    xml: str
    start: list[float]
    goal: list[float]
    features: list[str] = field(default_factory=list)
    axis_obstacle: bool = False  # an obstacle centred on the start-goal axis
    notes: str = ""


class _Builder:
    """Geoms in the room's own frame (x from start to goal, y left), written into one rotated body."""

    def __init__(self, rng: np.random.Generator):
        self.rng = rng
        self.geoms: list[str] = []
        self.meshes: list[str] = []
        self.n = 0

    def _name(self, what: str) -> str:
        self.n += 1
        return f"{what}_{self.n}"

    def box(self, what, pos, half, yaw=0.0, rgba="0.7 0.6 0.5 1"):
        self.geoms.append(
            f'<geom name="{self._name(what)}" type="box" size="{_f(half)}" pos="{_f(pos)}" '
            f'euler="0 0 {math.degrees(yaw):.2f}" rgba="{rgba}"/>'
        )

    def prim(self, what, kind, pos, r, half_h, yaw=0.0, rgba="0.5 0.6 0.7 1"):
        """An upright primitive of radius r and half height half_h standing at pos (its centre)."""
        name = self._name(what)
        if kind == "box":
            self.box(what, pos, (r, r * self.rng.uniform(0.6, 1.0), half_h), yaw, rgba)
        elif kind == "cylinder":
            self.geoms.append(
                f'<geom name="{name}" type="cylinder" size="{r:.3f} {half_h:.3f}" pos="{_f(pos)}" rgba="{rgba}"/>'
            )
        elif kind == "capsule":
            hh = max(0.02, half_h - r)
            self.geoms.append(
                f'<geom name="{name}" type="capsule" size="{r:.3f} {hh:.3f}" pos="{_f(pos)}" rgba="{rgba}"/>'
            )
        elif kind == "sphere":
            rr = max(r, half_h) if half_h < 0.6 else r
            self.geoms.append(f'<geom name="{name}" type="sphere" size="{rr:.3f}" pos="{_f(pos)}" rgba="{rgba}"/>')
        elif kind == "ellipsoid":
            self.geoms.append(
                f'<geom name="{name}" type="ellipsoid" size="{r:.3f} {r * self.rng.uniform(0.6, 1.0):.3f} '
                f'{half_h:.3f}" pos="{_f(pos)}" euler="0 0 {math.degrees(yaw):.2f}" rgba="{rgba}"/>'
            )
        elif kind == "mesh":
            self.mesh(what, pos, r, half_h, rgba)
        else:
            raise ValueError(kind)

    def mesh(self, what, pos, r, half_h, rgba="0.55 0.5 0.45 1"):
        """A random convex rock: points on a squashed sphere (MuJoCo takes their convex hull)."""
        name = self._name(what)
        k = int(self.rng.integers(8, 15))
        a = self.rng.uniform(0, 2 * np.pi, k)
        b = self.rng.uniform(-1, 1, k)
        pts = np.stack([np.sqrt(1 - b * b) * np.cos(a) * r, np.sqrt(1 - b * b) * np.sin(a) * r, b * half_h], axis=1)
        pts = np.vstack([pts, [[0, 0, half_h], [0, 0, -half_h], [r, 0, 0], [-r, 0, 0], [0, r, 0], [0, -r, 0]]])
        pts *= self.rng.uniform(0.85, 1.0, (len(pts), 1))
        self.meshes.append(f'<mesh name="{name}_mesh" vertex="{" ".join(f"{v:.3f}" for v in pts.ravel())}"/>')
        self.geoms.append(f'<geom name="{name}" type="mesh" mesh="{name}_mesh" pos="{_f(pos)}" rgba="{rgba}"/>')


def _f(v) -> str:
    return " ".join(f"{float(x):.3f}" for x in v)


def generate_room(seed: int) -> Room:
    rng = np.random.default_rng(seed)
    b = _Builder(rng)
    length = float(rng.uniform(6.5, 9.5))  # start -> goal
    width = float(rng.uniform(3.8, 5.6))
    height = float(rng.uniform(2.6, 3.2))
    x0, x1 = -1.0, length + 1.0  # the room's inside
    hw = width / 2
    z_s, z_g = float(rng.uniform(0.8, 1.3)), float(rng.uniform(0.8, 1.4))
    y_g = float(rng.uniform(-0.4, 0.4))
    start, goal = np.array([0.0, 0.0, z_s]), np.array([length, y_g, z_g])
    wall = "0.86 0.84 0.80 1"
    t = 0.05
    b.box("ceiling", ((x0 + x1) / 2, 0, height + t), ((x1 - x0) / 2 + t, hw + t, t), rgba="0.9 0.9 0.9 0.15")
    b.box("wall_back", (x0 - t, 0, height / 2), (t, hw + t, height / 2), rgba=wall)
    b.box("wall_front", (x1 + t, 0, height / 2), (t, hw + t, height / 2), rgba=wall)
    b.box("wall_left", ((x0 + x1) / 2, hw + t, height / 2), ((x1 - x0) / 2 + t, t, height / 2), rgba=wall)
    b.box("wall_right", ((x0 + x1) / 2, -hw - t, height / 2), ((x1 - x0) / 2 + t, t, height / 2), rgba=wall)

    features: list[str] = []
    axis_y = lambda x: y_g * x / length  # noqa: E731  the axis' y at x
    taken: list[tuple[float, float, float]] = [(0.0, 0.0, 0.9), (length, y_g, 0.9)]  # (x, y, r): keep clear

    def free_spot(r, x_lo=1.0, x_hi=None, y=None, tries=40):
        x_hi = length - 1.0 if x_hi is None else x_hi
        for _ in range(tries):
            x = float(rng.uniform(x_lo, x_hi))
            yy = float(rng.uniform(-hw + r + 0.05, hw - r - 0.05)) if y is None else y(x)
            if all(math.hypot(x - a, yy - c) > r + q for a, c, q in taken):
                taken.append((x, yy, r))
                return x, yy
        return None

    n_obstacles = int(rng.integers(4, 11))
    partition = rng.uniform() < 0.4
    kinds = []
    if rng.uniform() < 0.5:
        kinds.append("axis")
    if partition:
        kinds.append("doorway" if rng.uniform() < 0.55 else "window")
    pool = ["shelf", "table", "overhang", "gap", "clutter", "clutter", "axis", "mesh"]
    while len(kinds) < n_obstacles:
        kinds.append(pool[int(rng.integers(len(pool)))])
    n_partitions = 0
    for kind in kinds:
        if kind == "axis":
            r = float(rng.uniform(0.25, 0.7))
            tall = rng.uniform()
            half_h = height / 2 if tall < 0.4 else float(rng.uniform(0.8, 1.1)) if tall < 0.8 else 0.35
            spot = free_spot(r, 1.8, length - 1.8, y=axis_y)
            if spot is None:
                continue
            geom = GEOM_TYPES[int(rng.integers(len(GEOM_TYPES)))]
            b.prim("axis_" + geom, geom, (spot[0], spot[1], half_h), r, half_h, float(rng.uniform(0, np.pi)))
            features.append(f"axis {geom}")
        elif kind == "shelf":
            depth, half_len, half_h = (
                float(rng.uniform(0.15, 0.25)),
                float(rng.uniform(0.5, 1.2)),
                float(rng.uniform(0.8, 1.1)),
            )
            side = 1 if rng.uniform() < 0.5 else -1
            x = float(rng.uniform(0.5, length - 0.5))
            b.box("shelf", (x, side * (hw - depth), half_h), (half_len, depth, half_h), rgba="0.55 0.36 0.2 1")
            features.append("shelf")
        elif kind == "table":
            half = (float(rng.uniform(0.4, 0.7)), float(rng.uniform(0.3, 0.5)))
            spot = free_spot(max(half), 1.5, length - 1.5, y=axis_y if rng.uniform() < 0.4 else None)
            if spot is None:
                continue
            top = float(rng.uniform(0.68, 0.8))
            yaw = float(rng.uniform(0, np.pi))
            b.box("table_top", (spot[0], spot[1], top), (half[0], half[1], 0.02), yaw, "0.55 0.36 0.2 1")
            c, s = math.cos(yaw), math.sin(yaw)
            inset = 0.75  # legs well inside the top: the top overhangs them
            for sx in (-1, 1):
                for sy in (-1, 1):
                    lx, ly = sx * half[0] * inset, sy * half[1] * inset
                    b.prim(
                        "table_leg",
                        "cylinder",
                        (spot[0] + c * lx - s * ly, spot[1] + s * lx + c * ly, top / 2),
                        0.03,
                        top / 2,
                    )
            features.append("table")
        elif kind == "overhang":
            z = float(rng.uniform(1.4, 2.0))
            reach = float(rng.uniform(0.6, 1.2))
            side = 1 if rng.uniform() < 0.5 else -1
            x = float(rng.uniform(1.0, length - 1.0))
            b.box(
                "overhang",
                (x, side * (hw - reach / 2), z),
                (float(rng.uniform(0.4, 0.9)), reach / 2, 0.03),
                rgba="0.6 0.45 0.3 1",
            )
            features.append("overhang")
        elif kind == "gap":
            g = float(rng.uniform(0.62, 0.95))  # the gap's width
            x = float(rng.uniform(2.0, length - 2.0))
            yc = axis_y(x) + float(rng.uniform(-0.8, 0.8))
            if any(abs(x - a) < q + 0.6 for a, _, q in taken):
                continue
            taken.append((x, yc, 0.5))
            half_h = height / 2 if rng.uniform() < 0.5 else float(rng.uniform(0.7, 1.0))
            for side in (1, -1):
                edge = yc + side * g / 2
                far = side * hw
                half_w = abs(far - edge) / 2
                if half_w < 0.05:
                    continue
                half_w = min(half_w, 0.6)
                b.box("gap", (x, edge + side * half_w, half_h), (0.15, half_w, half_h), rgba="0.6 0.5 0.6 1")
            features.append(f"gap {g:.2f} m")
        elif kind in ("doorway", "window") and n_partitions == 0:
            n_partitions += 1
            x = float(rng.uniform(2.5, length - 2.5))
            if any(abs(x - a) < q + 0.3 for a, _, q in taken[2:]):
                x = float(np.clip(length / 2, 2.5, length - 2.5))
            taken.append((x, 0.0, 0.3))
            w = float(rng.uniform(0.8, 1.2))
            yc = float(rng.uniform(-hw + w / 2 + 0.2, hw - w / 2 - 0.2))
            lo, hi = (
                (0.0, float(rng.uniform(1.9, 2.2)))
                if kind == "doorway"
                else (
                    float(rng.uniform(0.5, 0.8)),
                    0.0,
                )
            )
            if kind == "window":
                hi = lo + float(rng.uniform(0.8, 1.1))
            th = float(rng.uniform(0.05, 0.1))
            left_w, right_w = hw - (yc + w / 2), (yc - w / 2) + hw
            b.box("partition", (x, yc + w / 2 + left_w / 2, height / 2), (th, left_w / 2, height / 2), rgba=wall)
            b.box("partition", (x, yc - w / 2 - right_w / 2, height / 2), (th, right_w / 2, height / 2), rgba=wall)
            b.box("partition", (x, yc, (hi + height) / 2), (th, w / 2, (height - hi) / 2), rgba=wall)
            if lo > 0:
                b.box("partition", (x, yc, lo / 2), (th, w / 2, lo / 2), rgba=wall)
            features.append(f"{kind} {w:.2f} m at y {yc:+.2f}")
        elif kind in ("clutter", "mesh"):
            r = float(rng.uniform(0.15, 0.45))
            spot = free_spot(r)
            if spot is None:
                continue
            geom = "mesh" if kind == "mesh" else GEOM_TYPES[int(rng.integers(len(GEOM_TYPES)))]
            half_h = float(rng.uniform(0.2, 1.2))
            b.prim(geom, geom, (spot[0], spot[1], half_h), r, half_h, float(rng.uniform(0, np.pi)))
            features.append(geom)
    turn = rng.uniform() < 0.25
    yaw = math.pi / 2 if turn else 0.0
    R = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    s_w, g_w = (R @ start).round(3), (R @ goal).round(3)
    body = "\n      ".join(b.geoms)
    meshes = "\n    ".join(b.meshes)
    xml = f"""<!-- vlmppi generated room, seed {seed}: {len(features)} obstacles ({", ".join(features)}).
     Static geoms only; vlmppi attaches the drone itself. Mission in mission.yaml. -->
<mujoco model="room_{seed}">
  <visual>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <global offwidth="640" offheight="480"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="256" height="256" rgb1="0.55 0.45 0.35" rgb2="0.5 0.4 0.3"/>
    <material name="floor" texture="grid" texrepeat="8 4"/>
    {meshes}
  </asset>
  <worldbody>
    <light name="light" pos="{_f(R @ [length / 2, 0, height - 0.1])}" dir="0 0 -1" diffuse="0.6 0.6 0.6"/>
    <geom name="floor" type="plane" size="{length + 3:.2f} {length + 3:.2f} 0.1" material="floor"/>
    <body name="room" euler="0 0 {math.degrees(yaw):.1f}">
      {body}
    </body>
  </worldbody>
</mujoco>
"""
    notes = (
        f"generated (seed {seed}): {length:.1f} m mission in a {x1 - x0:.1f} x {width:.1f} x {height:.1f} m room"
        f"{', turned 90 deg (mission along +y)' if turn else ''}; " + ", ".join(features)
    )
    return Room(
        seed=seed,
        xml=xml,
        start=[float(v) for v in s_w],
        goal=[float(v) for v in g_w],
        features=features,
        axis_obstacle=any(f.startswith("axis") for f in features),
        notes=notes,
    )


def route_check(scene, esdf, radius_m: float, margin_m: float) -> tuple[bool, float | None]:
    """Whether a collision-free route exists (grid search on the ESDF: fast marching over the cells with
    at least radius + margin of room) and the geodesic length when it does."""
    import skfmm

    axes = [esdf.origin[i] + esdf.voxel * np.arange(esdf.grid.shape[i]) for i in range(3)]
    g, s = scene.mission.goal, scene.mission.start
    dist = np.sqrt(
        (axes[0][:, None, None] - g[0]) ** 2
        + (axes[1][None, :, None] - g[1]) ** 2
        + (axes[2][None, None, :] - g[2]) ** 2
    )
    r0 = 1.5 * esdf.voxel
    free = (esdf.grid >= radius_m + margin_m) | (dist <= r0)
    try:
        T = skfmm.distance(np.ma.MaskedArray(dist - r0, mask=~free), dx=esdf.voxel)
    except ValueError:
        return False, None
    idx = np.round((s - esdf.origin) / esdf.voxel).astype(int)
    lo, hi = np.maximum(idx - 1, 0), np.minimum(idx + 2, np.array(esdf.grid.shape))
    block = np.ma.MaskedArray(T)[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]]
    if block.count() == 0:
        return False, None
    return True, float(block.min()) + r0


def write_rooms(count: int, seed: int, out: Path, settings) -> list[dict]:
    """Write rooms seed .. seed+count-1 into out/room_<seed>/ (scene.xml, mission.yaml); returns their missions."""
    from ..world.esdf import load_or_build_esdf
    from ..world.scene import load_scene

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    margin = settings.modes.aggressive.eps_loose_m
    for s in range(seed, seed + count):
        room = generate_room(s)
        folder = out / f"room_{s:05d}"
        folder.mkdir(exist_ok=True)
        (folder / "scene.xml").write_text(room.xml)
        mission = {"start": room.start, "goal": room.goal, "seed": s, "notes": room.notes}
        (folder / "mission.yaml").write_text(yaml.safe_dump(mission, sort_keys=False))
        scene = load_scene(
            str(folder / "scene.xml"), settings.world.scenes_dir, start=_csv(room.start), goal=_csv(room.goal)
        )
        w = settings.world
        esdf = load_or_build_esdf(scene, w.voxel_m, w.padding_m, w.cache_dir)
        ok, length = route_check(scene, esdf, settings.vehicle.radius_m, margin)
        mission.update(
            route_exists=ok,
            route_length_m=None if length is None else round(length, 3),
            axis_obstacle=room.axis_obstacle,
            features=room.features,
        )
        (folder / "mission.yaml").write_text(
            "# generated by `vlmppi scenes generate`; route_exists: a grid search on the ESDF with the drone's\n"
            f"# radius plus the loosest planner margin ({margin:.2f} m)\n" + yaml.safe_dump(mission, sort_keys=False)
        )
        rows.append({"room": folder.name, **mission})
    return rows


def _csv(p) -> str:
    return ",".join(f"{v:.3f}" for v in p)
