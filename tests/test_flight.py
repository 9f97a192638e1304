"""Whole flights: the six modes' signatures on both bundled scenes, a user's MJCF, the CLI."""

import csv
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from vlmppi.eval.modes_table import modes_table
from vlmppi.world import load_scene


def vlmppi(*args, check=False):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"))
    out = subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", *args], capture_output=True, text=True, env=env, cwd=ROOT, timeout=600
    )
    if check:
        assert out.returncode == 0, out.stderr
    return out


@pytest.mark.parametrize("scene_name", ["apartment", "office"])
def test_six_modes_keep_their_signatures(settings, scene_name):
    """6 modes x 5 seeds, MPPI alone: every flight reaches the goal with no contact, and the table
    shows each mode's behaviour (the flight-core issue's list)."""
    scene = load_scene(scene_name, settings.world.scenes_dir)
    table = modes_table(settings, scene, trials=5, workers=2)
    bad = {
        k: (r["reached"], r["collisions"])
        for k, r in table["modes"].items()
        if r["reached"] != r["trials"] or r["collisions"]
    }
    assert not bad, f"flights that failed: {bad}"
    failed = [name for name, ok in table["checks"].items() if not ok]
    assert not failed, f"signatures not met: {failed}\n{json.dumps(table['modes'], indent=1)}"
    assert len(table["checks"]) == 12


def test_fly_json_and_track_csv(tmp_path):
    out = vlmppi(
        "fly",
        "--scene",
        "apartment",
        "--mode",
        "left_hug",
        "--seed",
        "0",
        "--json",
        "--out",
        str(tmp_path / "track.csv"),
        check=True,
    )
    res = json.loads(out.stdout.strip().splitlines()[-1])
    for key in (
        "reached_goal",
        "collided",
        "time_s",
        "path_length_m",
        "avg_speed_mps",
        "mean_lateral_offset_m",
        "mean_altitude_m",
        "min_clearance_m",
        "p5_clearance_m",
        "planner_ms_median",
    ):
        assert key in res
    assert res["reached_goal"] and not res["collided"] and res["mean_lateral_offset_m"] > 0.3
    rows = list(csv.DictReader((tmp_path / "track.csv").open()))
    assert list(rows[0]) == ["t", "x", "y", "z", "vx", "vy", "vz", "yaw", "mode"]
    assert {r["mode"] for r in rows} == {"left_hug"}
    assert float(rows[-1]["t"]) == pytest.approx(res["time_s"], abs=0.05)
    # the mode by index is the same flight
    again = json.loads(vlmppi("fly", "--mode", "2", "--json", check=True).stdout.strip().splitlines()[-1])
    assert again["path_length_m"] == res["path_length_m"]


def test_a_users_mjcf_flies(tmp_path):
    """Any MJCF of static geoms (primitives and a mesh, in bodies or the worldbody) flies by path."""
    wedge = "0 0 0  0.6 0 0  0 0.8 0  0.6 0.8 0  0 0 1.4  0.6 0 1.4"
    (tmp_path / "hall.xml").write_text(f"""
<mujoco model="hall">
  <asset><mesh name="wedge" vertex="{wedge}"/></asset>
  <worldbody>
    <geom type="plane" size="8 4 0.1"/>
    <geom type="box" size="6 0.05 1.5" pos="3 2.5 1.5"/>
    <geom type="box" size="6 0.05 1.5" pos="3 -2.5 1.5"/>
    <geom type="cylinder" size="0.35 1.2" pos="2 0.1 1.2"/>
    <body name="crate" pos="4 -0.6 0"><geom type="mesh" mesh="wedge"/></body>
    <geom type="capsule" size="0.1 0.5" pos="5.2 0.6 0.6"/>
  </worldbody>
</mujoco>""")
    for mode in ("shortest", "right_hug"):
        out = vlmppi(
            "fly",
            "--scene",
            str(tmp_path / "hall.xml"),
            "--start",
            "0,0,1",
            "--goal",
            "6.5,0,1",
            "--mode",
            mode,
            "--json",
            check=True,
        )
        res = json.loads(out.stdout.strip().splitlines()[-1])
        assert res["reached_goal"] and not res["collided"], res
        assert res["min_clearance_m"] > 0
    assert res["mean_lateral_offset_m"] < -0.3


MALFORMED = "<mujoco><worldbody><geom type='box' size='1 1'"


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--scene", "nowhere"], "unknown scene"),
        (["--scene", "{bad}", "--start", "0,0,1", "--goal", "1,0,1"], "malformed MJCF"),
        (["--scene", "{nomission}"], "no mission"),
        (["--start", "2.8,-0.4,0.5"], "inside an obstacle"),
        (["--goal", "50,0,1"], "outside the map"),
        (["--start", "1,2"], "three finite numbers"),
        (["--mode", "9"], "out of range"),
        (["--mode", "sideways"], "unknown mode"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, args, needle):
    (tmp_path / "bad.xml").write_text(MALFORMED)
    (tmp_path / "nomission.xml").write_text('<mujoco><worldbody><geom type="box" size="1 1 1"/></worldbody></mujoco>')
    args = [a.format(bad=tmp_path / "bad.xml", nomission=tmp_path / "nomission.xml") for a in args]
    out = vlmppi("fly", *args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in out.stderr


def test_bench_reports_the_three_figures():
    out = vlmppi("bench", "--json", "--iterations", "5", "--no-flight", check=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["paper_size"]["median_ms"] > 0 and res["paper_size"]["state_steps_per_s"] > 0
    assert res["large"]["state_steps_per_s"] > 0
    assert res["separate_over_batched"] > 0
