"""Language-conditioned flights: the offline selector with 2.5 s latency on the apartment, a mid-flight
change, and whole flights through the openai and gemini clients against local servers."""

import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from conftest import ROOT
from fake_vlm import FakeVlm, gemini_image_and_prompt, openai_image_and_prompt
from vlmppi.config import Settings
from vlmppi.eval.executors import process_pool
from vlmppi.eval.trials import LANGUAGE_INSTRUCTIONS
from vlmppi.modes import MODES
from vlmppi.world import load_scene

INSTRUCTIONS = LANGUAGE_INSTRUCTIONS  # the evaluation's own: five natural instructions per mode


def _fly(job):
    import torch

    torch.set_num_threads(1)
    from vlmppi.runtime.flight import fly_language

    key, i, text = job
    settings = Settings()
    scene = load_scene("apartment", settings.world.scenes_dir)
    f = fly_language(settings, scene, [(0.0, text)], seed=i)
    return key, text, f.summary


@pytest.fixture(scope="module")
def language_flights():
    jobs = [(k, i, t) for k, texts in INSTRUCTIONS.items() for i, t in enumerate(texts)]
    from vlmppi.runtime.flight import world_for

    s = Settings()
    world_for(load_scene("apartment", s.world.scenes_dir), s)
    with process_pool(2) as ex:  # spawned: this process may run GNU OpenMP already (eval/executors.py)
        return list(ex.map(_fly, jobs))


def test_each_instruction_selects_its_mode_collision_free(language_flights):
    assert len(language_flights) == 30
    for key, text, r in language_flights:
        assert r["reached_goal"] and not r["collided"], (text, r["outcome"])
        assert r["final_mode"] == key, (text, r["modes"])
        assert [m["key"] for m in r["modes"][1:]] == [key], (text, r["modes"])  # one switch, to the right mode
        assert r["selector_latency_s_mean"] == pytest.approx(2.5)
        assert r["modes"][1]["t"] == pytest.approx(2.5, abs=0.06)  # applied at t_query + latency


def test_language_flights_keep_the_mode_signatures(language_flights):
    by = {}
    for key, _, r in language_flights:
        by.setdefault(key, []).append(r)
    mean = lambda k, c: float(np.mean([r[c] for r in by[k]]))  # noqa: E731
    assert mean("left_hug", "mean_lateral_offset_m") > 0.3
    assert mean("right_hug", "mean_lateral_offset_m") < -0.3
    assert mean("high_fly", "mean_altitude_m") >= mean("shortest", "mean_altitude_m") + 0.5
    speeds = {k: mean(k, "avg_speed_mps") for k in by}
    times = {k: mean(k, "time_s") for k in by}
    assert max(speeds, key=speeds.get) == "aggressive" and speeds["aggressive"] >= 1.2 * speeds["safe_center"]
    assert min(times, key=times.get) == "aggressive"
    p5 = {k: mean(k, "p5_clearance_m") for k in by}
    assert max(p5, key=p5.get) == "safe_center"


def vlmppi(*args, env=None):
    e = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), **(env or {}))
    return subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", *args], capture_output=True, text=True, env=e, cwd=ROOT, timeout=600
    )


def test_mid_flight_change_switches_within_latency():
    out = vlmppi("fly", "--prompt", "fly efficiently", "--at", "4.0", "hug the right wall", "--json")
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["reached_goal"] and not r["collided"]
    switch = [m for m in r["modes"] if m["key"] == "right_hug"]
    assert switch and 4.0 < switch[0]["t"] <= 4.0 + 2.5 + 0.5
    assert r["modes"][1]["key"] == "shortest"
    assert r["selector_latency_s_mean"] == pytest.approx(2.5)


def colour_present(img: np.ndarray, hex_colour: str, tol: int = 40, min_px: int = 30) -> bool:
    c = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)])
    return int((np.abs(img.astype(int) - c).max(axis=-1) < tol).sum()) >= min_px


@pytest.mark.parametrize("selector,extract", [("openai", openai_image_and_prompt), ("gemini", gemini_image_and_prompt)])
def test_a_whole_flight_through_a_vlm_client(selector, extract):
    with FakeVlm(answer_index=2) as fake:
        env = {
            "VLMPPI_GROUNDING__OPENAI__BASE_URL": fake.url + "/v1",
            "OPENAI_API_KEY": "sk-local",
            "VLMPPI_GROUNDING__GEMINI__BASE_URL": fake.url,
            "GEMINI_API_KEY": "AIza-local",
        }
        out = vlmppi("fly", "--selector", selector, "--prompt", "keep to the left", "--json", env=env)
        assert out.returncode == 0, out.stderr
        r = json.loads(out.stdout.strip().splitlines()[-1])
        assert r["reached_goal"] and not r["collided"] and r["final_mode"] == "left_hug"
        assert r["mean_lateral_offset_m"] > 0.3
        assert r["selector_latency_s_mean"] < 1.0  # measured, not synthetic
        assert len(fake.requests) == r["decisions"] >= 2  # the first query and at least one requery
        jpeg, prompt = extract(fake.requests[0])
        img = np.asarray(Image.open(io.BytesIO(jpeg)).convert("RGB"))
        assert img.shape == (480, 640, 3)
        drawn = [m.key for m in MODES if colour_present(img, m.colour)]
        assert len(drawn) >= 4, drawn  # the candidates are drawn in their mode colours
        assert all(m.name in prompt and m.colour_name in prompt for m in MODES)
        assert '"keep to the left"' in prompt


def test_a_failing_server_keeps_the_mode_then_holds_then_recovers():
    """Answers left_hug, then fails: the flight keeps left_hug; after max_consecutive_failures it holds
    position with the reason recorded; when answers come back it resumes and reaches the goal."""
    from vlmppi.grounding.camera import PinholeCamera
    from vlmppi.grounding.scheduler import GroundingScheduler
    from vlmppi.grounding.selectors.openai_compat import OpenAISelector
    from vlmppi.planning.ensemble import MppiEnsemble, heading_to_goal
    from vlmppi.runtime.flight import world_for
    from vlmppi.runtime.mission import MissionLoop
    from vlmppi.sim.vehicle import MujocoVehicle

    s = Settings()
    s.grounding.requery_s = 0.5
    s.grounding.max_consecutive_failures = 3
    scene = load_scene("apartment", s.world.scenes_dir)
    esdf = world_for(scene, s)
    with FakeVlm(answer_index=2) as fake:
        s.grounding.openai.base_url = fake.url + "/v1"
        s.grounding.openai.api_key = "sk-local"
        sel = OpenAISelector(s.grounding.openai, timeout_s=2.0)
        g = GroundingScheduler(s.grounding, sel, PinholeCamera.from_config(s.camera))
        r = s.vehicle.radius_m
        loop = MissionLoop(
            settings=s,
            scene=scene,
            esdf=esdf,
            vehicle=MujocoVehicle(scene, s, yaw=heading_to_goal(scene.mission)),
            planner=MppiEnsemble(s.planning, s.modes, esdf, scene.mission, r),
            grounding=g,
            query_planner=MppiEnsemble(s.planning, s.modes, esdf, scene.mission, r, seed=9),
            instructions=[(0.0, "keep left")],
        )
        while loop.vehicle.state().t < 2.0:
            loop.tick()
        assert loop.mode == 2 and loop.flight_state == "flying"
        fake.behaviour = "500"
        states = []
        while loop.vehicle.state().t < 5.0:
            loop.tick()
            states.append(loop.flight_state)
        assert loop.mode == 2  # failures keep the current mode
        assert loop.flight_state == "holding" and "failures in a row" in loop.hold_reason
        assert [d.outcome for d in g.decisions[-3:]] == ["http"] * 3
        p_hold = loop.vehicle.state().p
        while loop.vehicle.state().t < 6.0:
            loop.tick()
        assert np.linalg.norm(loop.vehicle.state().v) < 0.3  # holding position
        assert np.linalg.norm(loop.vehicle.state().p - p_hold) < 0.5
        fake.behaviour = "answer"
        n = len(g.decisions)
        res = loop.run()
        assert res.outcome == "goal"
        # answered again once the server is back; a query still in flight at the goal is cancelled (the
        # selector idles after the mission)
        after = [d["outcome"] for d in res.decisions[n:]]
        assert "ok" in after and all(o == "ok" for o in after[:-1]) and after[-1] in ("ok", "cancelled"), after


def test_ground_cli(tmp_path):
    out = vlmppi(
        "ground",
        "--scene",
        "apartment",
        "--prompt",
        "stay on the right",
        "--overlay",
        str(tmp_path / "ov.png"),
        "--json",
    )
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout.strip().splitlines()[-1])
    assert r["index"] == 3 and r["key"] == "right_hug" and r["reason"] and r["latency_s"] >= 0
    img = np.asarray(Image.open(tmp_path / "ov.png").convert("RGB"))
    assert img.shape == (480, 640, 3) and colour_present(img, MODES[3].colour)
    out = vlmppi(
        "ground", "--prompt", "go over the boxes", "--prompt", "hurry up", "--prompt", "sing me a song", "--json"
    )
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert [x["key"] for x in res] == ["high_fly", "aggressive", None]
    assert res[2]["outcome"] == "no_match" and "fits no mode" in res[2]["reason"]


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--prompt", " "], "empty"),
        (["--prompt", "x" * 501], "limit is 500"),
        (["--prompt", "hi", "--selector", "gemini"], "GEMINI_API_KEY"),
    ],
)
def test_ground_bad_input(args, needle):
    out = vlmppi("ground", *args, env={"GEMINI_API_KEY": ""})
    assert out.returncode == 2 and needle in out.stderr and len(out.stderr.strip().splitlines()) == 1
