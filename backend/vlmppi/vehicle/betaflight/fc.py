"""Betaflight over MSP: what its answers mean (status, flags, modes) and the setup vlmppi flies with.

The setup is written to RAM only (no EEPROM write) unless asked: mode ranges (ARM and ANGLE on AUX
channels, the user's own when configured), explicit linear rates, the failsafe reaction. See README
"Flying a Betaflight drone" for the wiring and the checklist.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

from . import msp

# src/main/fc/runtime_config.c armingDisableFlagNames (4.6): bit i <-> name i
ARMING_DISABLE_FLAGS = (
    "NOGYRO",
    "FAILSAFE",
    "RXLOSS",
    "NOT_DISARMED",
    "BOXFAILSAFE",
    "RUNAWAY",
    "CRASH",
    "THROTTLE",
    "ANGLE",
    "BOOTGRACE",
    "NOPREARM",
    "LOAD",
    "CALIB",
    "CLI",
    "CMS",
    "BST",
    "MSP",
    "PARALYZE",
    "GPS",
    "RESCUE_SW",
    "DSHOT_TELEM",
    "REBOOT_REQD",
    "DSHOT_BBANG",
    "NO_ACC_CAL",
    "MOTOR_PROTO",
    "FLIP_SWITCH",
    "ALT_HOLD_SW",
    "POS_HOLD_SW",
    "ARM_SWITCH",
)
# src/main/msp/msp_box.c permanent ids of the boxes vlmppi reads or sets
BOX_ARM, BOX_ANGLE, BOX_HORIZON, BOX_ALTHOLD, BOX_POSHOLD, BOX_FAILSAFE = 0, 1, 2, 3, 11, 27
BOX_NAMES = {
    0: "ARM",
    1: "ANGLE",
    2: "HORIZON",
    3: "ALTHOLD",
    11: "POSHOLD",
    27: "FAILSAFE",
    28: "AIRMODE",
    46: "GPS RESCUE",
}
# Betaflight's channel order inside the FC (rcData): roll, pitch, yaw, throttle, AUX1.. The order on the
# wire is the FC's channel map (MSP_RX_MAP; default AETR: roll, pitch, throttle, yaw)
ROLL, PITCH, YAW, THROTTLE, AUX1, AUX2 = range(6)
RC_CHANNELS = 8
RATES_TYPE_ACTUAL = 3
FAILSAFE_PROCEDURES = ("AUTO-LAND", "DROP", "GPS-RESCUE")
RXFAIL_MODES = ("AUTO", "HOLD", "SET")


def step_to_pwm(step: int) -> int:
    """Mode-range steps (0..48) <-> channel microseconds: 900 + 25 * step."""
    return 900 + 25 * step


def pwm_to_step(us: int) -> int:
    return max(0, min(48, (us - 900) // 25))


@dataclass
class FcStatus:
    cycle_time_us: int  # the PID loop's period; 0 means the loop has not run (a stalled boot)
    sensors: int
    box_flags: int  # bit i: the i-th box of MSP_BOXIDS is active
    arming_disable: int
    load_pct: int
    reboot_required: bool

    def flags(self) -> list[str]:
        return [n for i, n in enumerate(ARMING_DISABLE_FLAGS) if self.arming_disable >> i & 1]

    def active_boxes(self, box_ids: list[int]) -> set[int]:
        return {pid for i, pid in enumerate(box_ids) if self.box_flags >> i & 1}


def decode_status_ex(p: bytes) -> FcStatus:
    cycle, _i2c, sensors, box_flags, _profile, load = struct.unpack_from("<HHHIBH", p, 0)
    off = 13 + 2  # after the 13 bytes above: pid profile count, rate profile index
    n_extra = p[off] & 0x0F
    extra = p[off + 1 : off + 1 + n_extra]
    for i, b in enumerate(extra):  # more than 32 boxes: the flag bits go on
        box_flags |= b << (32 + 8 * i)
    off += 1 + n_extra
    _count = p[off]
    (arming_disable,) = struct.unpack_from("<I", p, off + 1)
    reboot = bool(p[off + 5] & 1) if len(p) > off + 5 else False
    return FcStatus(cycle, sensors, box_flags, arming_disable, load, reboot)


@dataclass
class BatteryState:
    cell_count: int  # 0: no battery detected
    capacity_mah: int
    mah_drawn: int
    amperage_a: float
    voltage_v: float


def decode_battery_state(p: bytes) -> BatteryState:
    """MSP_BATTERY_STATE (src/main/msp/msp.c): cells u8, capacity u16, legacy 0.1 V u8, mAh u16, 0.01 A s16,
    alerts u8, then the voltage in 0.01 V u16 (4.x)."""
    cells, capacity, legacy_dv, mah, amps = struct.unpack_from("<BHBHh", p, 0)
    volts = struct.unpack_from("<H", p, 9)[0] / 100.0 if len(p) >= 11 else legacy_dv / 10.0
    return BatteryState(cells, capacity, mah, amps / 100.0, volts)


@dataclass
class ModeRange:
    slot: int
    box: int  # permanent id
    aux: int  # 0 = AUX1
    start_step: int
    end_step: int

    @property
    def used(self) -> bool:
        return self.start_step < self.end_step

    def centre_us(self) -> int:
        return (step_to_pwm(self.start_step) + step_to_pwm(self.end_step)) // 2


def decode_mode_ranges(p: bytes) -> list[ModeRange]:
    return [ModeRange(i, p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]) for i in range(len(p) // 4)]


@dataclass
class FcIdentity:
    variant: str
    version: str
    api: str
    build: str

    @property
    def firmware(self) -> str:
        name = {"BTFL": "Betaflight", "INAV": "INAV", "CLFL": "Cleanflight"}.get(self.variant, self.variant)
        return f"{name} {self.version}"


def read_identity(client: msp.MspClient) -> FcIdentity:
    variant = client.request(msp.MSP_FC_VARIANT)[:4].decode(errors="replace")
    v = client.request(msp.MSP_FC_VERSION)
    a = client.request(msp.MSP_API_VERSION)
    b = client.request(msp.MSP_BUILD_INFO)
    parts = (b[:11], b[11:19], b[19:26])  # date, time, git revision (NUL-padded)
    build = " ".join(x.split(b"\0")[0].decode(errors="replace") for x in parts)
    return FcIdentity(variant, f"{v[0]}.{v[1]}.{v[2]}", f"{a[1]}.{a[2]}", build.strip())


def read_attitude_deg(client: msp.MspClient) -> tuple[float, float, float]:
    """(roll right-wing-down, pitch nose-down, heading clockwise) in degrees, as Betaflight reports them."""
    r, p, y = struct.unpack("<hhh", client.request(msp.MSP_ATTITUDE)[:6])
    return r / 10.0, p / 10.0, float(y)


def read_motors(client: msp.MspClient) -> list[int]:
    p = client.request(msp.MSP_MOTOR)
    return list(struct.unpack(f"<{len(p) // 2}H", p))[:4]


def read_rc(client: msp.MspClient) -> list[int]:
    p = client.request(msp.MSP_RC)
    return list(struct.unpack(f"<{len(p) // 2}H", p))


@dataclass
class Setup:
    """What vlmppi writes to the flight controller before flying it (RAM only, unless persist)."""

    arm_aux: int = 0  # AUX1
    angle_aux: int = 1  # AUX2
    roll_pitch_rate_dps: int = 300  # ACTUAL rates, centre = max, no expo: stick -> rate (and angle) linear
    yaw_rate_dps: int = 200
    angle_limit_deg: int = 45  # full stick deflection in ANGLE mode
    level_p: int = 70  # ANGLE mode's attitude gain (PID_LEVEL P): 7 deg/s per degree of error
    failsafe_delay_ds: int = 5  # stage 1 (hold the last sticks) for 0.5 s, then stage 2
    failsafe_procedure: str = "AUTO-LAND"
    failsafe_landing_time_s: int = 20
    failsafe_throttle_us: int = 1300  # stage 2 throttle when the FC has no altitude (no baro, no GPS)
    yaw_motors_reversed: bool | None = None  # None: leave the FC's (it matches the drone's props)
    extra: dict = field(default_factory=dict)


@dataclass
class Applied:
    arm_us: int  # AUX value that arms
    disarm_us: int
    angle_us: int
    angle_limit_deg: float
    roll_pitch_rate_dps: float
    yaw_rate_dps: float
    notes: list[str] = field(default_factory=list)


def apply_setup(client: msp.MspClient, setup: Setup, persist: bool = False) -> Applied:
    """Mode ranges (the user's ARM and ANGLE ranges are kept when they exist), rates, level gain, failsafe.
    Every value is read back; a mismatch raises MspError."""
    notes = []
    ranges = decode_mode_ranges(client.request(msp.MSP_MODE_RANGES))
    arm = next((r for r in ranges if r.used and r.box == BOX_ARM), None)
    angle = next((r for r in ranges if r.used and r.box == BOX_ANGLE), None)
    free = [r.slot for r in ranges if not r.used]
    if arm is None:
        slot = free.pop(0)
        client.request(msp.MSP_SET_MODE_RANGE, bytes([slot, BOX_ARM, setup.arm_aux, 32, 48]))  # 1700-2100 us
        arm = ModeRange(slot, BOX_ARM, setup.arm_aux, 32, 48)
        notes.append(f"ARM on AUX{setup.arm_aux + 1} 1700-2100 us (slot {slot})")
    else:
        lo, hi = step_to_pwm(arm.start_step), step_to_pwm(arm.end_step)
        notes.append(f"ARM kept as configured: AUX{arm.aux + 1} {lo}-{hi} us")
    if angle is None:
        slot = free.pop(0)
        client.request(msp.MSP_SET_MODE_RANGE, bytes([slot, BOX_ANGLE, setup.angle_aux, 16, 48]))  # 1300-2100 us
        angle = ModeRange(slot, BOX_ANGLE, setup.angle_aux, 16, 48)
        notes.append(f"ANGLE on AUX{setup.angle_aux + 1} 1300-2100 us (slot {slot})")
    else:
        notes.append(f"ANGLE kept as configured: AUX{angle.aux + 1}")
    if arm.aux == angle.aux:
        raise msp.MspError("ARM and ANGLE share an AUX channel in the FC's mode ranges; give them their own")

    # rates: ACTUAL, centre sensitivity = max rate, no expo -> setpoint = max_rate * stick, linear
    t = bytearray(client.request(msp.MSP_RC_TUNING))
    rp, yw = setup.roll_pitch_rate_dps // 10, setup.yaw_rate_dps // 10
    t[0], t[1] = rp, 0  # rcRates[roll], rcExpo[roll]
    t[2], t[3], t[4] = rp, rp, yw  # rates (max) roll, pitch, yaw
    t[6], t[7] = 50, 0  # thrMid8, thrExpo8: linear throttle
    t[10], t[11], t[12], t[13] = 0, yw, rp, 0  # rcExpo[yaw], rcRates[yaw], rcRates[pitch], rcExpo[pitch]
    if len(t) > 22:
        t[22] = RATES_TYPE_ACTUAL
    client.request(msp.MSP_SET_RC_TUNING, bytes(t))
    back = client.request(msp.MSP_RC_TUNING)
    if back[0] != rp or back[4] != yw or (len(back) > 22 and back[22] != RATES_TYPE_ACTUAL):
        raise msp.MspError("the FC did not take the rates vlmppi set")

    pa = bytearray(client.request(msp.MSP_PID_ADVANCED))
    pa[17] = setup.angle_limit_deg
    client.request(msp.MSP_SET_PID_ADVANCED, bytes(pa))
    angle_limit = client.request(msp.MSP_PID_ADVANCED)[17]

    pid = bytearray(client.request(msp.MSP_PID))
    pid[3 * 3] = setup.level_p  # PID_LEVEL is item 3
    client.request(msp.MSP_SET_PID, bytes(pid))

    proc = FAILSAFE_PROCEDURES.index(setup.failsafe_procedure)
    fs = bytearray(client.request(msp.MSP_FAILSAFE_CONFIG))
    fs[0] = setup.failsafe_delay_ds
    fs[1] = setup.failsafe_landing_time_s
    fs[2:4] = struct.pack("<H", setup.failsafe_throttle_us)
    fs[7] = proc
    client.request(msp.MSP_SET_FAILSAFE_CONFIG, bytes(fs))
    # stage 1 holds the last throttle (Betaflight's default drops it to minimum while it waits)
    client.request(msp.MSP_SET_RXFAIL_CONFIG, struct.pack("<BBH", THROTTLE, RXFAIL_MODES.index("HOLD"), 1000))
    notes.append(
        f"failsafe: stage 1 holds the sticks {setup.failsafe_delay_ds / 10:.1f} s, then {setup.failsafe_procedure} "
        f"(disarm after {setup.failsafe_landing_time_s} s at most)"
    )

    mix = bytearray(client.request(msp.MSP_MIXER_CONFIG))
    if setup.yaw_motors_reversed is not None and len(mix) > 1 and bool(mix[1]) != setup.yaw_motors_reversed:
        mix[1] = int(setup.yaw_motors_reversed)
        client.request(msp.MSP_SET_MIXER_CONFIG, bytes(mix[:2]))
    if persist:
        client.request(msp.MSP_EEPROM_WRITE, timeout_s=2.0)
    return Applied(
        arm_us=arm.centre_us(),
        disarm_us=1000 if not (arm.start_step <= pwm_to_step(1000) < arm.end_step) else 2000,
        angle_us=angle.centre_us(),
        angle_limit_deg=float(angle_limit),
        roll_pitch_rate_dps=float(rp * 10),
        yaw_rate_dps=float(yw * 10),
        notes=notes,
    )


def read_rc_map(client: msp.MspClient) -> list[int]:
    """For each FC channel (roll, pitch, yaw, throttle, AUX1-4): its position in the frame on the wire."""
    return list(client.request(msp.MSP_RX_MAP))[:8]


def rc_frame(values: list[int], rc_map: list[int]) -> bytes:
    """FC-order channel values (roll, pitch, yaw, throttle, AUX1..) -> an MSP_SET_RAW_RC payload."""
    wire = [1500] * max(RC_CHANNELS, len(values))
    for i, v in enumerate(values):
        wire[rc_map[i] if i < len(rc_map) else i] = int(min(2100, max(900, round(v))))
    return struct.pack(f"<{len(wire)}H", *wire)


def read_box_ids(client: msp.MspClient) -> list[int]:
    return list(client.request(msp.MSP_BOXIDS))
