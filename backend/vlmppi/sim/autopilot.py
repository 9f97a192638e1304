"""A PX4-like (or ArduCopter-like) autopilot around the MuJoCo quadrotor: what `vlmppi sim-vehicle` exposes.

It behaves as PX4 does where a companion computer (or MAVSDK, or QGroundControl) relies on it: it starts on
the floor, disarmed, in Hold; arming is a command; OFFBOARD is refused unless setpoints are already streaming;
an offboard stream that stops for COM_OF_LOSS_T starts the failsafe — Hold for COM_FAIL_ACT_T, then the
COM_OBL_RC_ACT action (Land) — as PX4's failsafe state machine does; LAND descends, detects the touchdown and
disarms after COM_DISARM_LAND; TAKEOFF climbs to MIS_TAKEOFF_ALT. The battery drains with the thrust.
Contact with anything but the floor is a crash, reported as PX4 and ArduPilot report one (a critical
STATUSTEXT). Velocities and positions come in as PX4 takes them (NED frames, vehicle/frames.py converts).

With ``personality="ardupilot"`` it behaves as ArduCopter does instead, where a companion relies on it: it
boots in STABILIZE; GUIDED needs no setpoint stream and, when setpoints stop for GUID_TIMEOUT, stops and holds
there (no mode change); NAV_TAKEOFF is accepted in GUIDED only, to a height above home, and the vehicle stays
in GUIDED; the companion-loss failsafe is ArduPilot's GCS failsafe (no heartbeat from any other system for
FS_GCS_TIMEOUT while flying, once one was seen: LAND when FS_GCS_ENABLE is set; a companion's heartbeat is not
a GCS's, so a lost companion leaves the drone hovering in GUIDED); LAND disarms a second after touchdown; arming in
LAND is refused ("Arm: Mode not armable"). Its parameters carry ArduPilot's names and units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..control.flight_controller import yaw_of
from ..vehicle import frames
from .vehicle import MujocoVehicle

PARAMS = {  # name: (default, meaning) — PX4's names and defaults where PX4 has them
    "COM_OF_LOSS_T": (1.0, "offboard setpoint timeout, s"),
    "COM_FAIL_ACT_T": (5.0, "hold this long before the failsafe action, s"),
    "COM_OBL_RC_ACT": (4.0, "offboard-loss action: 4 = Land, 5 = Hold"),
    "COM_DISARM_LAND": (2.0, "disarm this long after touchdown, s"),
    "COM_DISARM_PRFLT": (10.0, "disarm when armed on the ground this long without take-off, s"),
    "MIS_TAKEOFF_ALT": (1.0, "take-off altitude above the floor, m"),
    "MPC_LAND_SPEED": (0.7, "landing descent speed, m/s"),
    "MPC_TKO_SPEED": (1.0, "take-off climb speed, m/s"),
    "MPC_XY_VEL_MAX": (3.0, "horizontal speed limit, m/s"),
    "BAT1_CAPACITY": (5000.0, "battery capacity, mAh"),
}
ARDUPILOT_PARAMS = {  # ArduCopter's names, units and defaults
    "GUID_TIMEOUT": (3.0, "GUIDED: stop and hold when no setpoint came for this long, s"),
    "FS_GCS_ENABLE": (5.0, "GCS failsafe: 0 = off, else land when the GCS heartbeat is lost (5 = Land)"),
    "FS_GCS_TIMEOUT": (5.0, "GCS failsafe timeout, s"),
    "SYSID_MYGCS": (255.0, "the GCS's system id: only its heartbeats count for the GCS failsafe"),
    "DISARM_DELAY": (10.0, "disarm when armed on the ground this long without take-off, s"),
    "PILOT_TKOFF_ALT": (100.0, "take-off altitude when none is given, cm"),
    "LAND_SPEED": (50.0, "final landing descent speed, cm/s"),
    "PILOT_SPEED_UP": (100.0, "take-off climb speed, cm/s"),
    "WPNAV_SPEED": (300.0, "horizontal speed limit, cm/s"),
    "BATT_CAPACITY": (5000.0, "battery capacity, mAh"),
}
PERSONALITIES = {"px4": PARAMS, "ardupilot": ARDUPILOT_PARAMS}
# ArduCopter's modes the sim holds position in (no pilot sticks here: all of them hold)
ARDU_HOLDING = ("STABILIZE", "ALT_HOLD", "LOITER", "POSHOLD", "BRAKE")


@dataclass
class Setpoint:
    t: float  # sim time received
    v_world: np.ndarray | None = None
    p_world: np.ndarray | None = None
    yaw: float | None = None  # world yaw
    yaw_rate: float = 0.0  # world (z up)


@dataclass
class Battery:
    cells: int = 4
    capacity_mah: float = 5000.0
    used_mah: float = 0.0
    current_a: float = 0.3

    @property
    def remaining(self) -> float:
        return max(0.0, 1.0 - self.used_mah / self.capacity_mah)

    @property
    def voltage(self) -> float:
        cell = 3.5 + 0.7 * self.remaining  # 4.2 V full, 3.5 V empty
        return self.cells * cell - 0.01 * self.current_a  # a little sag under load

    def drain(self, current_a: float, dt: float) -> None:
        self.current_a = current_a
        self.used_mah += current_a * dt / 3.6


@dataclass
class AutopilotEvents:
    texts: list = field(default_factory=list)  # (severity, text) to send as STATUSTEXT


class SimAutopilot:
    """Steps the MuJoCo quadrotor under a PX4-like mode logic; the MAVLink side lives in sim/mavlink_server.py."""

    def __init__(
        self,
        vehicle: MujocoVehicle,
        params: dict | None = None,
        refuse_offboard: bool = False,
        personality: str = "px4",
    ):
        if personality not in PERSONALITIES:
            raise ValueError(f"unknown autopilot {personality!r}; choose {' or '.join(PERSONALITIES)}")
        self.v = vehicle
        self.personality = personality
        self.ardupilot = personality == "ardupilot"
        self.param_defs = PERSONALITIES[personality]
        self.params = {k: float(d) for k, (d, _) in self.param_defs.items()}
        self.params.update({k: float(x) for k, x in (params or {}).items()})
        self.refuse_offboard = refuse_offboard
        self.armed = False
        self.mode = "AUTO.LOITER"  # PX4 boots into Hold when no RC selects another mode
        self._ardu_hold = "STABILIZE"  # which of ArduCopter's holding modes it reports (it boots in STABILIZE)
        self._guided_stopped = False  # GUIDED's setpoints timed out: holding where it stopped
        self._gcs_seen: float | None = None  # sim time of the last heartbeat from another system
        self.landed = True
        self.setpoint: Setpoint | None = None
        self.failsafe: str | None = None  # why, while the failsafe holds or acts
        self._failsafe_since = 0.0
        self._hold_p: np.ndarray | None = None
        self._hold_yaw = 0.0
        self._takeoff_z = 0.0
        self._landed_since: float | None = None
        self._armed_since = 0.0
        self._flew = False  # left the ground since arming
        self.crashes: list[dict] = []
        self._crashed_with: set[str] = set()
        self.texts: list[tuple[int, str]] = []
        self.battery = Battery(capacity_mah=self.p["BAT1_CAPACITY"])
        self.floor_z = self._floor_height()
        model = self.v.model
        self._floor_geoms = {
            i
            for i in range(model.ngeom)
            if int(model.geom_type[i]) == mujoco.mjtGeom.mjGEOM_PLANE and int(model.geom_bodyid[i]) == 0
        }
        self._settle()
        self._rest_z = float(self.v.state().p[2])

    def _settle(self) -> None:
        """Let the drone come to rest on the floor, motors off, before anyone looks."""
        d = self.v.data
        for _ in range(300):
            d.ctrl[self.v.sim.actuator_ids] = 0.0
            mujoco.mj_step(self.v.model, d)

    def _floor_height(self) -> float:
        m, d = self.v.model, self.v.data
        planes = [d.geom_xpos[i][2] for i in range(m.ngeom) if int(m.geom_type[i]) == mujoco.mjtGeom.mjGEOM_PLANE]
        return float(max(planes)) if planes else 0.0

    @property
    def t(self) -> float:
        return self.v.time

    @property
    def p(self) -> dict[str, float]:
        """The parameters the mode logic reads, by their PX4 names (ArduPilot's converted)."""
        if not self.ardupilot:
            return self.params
        a = self.params
        return {
            "COM_OF_LOSS_T": a["GUID_TIMEOUT"],
            "COM_DISARM_LAND": 1.0,
            "COM_DISARM_PRFLT": a["DISARM_DELAY"],
            "MIS_TAKEOFF_ALT": a["PILOT_TKOFF_ALT"] / 100.0,
            "MPC_LAND_SPEED": max(a["LAND_SPEED"], 30.0) / 100.0 * 1.4,  # LAND_SPEED is the final stage's
            "MPC_TKO_SPEED": a["PILOT_SPEED_UP"] / 100.0,
            "MPC_XY_VEL_MAX": a["WPNAV_SPEED"] / 100.0,
            "BAT1_CAPACITY": a["BATT_CAPACITY"],
        }

    @property
    def wire_mode(self) -> str:
        """The mode as the autopilot names it: PX4's names, or ArduCopter's."""
        if not self.ardupilot:
            return self.mode
        return {"OFFBOARD": "GUIDED", "AUTO.TAKEOFF": "GUIDED", "AUTO.LAND": "LAND"}.get(self.mode, self._ardu_hold)

    def heartbeat_from(self, system_id: int) -> None:
        """A heartbeat from another system: the GCS's (SYSID_MYGCS) is what ArduPilot's GCS failsafe watches."""
        if self.ardupilot and system_id == int(self.params["SYSID_MYGCS"]):
            self._gcs_seen = self.t

    def say(self, severity: int, text: str) -> None:
        self.texts.append((severity, text))

    # --- commands (MAV_RESULT, message) ---------------------------------------------------------

    def arm(self, force: bool = False) -> tuple[int, str]:
        if self.armed:
            return 0, ""
        if self.mode == "AUTO.LAND":
            return (4, "Arm: Mode not armable") if self.ardupilot else (1, "Arming denied: land mode")
        if self.mode == "OFFBOARD" and not self._offboard_signal():
            return 1, "Arming denied: no offboard signal"
        self.armed = True
        self._armed_since = self.t
        self._flew = False
        self._hold_here()
        self.say(6, "Armed by external command")
        return 0, ""

    def disarm(self, force: bool = False) -> tuple[int, str]:
        if not self.armed:
            return 0, ""
        if not self.landed and not force:
            return 1, "Disarming denied: not landed"
        self._disarm("Disarmed by external command" + (" (forced: motors stopped in the air)" if force else ""))
        return 0, ""

    def _disarm(self, why: str) -> None:
        self.armed = False
        self.v.fc.reset()
        self.mode = "AUTO.LOITER"
        self.failsafe = None
        self.say(6, why)

    def set_mode(self, name: str) -> tuple[int, str]:
        if self.ardupilot:
            return self._set_ardupilot_mode(name)
        if name == self.mode:
            return 0, ""
        if name == "OFFBOARD":
            if self.refuse_offboard:
                return 2, "Offboard denied: disabled on this vehicle"
            if not self._offboard_signal():
                return 1, "Offboard not available: no setpoints yet"
            self.mode = "OFFBOARD"
            self.failsafe = None
            return 0, ""
        if name in ("AUTO.LOITER", "POSCTL", "ALTCTL"):
            self.mode = "AUTO.LOITER"
            self.failsafe = None
            self._hold_here()
            return 0, ""
        if name == "AUTO.LAND":
            return self.land()
        if name == "AUTO.TAKEOFF":
            return self.takeoff(None)
        return 3, f"Mode {name} is not supported by the sim vehicle"

    def _set_ardupilot_mode(self, name: str) -> tuple[int, str]:
        if name == self.wire_mode:
            return 0, ""
        if name == "GUIDED":
            if self.refuse_offboard:
                return 4, "Flight mode change failed: GUIDED disabled on this vehicle"
            self.mode = "OFFBOARD"
            self.failsafe = None
            self._guided_stopped = False
            if not self._offboard_signal():
                self._hold_here()
                self._guided_stopped = True  # GUIDED with no target yet holds where it is
            return 0, ""
        if name in ARDU_HOLDING:
            self.mode = "AUTO.LOITER"
            self._ardu_hold = name
            self.failsafe = None
            self._hold_here()
            return 0, ""
        if name == "LAND":
            return self.land()
        return 3, f"Mode {name} is not supported by the sim vehicle"

    def land(self) -> tuple[int, str]:
        if not self.armed:
            return 1, "Land denied: not armed"
        self.mode = "AUTO.LAND"
        self._hold_here()
        self.say(6, "Landing at current position")
        if self.landed and self._landed_since is None:
            self._landed_since = self.t  # already down: disarm after COM_DISARM_LAND
        return 0, ""

    def takeoff(self, altitude_above_floor: float | None) -> tuple[int, str]:
        if not self.armed:
            return (4, "Takeoff: motors not armed") if self.ardupilot else (1, "Takeoff denied: disarmed")
        if self.ardupilot and self.mode != "OFFBOARD":
            return 4, f"Takeoff: not in GUIDED ({self.wire_mode})"  # ArduCopter takes off in GUIDED only
        alt = self.p["MIS_TAKEOFF_ALT"] if altitude_above_floor is None else altitude_above_floor
        self.mode = "AUTO.TAKEOFF"
        self._hold_here()
        self._takeoff_z = self.floor_z + max(0.5, float(alt))
        self.say(6, f"Takeoff to {alt:.1f} m above the floor")
        return 0, ""

    def on_setpoint(self, frame: int, mask: int, pos_ned, vel_ned, yaw_ned: float, yaw_rate_ned: float) -> None:
        """SET_POSITION_TARGET_LOCAL_NED as PX4 reads it (the frames and type-mask bits PX4 supports)."""
        st = self.v.state()
        use_pos = not (mask & 0b111) and all(math.isfinite(x) for x in pos_ned)
        use_vel = not (mask & 0b111000) and all(math.isfinite(x) for x in vel_ned)
        sp = Setpoint(t=self.t)
        yaw_ned_now = frames.yaw_world_to_ned(st.yaw)
        if frame in (8, 9, 12):  # BODY_NED, BODY_OFFSET_NED, BODY_FRD: forward/right/down in the heading frame
            c, s = math.cos(yaw_ned_now), math.sin(yaw_ned_now)
            rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            if use_vel:
                vel_ned = rot @ np.asarray(vel_ned, float)
            if use_pos:
                pos_ned = frames.world_to_ned(st.p) + rot @ np.asarray(pos_ned, float)
        elif frame == 7 and use_pos:  # LOCAL_OFFSET_NED
            pos_ned = frames.world_to_ned(st.p) + np.asarray(pos_ned, float)
        elif frame not in (1, 7):
            return  # an unsupported frame is ignored, as PX4 does
        if use_vel:
            sp.v_world = frames.ned_to_world(vel_ned)
        if use_pos:
            sp.p_world = frames.ned_to_world(pos_ned)
        if not (mask & 1024) and math.isfinite(yaw_ned):
            sp.yaw = frames.yaw_ned_to_world(yaw_ned)
        if not (mask & 2048) and math.isfinite(yaw_rate_ned):
            sp.yaw_rate = float(frames.frd_to_body([0.0, 0.0, yaw_rate_ned])[2])
        if sp.v_world is None and sp.p_world is None:
            sp.v_world = np.zeros(3) if not (mask & 0b111000) else None
        if sp.v_world is None and sp.p_world is None:
            return
        self.setpoint = sp

    def _offboard_signal(self) -> bool:
        return self.setpoint is not None and self.t - self.setpoint.t <= self.p["COM_OF_LOSS_T"]

    def _hold_here(self) -> None:
        st = self.v.state()
        self._hold_p = st.p.copy()
        self._hold_yaw = st.yaw

    # --- stepping -----------------------------------------------------------------------------------

    def step(self, n: int) -> None:
        """n physics steps (the flight controller runs at each), the mode logic once."""
        self._mode_logic()
        v_cmd, rate = self._velocity_command()
        for _ in range(n):
            self._physics(v_cmd, rate)
        self._detect_landing()
        self.auto_disarm()

    def _mode_logic(self) -> None:
        p = self.p
        if not self.armed:
            return
        if self.ardupilot:
            self._ardupilot_logic()
        elif self.mode == "OFFBOARD" and not self._offboard_signal():
            self.failsafe = "no offboard signal"
            self._failsafe_since = self.t
            self.mode = "AUTO.LOITER"
            self._hold_here()
            self.say(4, f"Failsafe activated: no offboard signal for {p['COM_OF_LOSS_T']:.1f} s, holding")
        elif self.failsafe and self.mode == "AUTO.LOITER":
            if self._offboard_signal():  # the condition cleared during the delay: back to what the user chose
                self.failsafe = None
                self.mode = "OFFBOARD"
                self.say(6, "Failsafe cleared: offboard signal regained")
            elif self.t - self._failsafe_since >= p["COM_FAIL_ACT_T"]:
                action = int(p["COM_OBL_RC_ACT"])
                if action == 4:
                    self.mode = "AUTO.LAND"
                    self._hold_here()
                    self.say(4, "Failsafe: landing (offboard signal lost)")
                else:
                    self.failsafe = None  # action Hold: stay
        idle = self.landed and not self._flew and self.mode != "AUTO.TAKEOFF"
        if idle and self.t - self._armed_since > p["COM_DISARM_PRFLT"] and not self._wants_up():
            self._disarm("Disarmed: no take-off after arming")

    def _ardupilot_logic(self) -> None:
        a = self.params
        if self.mode == "OFFBOARD":
            if not self._offboard_signal() and not self._guided_stopped:
                self._hold_here()  # GUID_TIMEOUT: ArduCopter stops and holds, still in GUIDED
                self._guided_stopped = True
                self.say(4, f"Guided: no target for {a['GUID_TIMEOUT']:.1f} s, stopping")
            elif self._offboard_signal():
                self._guided_stopped = False
        gcs_lost = self._gcs_seen is not None and self.t - self._gcs_seen > a["FS_GCS_TIMEOUT"]
        flying = not self.landed and self.mode not in ("AUTO.LAND",)
        if a["FS_GCS_ENABLE"] > 0 and gcs_lost and flying and not self.failsafe:
            self.failsafe = "GCS heartbeat lost"
            self.mode = "AUTO.LAND"
            self._hold_here()
            self.say(2, "GCS Failsafe: Landing")

    def _wants_up(self) -> bool:
        sp = self.setpoint
        if sp is None:
            return False
        if sp.v_world is not None and sp.v_world[2] > 0.1:
            return True
        return sp.p_world is not None and sp.p_world[2] > self.v.state().p[2] + 0.1

    def _velocity_command(self) -> tuple[np.ndarray, float]:
        """The heading-frame velocity and yaw rate the flight controller gets in the current mode."""
        st = self.v.state()
        if not self.armed:
            return np.zeros(3), 0.0
        p = self.p
        v_w, rate = np.zeros(3), 0.0
        if self.mode == "OFFBOARD" and self._guided_stopped:
            v_w = 1.0 * (self._hold_p - st.p)
            rate = 2.0 * math.atan2(math.sin(self._hold_yaw - st.yaw), math.cos(self._hold_yaw - st.yaw))
        elif self.mode == "OFFBOARD" and self.setpoint is not None:
            sp = self.setpoint
            v_w = np.zeros(3) if sp.v_world is None else sp.v_world.copy()
            if sp.p_world is not None:
                v_w = v_w + 1.2 * (sp.p_world - st.p)
            rate = sp.yaw_rate
            if sp.yaw is not None:
                rate = 2.0 * math.atan2(math.sin(sp.yaw - st.yaw), math.cos(sp.yaw - st.yaw))
        elif self.mode in ("AUTO.LOITER", "AUTO.LAND", "AUTO.TAKEOFF"):
            target = self._hold_p.copy()
            if self.mode == "AUTO.TAKEOFF":
                target[2] = self._takeoff_z
                if abs(st.p[2] - self._takeoff_z) < 0.1 and abs(st.v[2]) < 0.2:
                    self._hold_here()
                    if self.ardupilot:  # ArduCopter stays in GUIDED, holding until it gets a target
                        self.mode = "OFFBOARD"
                        self._guided_stopped = not self._offboard_signal()
                    else:
                        self.mode = "AUTO.LOITER"
                    self.say(6, "Takeoff complete: holding")
            v_w = 1.0 * (target - st.p)
            if self.mode == "AUTO.TAKEOFF":
                v_w[2] = float(np.clip(v_w[2] * 2.0, -p["MPC_TKO_SPEED"], p["MPC_TKO_SPEED"]))
            if self.mode == "AUTO.LAND":
                height = st.p[2] - self._rest_z
                v_w[2] = -p["MPC_LAND_SPEED"] if height > 0.6 else -0.35
            rate = 2.0 * math.atan2(math.sin(self._hold_yaw - st.yaw), math.cos(self._hold_yaw - st.yaw))
        vmax = p["MPC_XY_VEL_MAX"]
        vxy = math.hypot(v_w[0], v_w[1])
        if vxy > vmax:
            v_w[0:2] *= vmax / vxy
        if self.landed and v_w[2] <= 0.1:
            v_w[:] = 0.0  # on the ground and not asked to climb: stay put (PX4's land detector spools down)
            rate = 0.0
        c, s = math.cos(st.yaw), math.sin(st.yaw)
        v_b = np.array([c * v_w[0] + s * v_w[1], -s * v_w[0] + c * v_w[1], v_w[2]])
        return v_b, float(np.clip(rate, -1.5, 1.5))

    def _physics(self, v_cmd: np.ndarray, rate: float) -> None:
        v, d = self.v, self.v.data
        if self.armed and not (self.landed and v_cmd[2] <= 0.1 and self.mode != "AUTO.TAKEOFF"):
            va = v.sim.qvel_adr
            R = d.xmat[v.sim.body_id].reshape(3, 3)
            f = v.fc.thrusts(R, d.qvel[va + 3 : va + 6], d.qvel[va : va + 3], v_cmd, rate, v.dt)
            current = 1.5 * float(np.sum(f))  # ~15 A in a hover of this 1 kg quad
        else:
            f = np.zeros(4)  # disarmed, or resting on the ground: motors at (zero) idle
            current = 0.6 if self.armed else 0.3
        d.ctrl[v.sim.actuator_ids] = f
        mujoco.mj_step(v.model, d)
        self.battery.drain(current, v.dt)
        if d.ncon:
            self._contacts()

    def _contacts(self) -> None:
        v, d = self.v, self.v.data
        drone = v._drone_geoms
        for i in range(d.ncon):
            g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
            if (g1 in drone) == (g2 in drone):
                continue
            other = g2 if g1 in drone else g1
            if other in self._floor_geoms:
                continue
            name = mujoco.mj_id2name(v.model, mujoco.mjtObj.mjOBJ_GEOM, other) or f"#{other}"
            if name not in self._crashed_with:
                self._crashed_with.add(name)
                speed = float(np.linalg.norm(v.state().v))
                self.crashes.append({"t": round(self.t, 3), "geom": name, "impact_speed_mps": round(speed, 3)})
                self.say(2, f"Crash detected: contact with {name} at {speed:.2f} m/s")

    def _detect_landing(self) -> None:
        st = self.v.state()
        near_floor = st.p[2] - self._rest_z < 0.05
        slow = abs(st.v[2]) < 0.15 and math.hypot(st.v[0], st.v[1]) < 0.3
        if self.landed:
            if not near_floor or st.v[2] > 0.2:
                self.landed = False
                self._flew = True
                self._landed_since = None
            return
        if near_floor and slow:
            self._landed_since = self._landed_since if self._landed_since is not None else self.t
            if self.t - self._landed_since > 0.3:
                self.landed = True
                self.say(6, "Landing detected")
        else:
            self._landed_since = None

    def auto_disarm(self) -> None:
        """PX4 disarms COM_DISARM_LAND after a touchdown."""
        touched_down = self.armed and self.landed and self._landed_since is not None
        if touched_down and self.t - self._landed_since > self.p["COM_DISARM_LAND"] + 0.3:
            self._disarm("Disarmed after landing")
            self._landed_since = None

    # --- what the MAVLink side reports ------------------------------------------------------------

    @property
    def landed_state(self) -> int:
        if self.landed:
            return 1  # MAV_LANDED_STATE_ON_GROUND
        if self.mode == "AUTO.LAND":
            return 4
        if self.mode == "AUTO.TAKEOFF":
            return 3
        return 2

    def status(self) -> dict:
        st = self.v.state()
        sp = self.setpoint
        return {
            "t": round(self.t, 3),
            "armed": self.armed,
            "mode": self.wire_mode,
            "autopilot": self.personality,
            "landed": self.landed,
            "failsafe": self.failsafe,
            "position": np.round(st.p, 3).tolist(),
            "velocity": np.round(st.v, 3).tolist(),
            "yaw": round(yaw_of(st.R), 4),
            "setpoint_age_s": None if sp is None else round(self.t - sp.t, 3),
            "battery_v": round(self.battery.voltage, 3),
            "battery_pct": round(100 * self.battery.remaining, 1),
            "crashes": list(self.crashes),
        }
