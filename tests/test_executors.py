"""Evaluation flights on Ray and resumable campaigns: a small suite on a local Ray gives the same
tables as one local worker; a campaign killed mid-way and run again flies only the missing flights."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT
from test_eval import SCENE  # the same short corridor as the eval suite's tests


@pytest.fixture(scope="module")
def short_scene(tmp_path_factory, settings):
    from vlmppi.world.scene import load_scene

    path = tmp_path_factory.mktemp("scene") / "short.xml"
    path.write_text(SCENE)
    return load_scene(str(path), settings.world.scenes_dir, start="0,0,1", goal="4.5,0,1")


def test_ray_gives_the_same_tables_as_one_local_worker(tmp_path, short_scene):
    pytest.importorskip("ray")
    from vlmppi.config import Settings
    from vlmppi.eval.suite import run_eval

    settings = Settings()
    settings.record.enabled = False
    modes = ["shortest", "right_hug"]
    local = run_eval(settings, short_scene, "modes", 1, 1, tmp_path / "local", progress=False, modes=modes)
    ray_run = run_eval(
        settings, short_scene, "modes", 1, 1, tmp_path / "ray", progress=False, modes=modes, executor="ray"
    )
    assert local["suites"]["modes"]["flown"] == ray_run["suites"]["modes"]["flown"] == 2
    assert ray_run["suites"]["modes"]["reused"] == 0
    assert ray_run["suites"]["modes"]["reached"] == 2
    for name in ("table_modes.csv", "table_modes.md"):
        assert (tmp_path / "ray" / name).read_text() == (tmp_path / "local" / name).read_text()
    for mode in modes:  # the raw tracks too, sample for sample
        track = f"tracks/modes_{mode}_0.csv"
        assert (tmp_path / "ray" / track).read_text() == (tmp_path / "local" / track).read_text()


def _eval_cmd(scene_path, out):
    return [
        sys.executable, "-m", "vlmppi.cli", "eval", "--suite", "modes", "--trials", "1",
        "--modes", "shortest,aggressive,left_hug", "--workers", "1", "--scene", str(scene_path),
        "--start", "0,0,1", "--goal", "4.5,0,1", "--out", str(out), "--no-record", "--json",
    ]  # fmt: skip


def test_an_interrupted_campaign_flies_only_the_missing_flights(tmp_path):
    scene_path = tmp_path / "short.xml"
    scene_path.write_text(SCENE)
    out = tmp_path / "campaign"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"))
    proc = subprocess.Popen(_eval_cmd(scene_path, out), env=env, cwd=ROOT, stdout=subprocess.DEVNULL)
    flights = out / "flights"
    deadline = time.monotonic() + 600
    while time.monotonic() < deadline and proc.poll() is None and not list(flights.glob("*.pkl")):
        time.sleep(0.05)
    assert proc.poll() is None, "the campaign ended before it could be interrupted"
    proc.send_signal(signal.SIGKILL)  # as a crash or a pulled plug would: no clean-up
    proc.wait()
    finished = len(list(flights.glob("*.pkl")))
    assert 1 <= finished < 3
    r = subprocess.run(_eval_cmd(scene_path, out), env=env, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    modes = json.loads(r.stdout.strip().splitlines()[-1])["modes"]
    assert modes["reused"] == finished and modes["flown"] == 3 - finished
    assert modes["flights"] == 3 and modes["reached"] == 3
    assert len(list(flights.glob("*.pkl"))) == 3
    # a third run flies nothing
    r = subprocess.run(_eval_cmd(scene_path, out), env=env, cwd=ROOT, capture_output=True, text=True, timeout=600)
    modes = json.loads(r.stdout.strip().splitlines()[-1])["modes"]
    assert modes["flown"] == 0 and modes["reused"] == 3


def test_campaign_key_changes_with_what_changes_a_flight(short_scene):
    from vlmppi.config import Settings
    from vlmppi.eval.executors import FlightSpec

    s = Settings()
    base = FlightSpec("modes", short_scene, "shortest", 0, None, s.model_dump_json())
    same = FlightSpec("modes", short_scene, "shortest", 0, None, s.model_copy(update={}).model_dump_json(), True)
    assert base.key() == same.key()  # where it is recorded changes nothing
    other_dir = s.model_copy(deep=True)
    other_dir.record.dir = other_dir.record.dir / "elsewhere"
    assert FlightSpec("modes", short_scene, "shortest", 0, None, other_dir.model_dump_json()).key() == base.key()
    assert FlightSpec("modes", short_scene, "shortest", 1, None, s.model_dump_json()).key() != base.key()
    assert FlightSpec("modes", short_scene, "aggressive", 0, None, s.model_dump_json()).key() != base.key()
    tuned = s.model_copy(deep=True)
    tuned.modes.shortest.w_lat = 3.0
    assert FlightSpec("modes", short_scene, "shortest", 0, None, tuned.model_dump_json()).key() != base.key()
