"""`vlmppi fly --vehicle mavlink` against `vlmppi sim-vehicle`, both real processes on loopback: the issue's whole
flight (take-off, a streamed camera, a scan-built map, language) and the faults — each side killed, odometry
frozen, the camera stopped, a geofence, an autopilot refusing offboard.

The machine these run on is shared and small: flights are short where the fault is the point, waits are
generous, and the checks are on behaviour (what the vehicle did, what the record holds), not on timings."""

import json
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from sim_vehicle import SimVehicle, over_dining_table, vlmppi_env
from vlmppi.runtime.records import read_record

SIM_FLIGHT_KEYS = (  # what `vlmppi fly --prompt ... --json` prints for a sim flight
    "scene",
    "selector",
    "seed",
    "reached_goal",
    "collided",
    "outcome",
    "time_s",
    "path_length_m",
    "avg_speed_mps",
    "max_speed_mps",
    "mean_lateral_offset_m",
    "mean_altitude_m",
    "min_clearance_m",
    "p5_clearance_m",
    "planner_ms_median",
    "modes",
    "selector_latency_s_mean",
    "decisions",
    "final_mode",
    "record",
)
# a companion process can be descheduled for over 0.3 s on this shared 2-core machine; where stale odometry is
# not the point, the tests allow 1 s (the frozen-odometry test keeps the default)
RELAXED = {"VLMPPI_SAFETY__ODOMETRY_MAX_AGE_S": "1.0"}


@pytest.fixture(scope="module")
def cloud(tmp_path_factory, settings, apartment):
    from vlmppi.world.scan import sample_scene_surfaces, write_cloud

    path = tmp_path_factory.mktemp("scan") / "apartment.ply"
    write_cloud(path, sample_scene_surfaces(apartment, spacing_m=0.03, noise_m=0.01, seed=1))
    return path


class Fly:
    """`vlmppi fly` as a process; stderr lines are kept with the time they arrived."""

    def __init__(self, sv: SimVehicle, cloud: Path, *args: str, env: dict | None = None, camera: bool = True):
        cmd = [sys.executable, "-m", "vlmppi.cli", "fly", "--vehicle", "mavlink", "--connect", sv.connect]
        cmd += ["--map", str(cloud), "--json", *args]
        if camera:
            cmd += ["--camera", sv.stream]
        self.proc = subprocess.Popen(
            cmd, cwd=ROOT, env=vlmppi_env(env), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        self.lines: list[tuple[float, str]] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stderr:
            self.lines.append((time.monotonic(), line.rstrip()))

    def wait(self, timeout: float = 400) -> tuple[int, dict | None]:
        timer = threading.Timer(timeout, self.proc.kill)  # stdout is read to its end; a hung flight is killed
        timer.start()
        try:
            out = self.proc.stdout.read()
            self.proc.wait(timeout=30)
        finally:
            timer.cancel()
        self._reader.join(timeout=5)
        last = out.strip().splitlines()[-1] if out.strip() else ""
        return self.proc.returncode, (json.loads(last) if last.startswith("{") else None)

    def stderr(self) -> str:
        return "\n".join(line for _, line in self.lines)

    def wait_flying(self, sv: SimVehicle, x_min: float = 0.8, timeout: float = 300, mode: str = "OFFBOARD") -> dict:
        """Until the drone flies the mission in offboard (the process starts slowly on a busy machine)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"vlmppi fly exited ({self.proc.returncode}) before flying:\n{self.stderr()}")
            s = sv.status()
            if _flying(s, x_min, mode):
                return s
            time.sleep(0.2)
        raise AssertionError(f"not flying after {timeout:.0f} s; sim-vehicle: {sv.status()}\n{self.stderr()}")

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=10)


def _flying(s: dict, x_min: float = 0.8, mode: str = "OFFBOARD") -> bool:
    return s["mode"] == mode and s["position"][2] > 0.7 and s["position"][0] > x_min


def test_the_whole_flight_takeoff_streamed_camera_scan_map_and_language(cloud):
    """The issue's flight: it takes off, reaches the goal without contact, the selector's frames came from the
    stream, the record holds the flight, and the autopilot lands the drone after."""
    with SimVehicle() as sv:
        fly = Fly(sv, cloud, "--goal", "8,0,1", "--takeoff", "--prompt", "keep to the left", env=RELAXED)
        rc, res = fly.wait()
        assert rc == 0, fly.stderr()
        assert set(SIM_FLIGHT_KEYS) <= set(res), set(SIM_FLIGHT_KEYS) - set(res)
        assert res["reached_goal"] and not res["collided"] and res["outcome"] == "goal", res
        assert res["final_mode"] == "left_hug" and res["mean_lateral_offset_m"] > 0.2
        s = sv.wait_for(lambda s: not s["armed"], 60, "the autopilot's landing")
        assert s["crashes"] == []  # no contact in the physics either
        assert np.linalg.norm(np.array(s["position"][:2]) - [8.0, 0.0]) < 0.6 and s["position"][2] < 0.05
    rec = read_record(res["record"])
    assert rec.complete and rec.outcome["outcome"] == "goal"
    queries = [m for _, m in rec.messages["/selector/query"]]
    assert queries and all(q["camera"] == sv.stream for q in queries)
    assert all(q["frame_age_s"] <= 1.0 and q["image_bytes"] > 5000 for q in queries)
    from io import BytesIO

    from PIL import Image

    img = np.asarray(Image.open(BytesIO(bytes(rec.messages["/selector/image"][0][1].data))))
    assert img.shape == (480, 640, 3) and img.std() > 10  # a real view of the room, with the candidates on it
    tel = [m for _, m in rec.messages["/telemetry"]]
    assert len(tel) > 100 and tel[-1]["vehicle"]["kind"] == "mavlink" and tel[-1]["camera"]["status"] == "ok"
    assert rec.metadata["vlmppi.flight"]["vehicle"] == "mavlink"


def test_vlmppi_killed_mid_flight_the_autopilot_holds_then_lands(cloud):
    """SIGKILL of the companion: the sim-vehicle's offboard timeout (COM_OF_LOSS_T) holds, then after
    COM_FAIL_ACT_T lands, as PX4's failsafe does."""
    with SimVehicle(params={"COM_OF_LOSS_T": 0.5, "COM_FAIL_ACT_T": 2.0}) as sv:
        fly = Fly(sv, cloud, "--goal", "8,0,1", "--takeoff", "--mode", "shortest", env=RELAXED, camera=False)
        try:
            fly.wait_flying(sv)
        finally:
            fly.kill()
        held = sv.wait_for(lambda s: s["failsafe"] and s["mode"] == "AUTO.LOITER", 10, "the failsafe hold")
        sv.wait_for(lambda s: s["mode"] == "AUTO.LAND", 20, "the failsafe's land")
        down = sv.wait_for(lambda s: not s["armed"], 60, "touchdown and disarm")
        assert abs(down["position"][0] - held["position"][0]) < 1.0  # it stopped and came down, it flew no further
        assert down["crashes"] == [] and down["position"][2] < 0.05


def test_an_ardupilot_vehicle_guided_takeoff_the_mission_and_land_without_odometry(cloud):
    """The same flight against the sim-vehicle speaking as ArduCopter: GUIDED instead of OFFBOARD, NAV_TAKEOFF
    in GUIDED, ArduCopter's mode numbers, and no ODOMETRY stream at all (vlmppi flies on LOCAL_POSITION_NED +
    ATTITUDE); the record names the firmware; LAND at the goal disarms on the floor."""
    with SimVehicle("--autopilot", "ardupilot") as sv:
        assert sv.status()["mode"] == "STABILIZE"  # ArduCopter boots in STABILIZE
        # the goal over open floor: the autopilot's LAND at the end comes straight down (at 6,0 the dining
        # table's edge is within the drone's radius)
        fly = Fly(sv, cloud, "--goal", "8,0,1", "--takeoff", "--mode", "right_hug", env=RELAXED, camera=False)
        rc, res = fly.wait()
        assert rc == 0, fly.stderr()
        assert res["reached_goal"] and not res["collided"] and res["outcome"] == "goal", res
        assert res["mean_lateral_offset_m"] < -0.2  # it kept right
        assert res["firmware"] == "ArduPilot v4.5.7"
        assert "connected: ArduPilot v4.5.7, STABILIZE, disarmed" in fly.stderr()
        s = sv.wait_for(lambda s: not s["armed"], 60, "ArduCopter's landing")
        assert s["crashes"] == [] and s["position"][2] < 0.05
    rec = read_record(res["record"])
    assert rec.complete and rec.outcome["outcome"] == "goal"
    assert rec.metadata["vlmppi.flight"]["vehicle"] == "mavlink"
    modes = {m["vehicle"]["autopilot_mode"] for _, m in rec.messages["/telemetry"]}
    assert "GUIDED" in modes and "OFFBOARD" not in modes


def test_the_landing_at_a_goal_above_the_table_moves_to_free_floor_first(cloud):
    """An autopilot's LAND comes straight down: at a goal above the dining table that is onto the table. vlmppi
    first moves the drone at its altitude to the nearest free floor the map shows, then hands it to LAND: it
    disarms on the floor beside the table, with no contact."""
    with SimVehicle() as sv:
        fly = Fly(sv, cloud, "--goal", "5.3,0.3,1.3", "--takeoff", "--mode", "shortest", env=RELAXED, camera=False)
        rc, res = fly.wait()
        assert rc == 0, fly.stderr()
        assert res["reached_goal"] and not res["collided"] and res["outcome"] == "goal", res
        assert "to free floor before landing" in fly.stderr(), fly.stderr()
        s = sv.wait_for(lambda s: not s["armed"], 60, "the landing beside the table")
        x, y, z = s["position"]
        assert s["crashes"] == [] and z < 0.05, s
        assert not over_dining_table(x, y), s


def test_vlmppi_killed_mid_flight_ardupilot_stops_and_hovers_in_guided(cloud):
    """SIGKILL of the companion under ArduCopter: setpoints stop and GUIDED stops and holds after GUID_TIMEOUT,
    still in GUIDED, as ArduCopter does (it has no companion-loss failsafe; its GCS failsafe watches the GCS's
    heartbeat, not the companion's: tests/test_mavlink.py)."""
    with SimVehicle("--autopilot", "ardupilot", params={"GUID_TIMEOUT": 0.5}) as sv:
        fly = Fly(sv, cloud, "--goal", "8,0,1", "--takeoff", "--mode", "shortest", env=RELAXED, camera=False)
        try:
            fly.wait_flying(sv, mode="GUIDED")
        finally:
            fly.kill()
        killed = sv.status()
        time.sleep(2.5)
        held = sv.status()
        assert held["mode"] == "GUIDED" and not held["failsafe"] and held["armed"]
        assert np.linalg.norm(np.array(held["velocity"])) < 0.3 and held["position"][2] > 0.6
        assert abs(held["position"][0] - killed["position"][0]) < 1.5  # it stopped, it flew no further
        time.sleep(1.0)
        still = sv.status()
        assert np.linalg.norm(np.array(still["position"]) - held["position"]) < 0.15 and still["crashes"] == []


def test_the_sim_vehicle_killed_link_lost_within_a_second_flight_ends_cleanly(cloud):
    env = {**RELAXED, "VLMPPI_SAFETY__LINK_LOST_LAND_S": "2"}
    with SimVehicle() as sv:
        fly = Fly(sv, cloud, "--goal", "8,0,1", "--takeoff", "--mode", "shortest", env=env, camera=False)
        fly.wait_flying(sv)
        killed = time.monotonic()
        sv.kill()
        rc, res = fly.wait()
    assert rc == 0, fly.stderr()
    assert res["outcome"] == "link_lost" and not res["reached_goal"]
    lost = [t for t, line in fly.lines if "link lost" in line]
    assert lost, fly.stderr()
    # detection is at safety.link_timeout_s (1 s) of silence; the rest is slack for a busy machine
    assert lost[0] - killed < 1.0 + 2.0
    rec = read_record(res["record"])
    assert rec.complete and rec.outcome["outcome"] == "link_lost"
    actions = [(m["action"], m["cause"]) for _, m in rec.messages["/safety"]]
    assert ("hold", "link") in actions and ("land", "link") in actions and ("end", "link") in actions


def test_frozen_odometry_holds_in_the_autopilot_and_resumes_when_fresh(cloud):
    env = {"VLMPPI_SAFETY__LINK_LOST_LAND_S": "30"}
    with SimVehicle() as sv:
        fly = Fly(sv, cloud, "--goal", "5,0,1", "--takeoff", "--mode", "shortest", env=env, camera=False)
        fly.wait_flying(sv, 1.0)
        sv.fault(odometry="freeze")
        held = sv.wait_for(lambda s: s["mode"] == "AUTO.LOITER", 20, "the hold the safety layer asks for")
        time.sleep(1.0)
        assert abs(sv.status()["position"][0] - held["position"][0]) < 0.3  # held, not flying on blind
        sv.fault(odometry="ok")
        sv.wait_for(lambda s: s["mode"] == "OFFBOARD", 20, "offboard again once the odometry is fresh")
        rc, res = fly.wait()
    assert rc == 0, fly.stderr()
    assert res["reached_goal"] and not res["collided"]
    assert "odometry stale" in fly.stderr()
    rec = read_record(res["record"])
    actions = [(m["action"], m["cause"]) for _, m in rec.messages["/safety"]]
    assert ("hold", "odometry") in actions and ("resume", "safety") in actions
    held = [m for _, m in rec.messages["/telemetry"] if m["flight_state"] == "holding"]
    assert held and "odometry stale" in held[0]["hold_reason"]


def test_a_stopped_camera_is_shown_and_the_selector_is_not_asked_on_stale_frames(cloud):
    env = {**RELAXED, "VLMPPI_GROUNDING__REQUERY_S": "1.0", "VLMPPI_GROUNDING__OFFLINE__LATENCY_S": "0.5"}
    with SimVehicle() as sv:
        fly = Fly(sv, cloud, "--goal", "8,0,1", "--takeoff", "--prompt", "keep to the left", env=env)
        fly.wait_flying(sv, 0.5)
        sv.fault(camera="stop")
        time.sleep(3.0)
        sv.fault(camera="ok")
        rc, res = fly.wait()
    assert rc == 0, fly.stderr()
    assert res["reached_goal"] and not res["collided"]
    rec = read_record(res["record"])
    notes = [m for _, m in rec.messages["/safety"] if m["cause"] == "camera"]
    stale = [m["t"] for m in notes if "stale" in m["reason"]]
    fresh = [m["t"] for m in notes if "fresh frames again" in m["reason"]]
    assert stale and fresh and fresh[-1] > stale[-1], notes
    asked = [m["t_query"] for _, m in rec.messages["/selector/query"]]
    windows = [(t0, min([t for t in fresh if t > t0], default=1e9)) for t0 in stale]
    during = [t for t in asked for t0, t1 in windows if t0 < t < t1 - 1e-3]  # (event times are rounded to ms)
    assert not during, (during, notes, asked)  # nobody was asked on a stale view
    assert [t for t in asked if t > fresh[-1]]  # and asking went on once frames came back
    states = [m["camera"]["status"] for _, m in rec.messages["/telemetry"]]
    assert "ok" in states and {"stale", "dead"} & set(states)


def test_an_autopilot_refusing_offboard_ends_with_a_clear_message_and_nothing_moves(cloud):
    with SimVehicle("--refuse-offboard") as sv:
        fly = Fly(sv, cloud, "--goal", "2,0,1", "--takeoff", "--mode", "shortest", camera=False)
        rc, _ = fly.wait()
        assert rc == 2
        errors = [line for _, line in fly.lines if "error:" in line]
        assert len(errors) == 1 and "refused mode OFFBOARD: DENIED" in errors[0], fly.stderr()
        s = sv.wait_for(lambda s: not s["armed"], 30, "disarmed again (landed where it stood)")
        assert s["position"][2] < 0.05 and s["crashes"] == []


def test_geofence_refuses_a_goal_or_take_off_above_the_ceiling_before_anything_moves(cloud):
    """No sim-vehicle needed: the goal is checked against the fence before connecting."""
    env = vlmppi_env({"VLMPPI_SAFETY__CEILING_M": "1.5"})
    cmd = [sys.executable, "-m", "vlmppi.cli", "fly", "--vehicle", "mavlink", "--connect", "udpin:127.0.0.1:9"]
    out = subprocess.run(
        cmd + ["--map", str(cloud), "--goal", "6,0,2.0", "--takeoff"], capture_output=True, text=True, env=env, cwd=ROOT
    )
    assert out.returncode == 2
    assert "outside the geofence: altitude 2.00 m is above the ceiling 1.50 m" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1
