"""`vlmppi eval` on a tiny suite (one trial per mode, a short user scene): every file is written, the
tables have their columns, and their numbers are recomputed here from the raw tracks."""

import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from conftest import ROOT

SCENE = """<mujoco><worldbody>
  <geom type="plane" size="6 3 0.1"/>
  <geom type="box" size="4 0.05 1.3" pos="2.5 2.0 1.3"/>
  <geom type="box" size="4 0.05 1.3" pos="2.5 -2.0 1.3"/>
  <geom type="box" size="4 2.0 0.05" pos="2.5 0 2.65"/>
  <geom type="box" size="0.25 0.5 0.6" pos="2.0 -0.3 0.6"/>
</worldbody></mujoco>"""


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    d = tmp_path_factory.mktemp("eval")
    (d / "short.xml").write_text(SCENE)
    out = d / "results"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"))
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "vlmppi.cli",
            "eval",
            "--suite",
            "all",
            "--trials",
            "1",
            "--workers",
            "2",
            "--scene",
            str(d / "short.xml"),
            "--start",
            "0,0,1",
            "--goal",
            "4.5,0,1",
            "--out",
            str(out),
            "--json",
            "--mode-plugin",
            str(ROOT / "examples" / "custom_mode.py"),  # a plug-in mode is evaluated like the paper's
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=ROOT,
        timeout=900,
    )
    assert r.returncode == 0, r.stderr
    return out, json.loads(r.stdout.strip().splitlines()[-1])


def rows(path):
    with path.open() as f:
        return list(csv.DictReader(f))


def test_every_file_is_written(results):
    out, summary = results
    assert summary["modes"]["flights"] == 7 and summary["language"]["flights"] == 7
    assert summary["modes"]["reached"] == 7 and summary["language"]["reached"] == 7
    assert summary["modes"]["collisions"] == summary["language"]["collisions"] == 0
    for name in (
        "report.md",
        "results.json",
        "table_modes.md",
        "table_modes.csv",
        "table_language.md",
        "table_language.csv",
        "topdown_modes.png",
        "topdown_language.png",
        "view3d_modes.png",
        "view3d_language.png",
        "fig5_language.png",
    ):
        assert (out / name).is_file(), name
    for png in out.glob("*.png"):
        w, h = Image.open(png).size
        assert w > 600 and h > 300
    assert len(list((out / "tracks").glob("*.csv"))) == 14
    report = (out / "report.md").read_text()
    assert "paper" in report and "![Fig. 5](fig5_language.png)" in report


def test_table_columns(results):
    out, _ = results
    m = rows(out / "table_modes.csv")
    assert list(m[0]) == [
        "mode",
        "trials",
        "reached",
        "path_length_m",
        "path_length_m_std",
        "avg_speed_mps",
        "avg_speed_mps_std",
        "mean_lateral_offset_m",
        "mean_lateral_offset_m_std",
        "rmse_m",
    ]
    lang = rows(out / "table_language.csv")
    for c in (
        "selected_intended",
        "collision_free",
        "active_time_s",
        "path_length_m",
        "latency_s",
        "p5_clearance_m",
        "mean_lateral_offset_m",
        "rmse_m",
    ):
        assert c in lang[0]
    assert (
        [r["mode"] for r in m]
        == [r["mode"] for r in lang]
        == ["shortest", "safe_center", "left_hug", "right_hug", "high_fly", "aggressive", "low_fly"]
    )
    md = (out / "table_language.md").read_text()
    assert "paper: time" in md and "| Aggressive |" in md
    low = [line for line in md.splitlines() if line.startswith("| Low Fly |")]
    assert len(low) == 1 and low[0].endswith("| — | — | — | — | — |")  # the paper has no numbers for it
    assert float([r for r in lang if r["mode"] == "low_fly"][0]["selected_intended"]) == 1.0


def test_numbers_are_recomputed_from_the_raw_tracks(results):
    out, _ = results
    from vlmppi.config import Settings
    from vlmppi.runtime.flight import world_for
    from vlmppi.world import load_scene

    s = Settings()
    scene = load_scene(str(out.parent / "short.xml"), s.world.scenes_dir, start="0,0,1", goal="4.5,0,1")
    esdf = world_for(scene, s)
    for suite in ("modes", "language"):
        for r in rows(out / f"table_{suite}.csv"):
            tr = rows(out / "tracks" / f"{suite}_{r['mode']}_0.csv")
            t = np.array([float(x["t"]) for x in tr])
            p = np.array([[float(x[k]) for k in "xyz"] for x in tr])
            v = np.array([[float(x[k]) for k in ("vx", "vy", "vz")] for x in tr])
            length = float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
            assert float(r["path_length_m"]) == pytest.approx(length, abs=2e-3)
            lat = float(((p - scene.mission.start) @ scene.mission.n_lat).mean())
            assert float(r["mean_lateral_offset_m"]) == pytest.approx(lat, abs=2e-3)
            moving = np.nonzero(np.linalg.norm(v, axis=1) > 0.1)[0]
            active = t[moving[-1]] - t[moving[0]]
            if suite == "language":
                assert float(r["active_time_s"]) == pytest.approx(active, abs=2e-3)
                clr = esdf.query_np(p) - s.vehicle.radius_m
                assert float(r["p5_clearance_m"]) == pytest.approx(float(np.percentile(clr, 5)), abs=2e-3)
                assert float(r["latency_s"]) == pytest.approx(2.5)
            else:
                assert float(r["avg_speed_mps"]) == pytest.approx(length / active, abs=2e-3)
            assert float(r["rmse_m"]) == 0.0  # one trial: no spread


def test_bad_eval_input():
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"))
    r = subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", "eval", "--trials", "0"], capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert r.returncode == 2 and "at least 1" in r.stderr
