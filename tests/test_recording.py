"""Flight records: a flight read back with the mcap reader, channel by channel against the flight; a file
left by SIGKILL; an unwritable run folder; `vlmppi runs`; the replay service's timeline."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from conftest import ROOT
from fake_vlm import FakeVlm
from vlmppi.config import Settings
from vlmppi.modes import BY_KEY, MODES
from vlmppi.runtime.records import decoder_factories, list_runs, read_record
from vlmppi.world import load_scene

FOXGLOVE = {
    "/scene": "foxglove.SceneUpdate",
    "/candidates": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransform",
    "/fpv/calibration": "foxglove.CameraCalibration",
    "/selector/image": "foxglove.CompressedImage",
    "/log": "foxglove.Log",
}


def cli(*args, env=None, timeout=240):
    e = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), **(env or {}))
    return subprocess.run(
        [sys.executable, "-m", "vlmppi.cli", *args], cwd=ROOT, env=e, capture_output=True, text=True, timeout=timeout
    )


@pytest.fixture(scope="module")
def recorded(tmp_path_factory, apartment_esdf):
    """A language flight with a mid-flight change, the query overlays drawn, recorded to a known file."""
    from vlmppi.runtime.flight import fly_language

    s = Settings()
    scene = load_scene("apartment", s.world.scenes_dir)
    path = tmp_path_factory.mktemp("rec") / "flight.mcap"
    flight = fly_language(
        s,
        scene,
        [(0.0, "keep to the left"), (4.0, "hug the right wall")],
        seed=1,
        esdf=apartment_esdf,
        always_render=True,
        record=path,
    )
    return flight, path


def messages_by_topic(path):
    """Read the file the standard way: the mcap library's reader with decoders for both encodings."""
    out, schemas = {}, {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=decoder_factories())
        summary = reader.get_summary()
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
            schemas[channel.topic] = (schema.name, schema.encoding, channel.message_encoding)
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    return out, schemas, summary, meta


def test_every_channel_and_its_count_against_the_flight(recorded):
    flight, path = recorded
    res = flight.result
    assert res.outcome == "goal"
    msgs, schemas, summary, meta = messages_by_topic(path)
    assert summary is not None and summary.statistics.message_count == sum(len(v) for v in msgs.values())
    for topic, name in FOXGLOVE.items():  # Foxglove's well-known schemas, so it opens with no setup
        assert schemas[topic][:2] == (name, "protobuf"), topic
    for topic in ("/telemetry", "/plan", "/selector/query", "/selector/answer", "/operator/command", "/scene/info"):
        assert schemas[topic][1:] == ("jsonschema", "json"), topic

    n = {k: len(v) for k, v in msgs.items()}
    assert n["/scene/info"] == n["/scene"] == n["/fpv/calibration"] == 1
    assert n["/telemetry"] == len(res.track)  # one per PID tick, and the final state
    assert n["/tf"] == n["/telemetry"] + 1  # the drone's pose each tick, the camera mount once
    assert n["/plan"] == n["/candidates"] == len(res.planner_ms)  # every MPPI step
    assert n["/selector/query"] == n["/selector/answer"] == n["/selector/image"] == len(res.decisions) >= 3
    assert n["/operator/command"] == 2  # the two scripted instructions
    # the content is the flight's, not just the right number of messages
    tel = [m for _, m in msgs["/telemetry"]]
    track_p = np.array([s.p for s in res.track])
    assert np.abs(np.array([m["position"] for m in tel]) - track_p).max() < 1e-3
    assert [m["mode"] for m in tel] == [MODES[s.mode].key for s in res.track]
    assert tel[-1]["flight_state"] == "goal" and {m["mode_source"] for m in tel} >= {"selector"}
    assert min(m["clearance_m"] for m in tel) > 0
    plans = [m for _, m in msgs["/plan"]]
    assert all(np.shape(p["points"]) == (6, 33, 3) and len(p["feasible"]) == 6 for p in plans)
    answers = [m for _, m in msgs["/selector/answer"]]
    assert [a["key"] for a in answers] == [d["key"] for d in res.decisions]
    ok = [a for a in answers if a["outcome"] == "ok"]
    assert ok[0]["key"] == "left_hug" and ok[-1]["key"] == "right_hug"
    assert all(a["latency_s"] == pytest.approx(2.5) for a in ok)
    assert all(a["outcome"] == "cancelled" for a in answers[len(ok) :])  # at most the query in flight at the goal
    queries = [m for _, m in msgs["/selector/query"]]
    assert '"keep to the left"' in queries[0]["prompt"] and '"hug the right wall"' in queries[-1]["prompt"]
    jpeg = msgs["/selector/image"][0][1]
    assert jpeg.format == "jpeg" and bytes(jpeg.data[:2]) == b"\xff\xd8"
    cmds = [m for _, m in msgs["/operator/command"]]
    assert [c["args"]["text"] for c in cmds] == ["keep to the left", "hug the right wall"] and all(
        c["ok"] for c in cmds
    )
    scene = msgs["/scene"][0][1].entities[0]
    assert len(scene.cubes) + len(scene.cylinders) + len(scene.spheres) + len(scene.triangles) == len(
        load_scene("apartment", Settings().world.scenes_dir).geoms
    )
    assert len(msgs["/candidates"][0][1].entities[0].lines) == 6
    # log times are the flight's clock: the last telemetry message sits at the flight's duration
    t0 = int(msgs["/scene/info"][0][1]["t0_ns"])
    assert (msgs["/telemetry"][-1][0] - t0) / 1e9 == pytest.approx(res.track[-1].t, abs=1e-3)
    outcome = {k: json.loads(v) for k, v in meta["vlmppi.outcome"].items()}
    assert outcome["outcome"] == "goal" and set(outcome["modes"]) >= {"left_hug", "right_hug"}
    assert meta["vlmppi.flight"]["scene"] == "apartment"


def test_our_reader_agrees_with_the_mcap_reader(recorded):
    _, path = recorded
    msgs, *_ = messages_by_topic(path)
    rec = read_record(path)
    assert rec.complete and not rec.error
    assert {k: len(v) for k, v in rec.messages.items()} == {k: len(v) for k, v in msgs.items()}


def test_a_flight_killed_with_sigkill_reads_back_to_its_last_second(tmp_path):
    """A flight paced at real time, killed mid-flight: the file has no footer, yet everything flushed
    (at least every second) reads back, in order, with no gap."""
    env = dict(os.environ, PYTHONPATH=str(ROOT / "backend"), VLMPPI_RECORD__DIR=str(tmp_path))
    proc = subprocess.Popen(
        [sys.executable, "-m", "vlmppi.cli", "fly", "--mode", "safe_center", "--time-scale", "1", "--json"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 120
    files = []
    while time.monotonic() < deadline and not files:
        files = list(tmp_path.rglob("flight.mcap"))
        time.sleep(0.05)
    assert files, "no record appeared"
    # read the file while it is written: what it holds must grow at least about every second (the flush)
    seen = []  # (wall time, last telemetry t in the file)
    t_end = time.monotonic() + 5.0
    while time.monotonic() < t_end and proc.poll() is None:
        tel = read_record(files[0], topics={"/telemetry"}).messages.get("/telemetry", [])
        seen.append((time.monotonic(), tel[-1][1]["t"] if tel else -1.0))
        time.sleep(0.1)
    assert proc.poll() is None, "the flight ended before it was killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    growth = [w for (w, t), (_, t_prev) in zip(seen[1:], seen) if t > t_prev]
    assert len(growth) >= 3, seen
    assert max(np.diff(growth)) < 1.6, seen  # flushed every second (plus a reader's poll and a loaded CPU)
    rec = read_record(files[0])
    assert not rec.complete and rec.outcome is None
    tel = [m for _, m in rec.messages["/telemetry"]]
    t = np.array([m["t"] for m in tel])
    assert rec.count("/scene/info") == 1 and rec.count("/plan") > 0
    assert np.allclose(np.diff(t), 0.02, atol=1e-6)  # every PID tick up to the last flush, no gap
    assert t[-1] >= seen[-1][1] > 1.0  # nothing that was flushed before the kill is lost
    row = [r for r in list_runs(tmp_path) if r["path"] == str(files[0])][0]
    assert row["outcome"].startswith("cut short") and not row["complete"] and row["duration_s"] == pytest.approx(t[-1])


def test_an_unwritable_run_folder_costs_one_warning_and_the_flight_flies(tmp_path):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the run folder should go")
    r = cli("fly", "--mode", "shortest", "--json", env={"VLMPPI_RECORD__DIR": str(blocker / "runs")})
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["reached_goal"] and out["record"] is None
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and "flight record" in lines[0] and "cannot write" in lines[0] and "not recorded" in lines[0]


@pytest.fixture
def small_disk(tmp_path):
    """A 300 KiB tmpfs: a disk that fills up during a flight (whose record is ~650 KiB)."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(mnt)], capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {r.stderr.strip()}")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_a_disk_that_fills_mid_flight_costs_one_warning_and_keeps_what_was_written(small_disk):
    # at 2x real time the flushes come every ~150 KiB: the first ones fit, a later one does not
    r = cli("fly", "--mode", "left_hug", "--time-scale", "2", "--json", env={"VLMPPI_RECORD__DIR": str(small_disk)})
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["reached_goal"] and not out["collided"]  # the flight flew on
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and "flight record" in lines[0] and "failed" in lines[0], r.stderr
    rec = read_record(out["record"])
    assert not rec.complete and rec.count("/scene/info") == 1
    tel = rec.messages["/telemetry"]
    assert 0 < len(tel) < 0.9 * out["time_s"] * 50  # a readable beginning, not the whole flight


def test_no_record_and_runs_listing(tmp_path):
    r = cli("fly", "--mode", "left_hug", "--no-record", "--json", env={"VLMPPI_RECORD__DIR": str(tmp_path)})
    assert r.returncode == 0 and json.loads(r.stdout.splitlines()[-1])["record"] is None
    assert not any(tmp_path.iterdir())
    r = cli("fly", "--mode", "high_fly", "--json", env={"VLMPPI_RECORD__DIR": str(tmp_path)})
    rec = Path(json.loads(r.stdout.splitlines()[-1])["record"])
    assert rec.is_file() and rec.parent.parent == tmp_path and rec.parent.name.endswith("-apartment")
    r = cli("runs", "--dir", str(tmp_path), "--json")
    rows = json.loads(r.stdout)
    assert len(rows) == 1 and rows[0]["outcome"] == "goal" and rows[0]["modes"] == ["high_fly"]
    assert rows[0]["scene"] == "apartment" and rows[0]["duration_s"] > 5
    text = cli("runs", "--dir", str(tmp_path)).stdout
    assert "high_fly" in text and "goal" in text


def test_a_failing_selector_holds_and_the_record_says_why(tmp_path):
    """N failures in a row bring the hold; the record keeps each failure and the hold's reason."""
    from vlmppi.grounding.selectors.openai_compat import OpenAISelector
    from vlmppi.runtime.flight import fly_language

    s = Settings()
    s.grounding.requery_s = 0.5
    s.grounding.max_consecutive_failures = 3
    s.mission.timeout_s = 6.0
    scene = load_scene("apartment", s.world.scenes_dir)
    with FakeVlm(behaviour="500") as fake:
        s.grounding.openai.base_url = fake.url + "/v1"
        s.grounding.openai.api_key = "sk-local"
        f = fly_language(
            s,
            scene,
            [(0.0, "keep left")],
            selector=OpenAISelector(s.grounding.openai, timeout_s=2.0),
            record=tmp_path / "f.mcap",
        )
    assert f.result.outcome == "timeout"
    rec = read_record(tmp_path / "f.mcap")
    answers = [m for _, m in rec.messages["/selector/answer"]]
    assert [a["outcome"] for a in answers[:3]] == ["http"] * 3
    holding = [m for _, m in rec.messages["/telemetry"] if m["flight_state"] == "holding"]
    assert holding and "3 selector failures in a row" in holding[0]["hold_reason"]
    assert holding[0]["selector"]["status"] == "holding"
    logs = [m.message for _, m in rec.messages["/log"]]
    assert any("flight state holding: 3 selector failures" in x for x in logs)


def test_replay_service_timeline(recorded):
    from vlmppi.messages import Telemetry
    from vlmppi.runtime.replay import ReplayService
    from vlmppi.runtime.service import CommandError

    flight, path = recorded
    rs = ReplayService(Settings(), path)
    assert rs.duration_s == pytest.approx(flight.result.track[-1].t, abs=1e-3)
    Telemetry.model_validate(rs.snapshot())
    st = rs.replay_control("seek", t=6.0)
    snap = rs.snapshot()
    assert st.t == 6.0 and snap.t == pytest.approx(6.0, abs=0.02)
    i = int(round(6.0 / 0.02))
    assert snap.position == pytest.approx(tuple(flight.result.track[i].p), abs=1e-3)
    assert len(snap.candidates) == 6 and snap.replay.t == 6.0
    seq, text = rs.snapshot_json()  # what the WebSocket sends: the same snapshot, serialised
    assert seq == snap.seq and Telemetry.model_validate_json(text) == snap
    # the decisions known at t: those queried before it, with answers only once applied
    ds = rs.decisions()
    assert ds and all(d.t_query <= 6.0 for d in ds)
    assert all(d.outcome == "ok" for d in ds if d.t_applied is not None)
    assert len(rs.trail()) == i + 1
    with pytest.raises(ValueError, match="outside the record"):
        rs.replay_control("seek", t=rs.duration_s + 1)
    with pytest.raises(CommandError, match="controls are disabled"):
        rs.start_mission()
    with pytest.raises(CommandError, match="controls are disabled"):
        rs.command("fly left")
    rs.start_thread()
    rs.replay_control("seek", t=1.0)
    rs.replay_control("play", speed=8.0)
    time.sleep(0.5)
    assert rs.snapshot().t > 2.0 and rs.snapshot().replay.playing
    rs.replay_control("pause")
    t_paused = rs.snapshot().t
    time.sleep(0.3)
    assert rs.snapshot().t == t_paused
    rs.stop()


@pytest.mark.parametrize(
    "args,needle",
    [
        (["replay", "/nonexistent/flight.mcap"], "no such flight record"),
        (["replay", "README.md"], "is not an MCAP file"),
        (["replay", "README.md", "--speed", "0"], "--speed must be in (0, 64]"),
    ],
)
def test_replay_bad_input(args, needle):
    r = cli(*args, "--port", "0", "--viser-port", "0", timeout=60)
    assert r.returncode == 2 and needle in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_a_replay_shows_the_parameters_the_flight_flew_with(tmp_path):
    """The record keeps each mode's parameters at the start (metadata) and every accepted live change
    (/operator/command): a replay's /api/modes shows those at the replayed time, not today's config."""
    from vlmppi.runtime.replay import ReplayService
    from vlmppi.runtime.service import MissionService

    s = Settings()
    s.record.dir = tmp_path
    s.modes.high_fly.z_ref_m = 1.9  # not the default: the record must say 1.9
    service = MissionService(s, scene="apartment", selector="offline", time_scale=0)
    service.start_thread()
    try:
        service.lock_mode(MODES.index(BY_KEY["left_hug"]))
        service.start_mission()
        deadline = time.monotonic() + 60
        while service.loop.vehicle.state().t < 2.0 and time.monotonic() < deadline:
            time.sleep(0.05)
        service.patch_mode("left_hug", None, {"delta_ref_m": 0.7})
        t_patch, path = service.loop.vehicle.state().t, service.record_path
        while service.active and time.monotonic() < deadline:
            time.sleep(0.1)
    finally:
        service.stop()
    default = Settings()
    rs = ReplayService(default, path)
    i_high, i_left = MODES.index(BY_KEY["high_fly"]), MODES.index(BY_KEY["left_hug"])
    assert rs.mode_info(i_high).params["z_ref_m"] == 1.9 != default.modes.high_fly.z_ref_m
    rs.replay_control("seek", t=max(0.0, t_patch - 1.0))
    assert rs.mode_info(i_left).params["delta_ref_m"] == default.modes.left_hug.delta_ref_m != 0.7
    rs.replay_control("seek", t=min(rs.duration_s, t_patch + 1.0))
    assert rs.mode_info(i_left).params["delta_ref_m"] == 0.7


def test_fpv_frames_stop_at_the_records_cap_and_the_rest_goes_on(tmp_path):
    """A console watched for hours writes ~0.25 MB/s of FPV frames: past record.fpv_max_mb they stop (one
    warning in /log), while telemetry keeps being written and the file stays whole."""
    from vlmppi.runtime.recording import open_recorder

    s = Settings()
    s.record.dir = tmp_path
    s.record.fpv_max_mb = 0.05  # 50 kB: five 10 kB frames
    scene = load_scene("apartment", s.world.scenes_dir)
    rec = open_recorder(s, scene, "test")
    frame = bytes(10_000)
    for k in range(12):
        rec.fpv(0.1 * k, frame)
        rec.event(0.1 * k + 0.05, f"tick {k}")
    rec.close({"outcome": "goal"}, t=1.3)
    got = read_record(rec.path)
    assert got.complete and len(got.messages["/fpv/image"]) == 5
    logs = [m.message for _, m in got.messages["/log"]]
    assert sum("no longer recorded" in x for x in logs) == 1
    assert sum(x.startswith("tick") for x in logs) == 12  # the rest of the flight is still written
