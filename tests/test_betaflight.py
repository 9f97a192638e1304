"""Betaflight without the firmware: MSP frames, the FDM packet the SITL reads, the outer loop's sticks,
MAVLink ODOMETRY in (encoded by pymavlink, an independent implementation), MSP_STATUS_EX decoding."""

import math
import socket
import struct
import time

import numpy as np
import pytest

from vlmppi.sim import betaflight_bridge as bridge
from vlmppi.vehicle import frames
from vlmppi.vehicle.betaflight import fc, msp
from vlmppi.vehicle.betaflight.odometry import MavlinkOdometry
from vlmppi.vehicle.betaflight.outer_loop import AngleOuterLoop


def test_msp_v1_frame_bytes():
    # MSP_SET_RAW_RC (200) with two channels 1500, 1000: size 4, checksum = xor(4, 200, dc 05 e8 03)
    frame = msp.encode_v1(200, struct.pack("<2H", 1500, 1000))
    assert frame[:3] == b"$M<" and frame[3] == 4 and frame[4] == 200
    ck = 4 ^ 200 ^ 0xDC ^ 0x05 ^ 0xE8 ^ 0x03
    assert frame[-1] == ck


def test_msp_crc8_dvb_s2_known_value():
    # the DVB-S2 CRC-8 (poly 0xD5) of "123456789" is 0xBC (its published check value)
    assert msp.crc8_dvb_s2(b"123456789") == 0xBC


def test_parser_splits_skips_garbage_and_bad_checksums():
    ok1 = b"$M>" + bytes([2, 101, 7, 9]) + bytes([2 ^ 101 ^ 7 ^ 9])
    bad = b"$M>" + bytes([1, 108, 5, 0])  # wrong checksum
    body = struct.pack("<BHH", 0, 0x1001, 3) + b"abc"
    ok2 = b"$X>" + body + bytes([msp.crc8_dvb_s2(body)])
    refused = b"$M!" + bytes([0, 99, 99])
    stream = b"noise$$" + ok1 + bad + ok2 + refused
    p = msp.MspParser()
    frames_ = []
    for i in range(0, len(stream), 3):  # arrives in pieces, as a serial line delivers it
        frames_ += p.feed(stream[i : i + 3])
    assert [(f.cmd, f.payload, f.ok) for f in frames_] == [
        (101, b"\x07\x09", True),
        (0x1001, b"abc", True),
        (99, b"", False),
    ]
    assert p.bad_frames == 1


def test_client_against_a_local_msp_server():
    """Our client over TCP against a server answering like Betaflight (answers in pieces, an unrelated late
    answer first, a refusal)."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    port = srv.getsockname()[1]
    import threading

    def serve():
        conn, _ = srv.accept()
        p = msp.MspParser()
        while True:
            data = conn.recv(256)
            if not data:
                return
            for f in p.feed(data.replace(b"$M<", b"$M>")):  # our requests, parsed as the FC does
                if f.cmd == msp.MSP_API_VERSION:
                    late = msp.encode_v1(msp.MSP_STATUS, b"").replace(b"<", b">", 1)
                    ans = msp.encode_v1(msp.MSP_API_VERSION, bytes([0, 1, 47])).replace(b"<", b">", 1)
                    for chunk in (late + ans[:4], ans[4:]):
                        conn.sendall(chunk)
                        time.sleep(0.01)
                elif f.cmd == msp.MSP_EEPROM_WRITE:
                    conn.sendall(b"$M!" + bytes([0, f.cmd, f.cmd]))

    threading.Thread(target=serve, daemon=True).start()
    c = msp.MspClient.connect(f"tcp:127.0.0.1:{port}")
    try:
        assert c.request(msp.MSP_API_VERSION) == bytes([0, 1, 47])
        with pytest.raises(msp.MspError, match="refused"):
            c.request(msp.MSP_EEPROM_WRITE)
        with pytest.raises(msp.MspTimeout):
            c.request(msp.MSP_ATTITUDE, timeout_s=0.1)  # the server never answers this one
    finally:
        c.close()
        srv.close()


def test_bad_addresses_are_clear_errors():
    with pytest.raises(ValueError, match="tcp:HOST:PORT"):
        msp.open_transport("tcp:localhost")
    with pytest.raises(ValueError, match="serial device"):
        msp.open_transport("udp:1.2.3.4:5")


def test_fdm_packet_layout_level_and_yawed():
    home = (47.0, 8.0, 400.0)
    R = np.eye(3)
    pkt = bridge.fdm_packet(1.25, R, np.zeros(3), np.array([0, 0, 9.81]), np.zeros(3), np.zeros(3), home)
    assert len(pkt) == bridge.FDM_SIZE == 144
    v = struct.unpack(bridge.FDM_FORMAT, pkt)
    assert v[0] == 1.25
    assert np.allclose(v[1:4], 0)  # gyro
    assert np.allclose(v[4:7], [0, 0, -9.81])  # resting accelerometer in FRD: z down reads -g
    assert np.allclose(v[7:11], [1, 0, 0, 0])  # level, facing north
    assert np.allclose(v[14:17], [8.0, 47.0, 400.0])  # virtual GPS: lon, lat, alt at the origin
    assert v[17] == pytest.approx(101325.0 * (1 - 2.25577e-5 * 400) ** 5.25588)
    # yawed 30 deg counter-clockwise (ours) = heading 330 deg (NED, clockwise); 1 m/s forward along it;
    # rolling right at 1 rad/s (FLU x rate +1 = FRD p +1); 1 m north-west of home
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    pkt = bridge.fdm_packet(0, R, np.array([1.0, 0, 0.2]), np.zeros(3), np.array([1.0, 1.0, 2.0]), R @ [1, 0, 0], home)
    v = struct.unpack(bridge.FDM_FORMAT, pkt)
    assert np.allclose(v[1:4], [1.0, 0, -0.2])  # FRD: a counter-clockwise yaw rate is negative r
    q = np.array(v[7:11])
    heading = math.atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] ** 2 + q[3] ** 2))
    assert math.degrees(heading) == pytest.approx(-30.0)
    assert np.allclose(v[11:14], [-s, c, 0.0])  # ENU velocity: west is negative east
    assert v[15] > 47.0 and v[14] < 8.0  # north and west of home
    assert v[16] == pytest.approx(402.0)


def test_lockstep_patch_applies_to_the_pinned_firmware_source(tmp_path):
    """Every edit of the SITL patches finds its anchor exactly once in the file it patches (the
    same text as sitl.c and scheduler.c of Betaflight 4.6.0 in the pinned sdist; `make setup` builds from them), and a
    file without the anchors is refused with a reason instead of building a SITL that runs in wall time."""
    from vlmppi.vehicle.betaflight import firmware

    edits = firmware.LOCKSTEP_PATCH
    anchors = [old for old, _ in edits]
    sim = tmp_path / "src" / "platform" / "SIMULATOR"
    sim.mkdir(parents=True)
    (sim / "sitl.c").write_text("/* head */\n" + "\n/* between */\n".join(anchors) + "\n/* tail */\n")
    sched = tmp_path / "src" / "main" / "scheduler"
    sched.mkdir(parents=True)
    (sched / "scheduler.c").write_text("/* head */\n" + firmware.SCHEDULER_PATCH[0][0] + "/* tail */\n")
    firmware.patch_lockstep(tmp_path)
    text = (sim / "sitl.c").read_text()
    for _, new in edits:
        assert new in text
    assert "return lockstepMicros();" in text and "udpSend(&pwmLink, &pwmPkt" in text
    # the scheduler's catch-up after a late main loop: the missed slot at once, in the SITL build only
    text = (sched / "scheduler.c").read_text()
    assert "#if defined(SIMULATOR_BUILD)" in text
    assert "desiredPeriodCycles * (schedLoopRemainingCycles / -desiredPeriodCycles)" in text
    assert "#else\n" + firmware.SCHEDULER_PATCH[0][0] in text  # a flight controller's build unchanged
    (sim / "sitl.c").write_text("int main(void) { return 0; }\n")
    with pytest.raises(firmware.FirmwareUnavailable, match="cannot patch sitl.c"):
        firmware.patch_lockstep(tmp_path)


def test_msp_listener_gets_answers_the_control_step_does_not_wait_for():
    """A status poll is sent fire-and-forget; its answer reaches the listener on the reader's thread, and
    last_reply_t is on the owner's clock (a vehicle in simulated time sets its own)."""
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    port = srv.getsockname()[1]
    client = msp.MspClient.connect(f"tcp:127.0.0.1:{port}")
    conn, _ = srv.accept()
    try:
        got = []
        client.clock = lambda: 42.0
        client.listen(msp.MSP_STATUS_EX, got.append)
        client.send(msp.MSP_STATUS_EX)
        assert conn.recv(64) == msp.encode_v1(msp.MSP_STATUS_EX)
        body = bytes([3, msp.MSP_STATUS_EX]) + b"abc"
        ck = 0
        for b in body:
            ck ^= b
        conn.sendall(b"$M>" + body + bytes([ck]))
        deadline = time.monotonic() + 2.0
        while not got and time.monotonic() < deadline:
            time.sleep(0.01)
        assert [f.payload for f in got] == [b"abc"] and client.last_reply_t == 42.0
    finally:
        client.close()
        conn.close()
        srv.close()


def test_battery_state_decoding():
    # 4 cells, 1500 mAh, legacy 16.8 V, 120 mAh drawn, 12.34 A, alerts 0, 16.81 V in 0.01 V
    p = struct.pack("<BHBHhBH", 4, 1500, 168, 120, 1234, 0, 1681)
    b = fc.decode_battery_state(p)
    assert (b.cell_count, b.capacity_mah, b.mah_drawn) == (4, 1500, 120)
    assert b.amperage_a == pytest.approx(12.34) and b.voltage_v == pytest.approx(16.81)


def test_servo_order_maps_to_our_rotors():
    # servo_packet: front-right, rear-left, front-left, rear-right; ours: FR, FL, BL, BR
    servo = np.array([0.1, 0.2, 0.3, 0.4])
    assert servo[list(bridge.SERVO_TO_ROTOR)].tolist() == [0.1, 0.3, 0.2, 0.4]


def _loop():
    return AngleOuterLoop(3.0, 2.5, 0.1, 0.6, 25.0, 3.0, angle_limit_deg=45.0, yaw_rate_max_dps=200.0)


def test_outer_loop_stick_directions_and_hover():
    ol = _loop()
    hover = ol.sticks(np.zeros(3), 0.0, np.zeros(3), 0.0, 0.02, learn=False)
    assert (hover.roll_us, hover.pitch_us, hover.yaw_us) == (1500, 1500, 1500)
    assert hover.throttle_us == pytest.approx(1600)  # the hover estimate 0.6, exactly
    fwd = ol.sticks(np.array([1.0, 0, 0]), 0.0, np.zeros(3), 0.0, 0.02, learn=False)
    # a = 3 m/s^2 forward: pitch atan(3/9.81) = 17.0 deg nose down = 500 * 17.0 / 45 above centre
    assert fwd.pitch_us == pytest.approx(1500 + 500 * math.degrees(math.atan(3 / 9.81)) / 45, abs=0.5)
    assert fwd.throttle_us > hover.throttle_us  # the tilted thrust must still hold the weight
    left = ol.sticks(np.array([0, 1.0, 0]), 0.0, np.zeros(3), 0.0, 0.02, learn=False)
    assert left.roll_us < 1500  # left = roll left
    ccw = ol.sticks(np.zeros(3), 1.0, np.zeros(3), 0.0, 0.02, learn=False)
    # 1 rad/s counter-clockwise = 57.3 deg/s of 200 deg/s full stick, to the left
    assert ccw.yaw_us == pytest.approx(1500 - 500 * math.degrees(1.0) / 200, abs=0.5)
    # the body-frame command is taken in the heading frame: facing +y, "forward" is still pitch
    fwd_yawed = ol.sticks(np.array([1.0, 0, 0]), 0.0, np.zeros(3), math.pi / 2, 0.02, learn=False)
    assert fwd_yawed.pitch_us == pytest.approx(fwd.pitch_us) and fwd_yawed.roll_us == pytest.approx(1500)


def test_outer_loop_learns_the_hover_throttle():
    # sinking at 0.4 m/s while asked to hold: the estimate rises by k_i * 0.4 per second (0.1 * 0.4 * 1 s)
    ol = _loop()
    for _ in range(50):
        ol.sticks(np.zeros(3), 0.0, np.array([0, 0, -0.4]), 0.0, 0.02)
    assert ol.hover == pytest.approx(0.6 + 0.04, abs=1e-9)


def test_status_ex_decoding():
    # cycle 125 us, sensors acc+baro, boxes 0 and 1 active, profile 0, load 12 %, 3 pid profiles, rate 0,
    # one extra flag byte (bit 33 set), 29 flags, RXLOSS (bit 2) + BOOTGRACE (bit 9), no reboot
    p = struct.pack("<HHHIBH", 125, 0, 3, 0b11, 0, 12) + bytes([3, 0, 1, 0b10]) + bytes([29])
    p += struct.pack("<I", (1 << 2) | (1 << 9)) + bytes([0])
    st = fc.decode_status_ex(p)
    assert st.cycle_time_us == 125 and st.load_pct == 12
    assert st.flags() == ["RXLOSS", "BOOTGRACE"]
    assert st.active_boxes([0, 1, 2, 6]) == {0, 1}
    assert st.box_flags >> 33 & 1


def test_rc_frame_follows_the_channel_map():
    # AETR: on the wire roll, pitch, throttle, yaw; FC order roll, pitch, yaw, throttle
    payload = fc.rc_frame([1400, 1600, 1700, 1100, 1900, 1800], [0, 1, 3, 2, 4, 5, 6, 7])
    wire = struct.unpack("<8H", payload)
    assert wire[:6] == (1400, 1600, 1100, 1700, 1900, 1800)


def test_mavlink_odometry_body_frd_velocity():
    from pymavlink.dialects.v20 import common as mavlink

    odo = MavlinkOdometry("udp:127.0.0.1:0")
    try:
        # heading 90 deg (east, NED) = our yaw -90 deg; 2 m north, 1 m east, 1.5 m up; 1 m/s forward (body FRD)
        q = [math.cos(math.pi / 4), 0, 0, math.sin(math.pi / 4)]
        nan = [float("nan")] * 21
        msg = mavlink.MAVLink_odometry_message(
            1,
            mavlink.MAV_FRAME_LOCAL_NED,
            mavlink.MAV_FRAME_BODY_FRD,
            2.0,
            1.0,
            -1.5,
            q,
            1.0,
            0,
            0,
            0,
            0,
            0.5,
            nan,
            nan,
            0,
            mavlink.MAV_ESTIMATOR_TYPE_VIO,
            90,
        )
        out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        out.sendto(msg.pack(mavlink.MAVLink(None, 1, 197)), ("127.0.0.1", odo.port))
        o = odo.wait(2.0)
        assert o is not None
        assert np.allclose(o.p, [2.0, -1.0, 1.5])
        assert o.yaw == pytest.approx(-math.pi / 2)
        assert np.allclose(o.v, [0.0, -1.0, 0.0], atol=1e-9)  # forward while facing east = our -y
        assert np.allclose(o.omega_body, [0, 0, -0.5])  # a clockwise yaw rate is negative in FLU
        assert o.quality_pct == 90
    finally:
        odo.close()


def test_enu_round_trip():
    assert np.allclose(frames.world_to_enu([1.0, 2.0, 3.0]), [-2.0, 1.0, 3.0])
    assert np.allclose(frames.enu_to_world(frames.world_to_enu([0.3, -0.4, 0.5])), [0.3, -0.4, 0.5])


def test_betaflight_vehicle_without_an_fc_or_odometry_says_what_is_missing():
    """`--vehicle betaflight`: no FC on the link, or an FC but no ODOMETRY, is a VehicleError naming what to fix."""
    from vlmppi.config import Settings
    from vlmppi.vehicle.base import VehicleError
    from vlmppi.vehicle.betaflight.vehicle import connect_betaflight

    cfg = Settings().betaflight
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    port = srv.getsockname()[1]
    srv.close()  # nothing listens there now
    with pytest.raises(VehicleError, match="cannot open the MSP link"):
        connect_betaflight(f"tcp:127.0.0.1:{port}", cfg)
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    cfg.odometry = "udp:127.0.0.1:0"
    try:
        with pytest.raises(VehicleError, match="no MAVLink ODOMETRY"):
            connect_betaflight(f"tcp:127.0.0.1:{srv.getsockname()[1]}", cfg, odometry_timeout_s=0.3)
    finally:
        srv.close()
