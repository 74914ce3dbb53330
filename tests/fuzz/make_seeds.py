#!/usr/bin/env python3
"""Writes the checked-in seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/).

Each seed is a meaningful input in the byte format the target's header comment describes:
valid encoded frames of every message (correct CRC and in-range signals), a nominal mission
on the bus (configure, start, exploring with beams) and the documented attacks on it, the
sample config file and command lines, the sample world YAMLs, sensible beams and camera
frames, and planning problems on small maps. Deterministic: re-running rewrites the same files.

Usage: tests/fuzz/make_seeds.py [REPO_ROOT]
"""
import os
import struct
import sys

ROOT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")


def write(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(bytes(data))


# ---- Byte helpers matching tests/fuzz/fuzz_input.hpp -------------------------------------
def u8(v):
    return bytes([v & 0xFF])


def u16(v):
    return struct.pack("<H", v & 0xFFFF)


def u32(v):
    return struct.pack("<I", v & 0xFFFFFFFF)


def uniform(v, lo, hi):
    """Reader::uniform: 16 bits mapped onto [lo, hi]."""
    t = (v - lo) / (hi - lo)
    return u16(max(0, min(65535, round(t * 65535))))


def value(v, lo, hi):
    """Reader::value with a selector < 224: the uniform path."""
    return u8(0) + uniform(v, lo, hi)


def special(k):
    """Reader::value selector for special value k (0 NaN, 1 +inf, 2 -inf, 3 +huge, ...)."""
    return u8(224 + k)


# ---- CAN message set (protocols/message_set.hpp) -------------------------------------------
def crc8_j1850(data_id, payload):
    crc = 0xFF
    for b in [data_id & 0xFF, data_id >> 8] + list(payload[1:]):
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


# name: (index, id, fd, len, data_id, [(start, bits, signed, factor)])
MESSAGES = {
    "MissionControl": (0, 0x010, False, 8, 0x5510, [(16, 8, 0, 1), (24, 8, 0, 1), (32, 8, 0, 1)]),
    "MissionConfigure": (1, 0x011, True, 24, 0x5511,
                         [(16, 8, 0, 1), (24, 8, 0, 1), (32, 8, 0, 1), (48, 32, 1, 0.01),
                          (80, 32, 1, 0.01), (112, 16, 0, 0.01), (128, 16, 0, 0.01),
                          (144, 16, 0, 0.001), (160, 16, 0, 0.01)]),
    "MissionReply": (2, 0x018, False, 8, 0x5518,
                     [(16, 8, 0, 1), (24, 8, 0, 1), (32, 8, 0, 1), (40, 8, 0, 1), (48, 8, 0, 1),
                      (56, 8, 0, 1)]),
    "Setpoints": (3, 0x020, False, 8, 0x5520, [(16, 16, 1, 0.001), (32, 16, 1, 0.0001),
                                               (48, 16, 0, 0.01)]),
    "ServoCommand": (4, 0x030, False, 8, 0x5530, [(16, 16, 1, 0.0001), (32, 16, 1, 0.0001),
                                                  (48, 16, 0, 0.0001)]),
    "ServoStatus": (5, 0x031, False, 8, 0x5531, [(16, 16, 1, 0.0001), (32, 8, 0, 1), (40, 1, 0, 1)]),
    "SonarBeam": (6, 0x040, True, 16, 0x5540, [(16, 16, 1, 0.0001), (32, 16, 0, 0.001),
                                               (48, 1, 0, 1), (56, 8, 0, 1), (64, 64, 0, 1)]),
    "NavState": (7, 0x050, True, 32, 0x5550,
                 [(16, 32, 1, 0.01), (48, 32, 1, 0.01), (80, 16, 1, 0.01), (96, 16, 1, 0.0001),
                  (112, 16, 1, 0.0001), (128, 16, 1, 0.0001), (144, 16, 1, 0.001), (160, 1, 0, 1),
                  (192, 64, 0, 1)]),
    "Heartbeat": (8, 0x060, True, 32, 0x5560,
                  [(16, 8, 0, 1), (32, 32, 0, 1), (64, 32, 0, 1), (96, 32, 0, 1), (128, 32, 0, 1),
                   (160, 16, 0, 1), (176, 16, 0, 1), (192, 16, 0, 1), (208, 16, 0, 1),
                   (224, 16, 0, 1)]),
    "Telemetry": (9, 0x070, True, 16, 0x5570,
                  [(16, 32, 1, 0.01), (48, 32, 1, 0.01), (80, 8, 0, 1), (88, 8, 0, 1),
                   (96, 16, 0, 0.0001), (112, 16, 0, 1)]),
}


def encode(name, values, counter):
    idx, mid, fd, length, data_id, sigs = MESSAGES[name]
    buf = bytearray(length)
    for (start, bits, signed, factor), v in zip(sigs, values):
        raw = int(v) if bits == 64 else int(round(v / factor))
        if signed and raw < 0:
            raw += 1 << bits
        for i in range(bits):
            if (raw >> i) & 1:
                buf[(start + i) // 8] |= 1 << ((start + i) % 8)
    buf[1] = counter & 0x0F
    buf[0] = crc8_j1850(data_id, buf)
    return buf


SAMPLE = {
    "MissionControl": [1, 1, 7],
    "MissionConfigure": [1, 3, 1, -20.0, -20.0, 40.0, 40.0, 0.5, 5.0],
    "MissionReply": [1, 3, 0, 0, 0, 1],
    "Setpoints": [0.3, 1.25, 5.0],
    "ServoCommand": [-1.0472, 1.0472, 0.0314],
    "ServoStatus": [0.5, 0, 1],
    "SonarBeam": [0.25, 7.5, 1, 200, 123456789],
    "NavState": [-15.0, 2.5, 5.0, 0.75, 0.01, -0.02, 0.3, 1, 123456000],
    "Heartbeat": [2, 0, 60000, 1234, 5, 1, 0, 0, 0, 0],
    "Telemetry": [3.5, -4.25, 1, 3, 0.33, 17],
}


def frame_record(name, payload, dt_ms=10, fix=0, raw_format=False):
    idx, mid, fd, length, _, _ = MESSAGES[name]
    flags = 0x08 | (idx << 4)
    if fd:
        flags |= 0x02 | 0x04  # FD with bit-rate switch (used when bit 7 asks for raw format)
    if raw_format:
        flags |= 0x80
    return u8(flags) + u8(len(payload)) + u8(dt_ms) + u8(fix) + bytes(payload)


def raw_record(can_id, payload, extended=False, fd=False, dt_ms=10):
    flags = (1 if extended else 0) | (2 if fd else 0)
    return u8(flags) + u32(can_id) + u8(len(payload)) + u8(dt_ms) + u8(0) + bytes(payload)


def frames_seeds():
    mode = u8(0)
    allmsgs = b"".join(frame_record(n, encode(n, SAMPLE[n], 0)) for n in MESSAGES)
    write("frames", "all_messages_valid", mode + allmsgs)
    for n in MESSAGES:
        # A stream: counters 0..5 in order, one repeated, one jump, then a timeout gap.
        recs = [frame_record(n, encode(n, SAMPLE[n], c)) for c in range(6)]
        recs.append(frame_record(n, encode(n, SAMPLE[n], 5)))               # replay
        recs.append(frame_record(n, encode(n, SAMPLE[n], 9)))               # jump
        recs.append(frame_record(n, encode(n, SAMPLE[n], 10), dt_ms=250))   # long gap
        recs.append(frame_record(n, encode(n, SAMPLE[n], 10), dt_ms=250))
        bad = encode(n, SAMPLE[n], 11)
        bad[0] ^= 0x5A
        recs.append(frame_record(n, bad))                                   # bad CRC
        write("frames", "stream_" + n, mode + b"".join(recs))
    # Wrong length / format / identifier, and out-of-range signals with a fixed CRC.
    nav = encode("NavState", SAMPLE["NavState"], 1)
    write("frames", "wrong_length", mode + frame_record("NavState", nav[:16], fix=0))
    write("frames", "wrong_format",
          mode + frame_record("Setpoints", encode("Setpoints", SAMPLE["Setpoints"], 0),
                              raw_format=True) +
          raw_record(0x020, encode("Setpoints", SAMPLE["Setpoints"], 1), extended=True))
    write("frames", "unknown_ids", mode + raw_record(0x7FF, bytes(8)) +
          raw_record(0x1FFFFFFF, bytes(64), extended=True, fd=True) + raw_record(0x055, bytes(3)))
    write("frames", "out_of_range_fixed_crc",
          mode + frame_record("MissionControl", bytes([0, 0, 1, 9, 0, 0, 0, 0]), fix=1) +
          frame_record("ServoStatus", bytes([0, 0, 0xFF, 0x7F, 0, 0xFE, 0, 0]), fix=1))
    # The bit-field primitives and the free E2E checker.
    write("frames", "bitfields", u8(0xB1) + bytes(range(64)) + u8(8) + u16(13) + u8(17) +
          struct.pack("<Q", 0x0123456789ABCDEF))
    write("frames", "bitfields_64", u8(0xB1) + bytes(64) + u8(64) + u16(448) + u8(64) +
          struct.pack("<Q", 0xFFFFFFFFFFFFFFFF))
    e2e = u8(0xE2) + struct.pack("<Q", 300000) + u32(1000)
    for i in range(20):
        e2e += u8([0, 3, 6, 9, 2, 0x80 | 2][i % 6] + (i // 6) * 3) + u16(1000)
    write("frames", "e2e_checker", e2e)


# ---- fuzz_commands --------------------------------------------------------------------------
def world_code(beams, with_range):
    for c in range(256):
        if c % 12 in (0, 1) and (c >> 4) % 4 == beams and bool(c & 0x80) == with_range:
            return c
    raise ValueError


def op_code(kind, high_bit=False):
    for c in range(256):
        if c % 12 == kind and bool(c & 0x80) == high_bit:
            return c
    raise ValueError


def world_step(beams=2, range_m=None):
    if range_m is None:
        return u8(world_code(beams, False))
    return u8(world_code(beams, True)) + uniform(range_m, 0.0, 25.0)


# Box ranges of a configure (fuzz_commands.cpp): small boxes, wide ones for op codes >= 0xE0.
SMALL_BOX_MAX_M, SMALL_BOX_MIN_RES_M = 24.0, 0.5
WIDE_BOX_MAX_M, WIDE_BOX_MIN_RES_M = 100.0, 0.2


def configure_code(wide):
    for c in range(256):
        if c % 12 == 2 and ((c & 0xE0) == 0xE0) == wide:
            return c
    raise ValueError


def configure(origin=(-12.0, -12.0), size=(24.0, 24.0), res=0.5, depth=5.0, left=False, seq=1):
    wide = max(size) > SMALL_BOX_MAX_M or res < SMALL_BOX_MIN_RES_M
    max_size = WIDE_BOX_MAX_M if wide else SMALL_BOX_MAX_M
    min_res = WIDE_BOX_MIN_RES_M if wide else SMALL_BOX_MIN_RES_M
    return (u8(configure_code(wide)) + u8(seq) + u8(1 if left else 0) +
            value(origin[0], -100, 100) + value(origin[1], -100, 100) +
            value(size[0], 1, max_size) + value(size[1], 1, max_size) +
            value(res, min_res, 2.0) + value(depth, 0.0, 40.0))


def control(cmd, seq=2):
    # 1 start, 2 pause, 3 resume, 4 abort, 5 outside the enum
    return u8(op_code(3)) + u8(cmd - 1) + u8(seq)


def commands_seeds():
    cmode = 2 | (3 << 2) | (1 << 4)  # 30 iterations/tick, 121 frames/tick, 11 beams/tick
    warm = b"".join(world_step(2) for _ in range(12))
    # Two round structures ahead of the vehicle for the peer's sonar (beams without a range
    # given then return the range to them).
    scene = (u8(op_code(11)) + value(6.0, -40, 40) + value(0.0, -40, 40) + value(2.0, 0, 10) +
             u8(op_code(11)) + value(-4.0, -40, 40) + value(9.0, -40, 40) + value(1.5, 0, 10))
    mission = scene + warm + configure() + world_step(2) + control(1)
    explore = b"".join(world_step(3) for _ in range(230))  # scan turn, then driving

    def steps(n):
        return world_step(3) * n
    write("commands", "nominal_mission", u8(cmode) + mission + explore)
    write("commands", "pause_resume_abort",
          u8(cmode) + mission + steps(6) + control(2, 3) + world_step(2) * 5 + control(3, 4) +
          world_step(3, 6.0) * 10 + control(4, 5) + world_step(2) * 3)
    forged = b""
    forged += u8(op_code(4)) + u8(0) + u8(9) + u8(3)                  # wrong sender: abort
    forged += u8(op_code(4, True)) + u8(0) + u8(42) + configure()[1:]  # wrong sender: configure
    forged += u8(op_code(4)) + u8(1) + u8(3) + u8(2) + u8(0x55)       # bad CRC
    forged += u8(op_code(4)) + u8(2)                                  # replay of the last
    write("commands", "forged_commands", u8(cmode) + mission + steps(3) + forged +
          world_step(3, 8.0) * 10)
    dropout = mission + steps(3) + u8(op_code(10)) + u16(2500) + world_step(2) * 20
    write("commands", "nav_sonar_dropout", u8(cmode) + dropout)
    busdown = mission + steps(3) + u8(op_code(9)) + world_step(2) * 5 + u8(op_code(9)) + \
        world_step(2) * 20
    write("commands", "bus_down_up", u8(cmode) + busdown)
    bad = (configure(size=(60.0, 60.0), res=0.2) + configure(size=(100.0, 100.0), res=0.2) +
           configure(depth=0.0) +
           configure(res=0.2, size=(1.0, 60.0)) + control(5) + control(3))
    write("commands", "refused_commands", u8(cmode) + warm + bad)
    # Raw frames from the table with the CRC made right, and garbage ids.
    raw = b""
    for idx, length in enumerate([8, 24, 8, 8, 8, 8, 16, 32, 32, 16]):
        raw += u8(op_code(5)) + u8(1 | (idx << 1) | 0x80) + bytes(length)
    raw += u8(op_code(5)) + u8(0) + u16(0x123) + u8(8) + bytes(8)
    write("commands", "raw_frames", u8(cmode) + mission + raw + steps(3))
    # Fuzzed navigation, beams and servo status.
    nav = (u8(op_code(6)) + u16(1200) + value(-10, -120, 120) + value(3, -120, 120) +
           value(5, -5, 50) + value(0.5, -3.2, 3.2) + value(0, -0.5, 0.5) + value(0, -0.5, 0.5) +
           value(0.2, -1, 2))
    navinv = (u8(op_code(6, True)) + u16(1000) + value(0, -120, 120) + value(0, -120, 120) +
              value(5, -5, 50) + value(0, -3.2, 3.2) + value(0, -0.5, 0.5) +
              value(0, -0.5, 0.5) + value(0, -1, 2))
    beam = u8(op_code(7)) + u16(10) + value(0.1, -3.2, 3.2) + u8(1) + value(7.0, 0, 30)
    servo = u8(op_code(8)) + value(0.3, -3.2, 3.2) + u8(1)
    write("commands", "sensor_values", u8(cmode) + mission + (nav + beam) * 5 + navinv + servo +
          world_step(2) * 20)


# ---- fuzz_executive -------------------------------------------------------------------------
# The commands seeds drive it as well (their op 11 bytes become core scripts); these add
# missions whose scripted core answers plausibly, then with garbage, then completes.
def core_plausible(surge, heading, phase, target_fraction=None, done=1, total=2):
    # mode 0: surge, heading, sector, phase, has_target, target fractions, target heading, counts
    has_target = target_fraction is not None
    fn, fe = target_fraction if has_target else (0.5, 0.5)
    return (u8(op_code(11)) + u8(0) + uniform(surge, 0.0, 0.6) + uniform(heading, -3.2, 3.2) +
            uniform(0.0, -3.2, 3.2) + u8(phase) + u8(1 if has_target else 0) +
            uniform(fn, 0.0, 1.0) + uniform(fe, 0.0, 1.0) + uniform(heading, -3.2, 3.2) +
            u8(total) + u8(done) + u8(3))


def core_special(k):
    # mode 1: every field the same special value k (0 NaN, 1 +inf, 3 huge, ...)
    return (u8(op_code(11)) + u8(1) + special(k) * 4 + u8(2) + u8(1) + special(k) * 3 +
            u16(3) + u16(9) + u16(1))


def core_refuses(error, honest=False):
    # mode 3: refuse configures with ExplorerError 1 + error % 6, or answer honestly again
    return u8(op_code(11)) + u8(3) + u8(0 if honest else 200) + u8(error) + u8(0)


def executive_seeds():
    d = os.path.join(CORPUS, "commands")
    for name in sorted(os.listdir(d)):
        if not name.startswith("regression_"):
            with open(os.path.join(d, name), "rb") as f:
                write("executive", "commands_" + name, f.read())
    cmode = 3 | (1 << 2) | (1 << 4)  # 200 iterations/tick, 41 frames/tick, 11 beams/tick
    warm = b"".join(world_step(2) for _ in range(12))
    mission = warm + configure() + world_step(2) + control(1)
    fly = core_plausible(0.3, 1.0, 2, (0.7, 0.4)) + world_step(3) * 20
    write("executive", "scripted_mission",
          u8(cmode) + mission + fly + core_plausible(0.2, -2.0, 2, (2.0, 0.5)) +
          world_step(2) * 5 + core_plausible(0.0, 0.0, 3, None, 2, 2) + world_step(2) * 5)
    write("executive", "garbage_outputs",
          u8(cmode) + mission + fly + core_special(0) + world_step(2) * 3 + core_special(1) +
          world_step(2) * 3 + core_special(3) + world_step(2) * 3 + fly)
    write("executive", "refused_configure",
          u8(cmode) + warm + core_refuses(0) + configure() + world_step(2) * 3 + control(1) +
          core_refuses(0, honest=True) + configure(seq=3) + world_step(2) * 3 + control(1, 4) + fly)
    write("executive", "pause_during_flight",
          u8(cmode) + mission + fly + control(2, 3) + world_step(2) * 5 + control(3, 4) + fly +
          u8(op_code(10)) + u16(2500) + world_step(2) * 10 + control(4, 5))


# ---- fuzz_config ----------------------------------------------------------------------------
SAMPLE_CONFIG = """# uvp-fw configuration (firmware/exec/RUNNING.md)
commander_id = 1                # only mission commands from this sender are obeyed
control_period_ms = 100
nav_timeout_ms = 300            # >= 2 control periods
sonar_timeout_ms = 2000
servo_status_timeout_ms = 500
servo_stall_timeout_ms = 1500   # > servo_status_timeout_ms
planner_iterations_per_tick = 200
rx_frames_per_tick = 256
beams_per_tick = 32
heartbeat_period_ms = 500       # <= 1000 (>= 1 Hz)
rt_priority = 80                # SCHED_FIFO; 0 = normal scheduling
lock_memory = true
max_speed_mps = 0.4
max_depth_m = 30
"""


def config_seeds():
    write("config", "sample_config", SAMPLE_CONFIG.encode())
    write("config", "all_keys", (
        "commander_id=7\ncontrol_period_ms=50\nnav_timeout_ms=200\nsonar_timeout_ms=1000\n"
        "servo_status_timeout_ms=400\nservo_stall_timeout_ms=1200\n"
        "servo_min_recommand_interval_ms=1500\nservo_recommand_threshold_deg=7.5\n"
        "planner_iterations_per_tick=100\nrx_frames_per_tick=128\nbeams_per_tick=16\n"
        "heartbeat_period_ms=250\ntelemetry_period_ms=2000\nrt_priority=0\nlock_memory=0\n"
        "max_speed_mps=0.75\nmax_yaw_rate_deg_s=25\nvehicle_radius_m=1.2\nmax_depth_m=100\n"
        "sonar_min_range_m=0.3\nsonar_max_range_m=30\nsonar_step_deg=0.9\n"
        "sonar_sector_deg=360\ncamera_hfov_deg=90\ncamera_min_range_m=0.2\n"
        "camera_max_range_m=8\nseed=12345\n").encode())
    write("config", "errors", b"commander_id = 1\ncommander_id = 2\nbogus = 3\n = 4\nx\n"
          b"max_speed_mps = 1e3\nlock_memory = yes\nnav_timeout_ms = -5\n")
    write("config", "crlf_tabs", b"\tcommander_id\t=\t3\r\nmax_speed_mps = .5 # c\r\n\r\n#x\r\n")
    write("config", "inconsistent", b"servo_status_timeout_ms = 2000\nservo_stall_timeout_ms = 1000\n")
    write("config", "cmdline_can_config", b"--can\x00vcan0\x00--config\x00/etc/uvp/fw.conf")
    write("config", "cmdline_self_check", b"--self-check\x00--ticks\x00100\x00--time-scale\x0010")
    write("config", "cmdline_errors", b"--can\x00this-name-is-too-long\x00--help\x00-h\x00--can")
    write("config", "cmdline_dup", b"--can\x00can0\x00--can\x00can1\x00--bogus")


# ---- fuzz_world -----------------------------------------------------------------------------
def world_seeds():
    wdir = os.path.join(ROOT, "..", "shared", "worlds")
    if not os.path.isdir(wdir):
        wdir = "/work/shared/worlds"
    for f in sorted(os.listdir(wdir)):
        if f.endswith(".yaml"):
            with open(os.path.join(wdir, f), "rb") as src:
                write("world", f, src.read())
    write("world", "minimal.yaml", b"""version: 1
name: minimal
area: {origin: [0, 0], size: [10, 10], resolution: 1}
depth: 2
start: {north: 1, east: 1, yaw: 0}
camera: left
structures: []
""")
    write("world", "bad_values.yaml", b"""version: 1
name: bad
area: {origin: [0, 0], size: [-10, .inf], resolution: .nan}
depth: 2
start: {north: 100, east: 1, yaw: 0}
camera: up
structures:
  - name: a
    polygon: [[0, 0], [1, 1], [0, 1], [1, 0]]
sonar: {min_range: 5, max_range: 1}
extra_key: 1
""")


# ---- fuzz_beams -----------------------------------------------------------------------------
def pose(north, east, depth=1.5, yaw=0.0, roll=0.0, pitch=0.0, t=1000):
    return (u32(t) + value(north, -20.0, 20.0) + value(east, -20.0, 20.0) +
            value(depth, 0.0, 3.0) + value(yaw, -7, 7) + value(roll, -0.25, 0.25) +
            value(pitch, -0.25, 0.25) + value(0.2, -1, 1))


def beams_seeds():
    # 40 x 40 cells of 0.5 m from (-10, -10): poses are drawn in [-20, 30] around it.
    head = u8(0) + u8(39) + u8(39) + uniform(0.5, 0.05, 2.0) + uniform(-10, -200, 200) + \
        uniform(-10, -200, 200) + u8(0)
    ops = b""
    for i in range(24):
        bearing = -1.0 + i * (2.0 / 24)
        ops += u8(2) + pose(0.0, 0.0, yaw=0.3 * (i % 3)) + value(bearing, -3.5, 3.5) + \
            value(6.0 + (i % 4), 0.0, 24.0) + u8(200)
    ops += u8(0) + pose(0.0, 0.0) + value(0.0, -3.5, 3.5) + value(0.0, 0.0, 24.0) + u8(0)
    cams = u8(1) + pose(0.0, 3.0, yaw=-1.5) + u8(3) + pose(0.0, -3.0, yaw=1.5)
    write("beams", "sweep_and_camera", head + ops + cams)
    # Repeated hits on one cell (confirmed surface), then beams through and beyond it.
    rep = b""
    for _ in range(6):
        rep += u8(2) + pose(0.0, 0.0) + value(0.0, -3.5, 3.5) + value(5.0, 0.0, 24.0) + u8(255)
    for _ in range(3):
        rep += u8(2) + pose(0.0, 0.0) + value(0.0, -3.5, 3.5) + value(9.0, 0.0, 24.0) + u8(100)
        rep += u8(0) + pose(0.0, 0.0) + value(0.0, -3.5, 3.5) + value(0.0, 0.0, 24.0) + u8(0)
    write("beams", "confirmed_surface", head + rep + u8(5) + pose(0.0, 2.0, yaw=-1.6) +
          value(1.0, 0, 3.5) + value(0.2, -1, 3) + value(6.0, 0, 12))
    # Special values: NaN pose, infinite range, huge bearing, deep roll.
    sp = u8(2) + u32(0) + special(0) + value(0, -20, 30) + value(1.5, 0, 3) + value(0, -7, 7) + \
        value(0, -.25, .25) + value(0, -.25, .25) + value(0, -1, 1) + value(0, -3.5, 3.5) + \
        special(1) + u8(0)
    sp += u8(2) + pose(0.0, 0.0) + special(3) + value(5, 0, 24) + u8(1)
    sp += u8(2) + pose(0.0, 0.0, roll=0.25) + value(0, -3.5, 3.5) + value(5, 0, 24) + u8(1)
    sp += u8(2) + pose(1e3, 0.0) + value(0, -3.5, 3.5) + special(9) + u8(1)
    write("beams", "special_values", head + sp)
    # A thin grid at the side capacity, and an origin far away.
    thin = u8(1) + u8(0) + u8(0) + u16(1023) + u8(3) + uniform(0.5, 0.05, 2.0) + \
        uniform(-10, -200, 200) + uniform(-10, -200, 200) + u8(0)
    write("beams", "thin_grid", thin + ops[:200])
    far = u8(4) + u8(20) + u8(20) + uniform(1.0, 0.05, 2.0) + u16(0) + u16(0) + \
        special(9) + special(10) + u8(0)
    write("beams", "far_origin", far + ops[:120])


# ---- fuzz_planner ---------------------------------------------------------------------------
def planner_seeds():
    def head(cn, ce, res, origin, fill):
        return (u8(cn - 1) + u8(ce - 1) + uniform(res, 0.1, 2.0) + uniform(origin[0], -100, 100) +
                uniform(origin[1], -100, 100) + u8(fill))

    def rect(n0, e0, h, w, label):  # label 0 unseen 1 empty 2 occupied 3 viewed
        return u8(n0) + u8(e0) + u8(h - 1) + u8(w - 1) + u8(label)

    def point(n, e, lo, size):
        return value(n, lo[0] - 1, lo[0] + size[0] + 1) + value(e, lo[1] - 1, lo[1] + size[1] + 1)

    o = (-20.0, -20.0)
    size = (40 * 0.5, 40 * 0.5)
    # A wall across the middle with a gap: plan around it, iterate, change the map, re-plan.
    m = head(40, 40, 0.5, o, 3) + rect(18, 0, 4, 16, 2) + rect(18, 22, 4, 16, 2) + \
        rect(0, 0, 16, 16, 1)
    ops = u8(0) + u8(127) + u8(0) + u8(127) + u8(2) + rect(18, 16, 4, 6, 2) + u8(0) + u8(127) + \
        u8(3 | 0x80) + u8(0) + u8(100)
    write("planner", "wall_with_gap", m + point(-17, -10, o, size) + point(-3, -10, o, size) +
          u32(7) + ops)
    # Random-looking bitmap map with risk and planner parameters given.
    bm = head(24, 24, 0.5, o, 0x75)  # bitmap, risk and planner parameters, no rectangles
    bits = bytes(((i * 37) & 0xFF) & 0x22 for i in range(24 * 24 // 4))
    params = value(10, 0, 50) + value(3, 0, 6) + value(0.4, 0, 2) + value(2, 0, 10) + \
        value(0.1, 0, 1) + value(0.05, 0, 1) + value(1.1, 1, 3) + value(0.3, 0, 1) + \
        value(2, 0, 4) + u8(1) + u8(0)
    sz = (24 * 0.5, 24 * 0.5)
    write("planner", "bitmap_params", bm + bits + params + point(-19.5, -19.5, o, sz) +
          point(-9, -9, o, sz) + u32(3) + u8(0) + u8(127) + u8(1) + u8(127))
    # Start equal to goal, a goal inside an obstacle, NaN start.
    small = head(10, 10, 1.0, (0, 0), 1) + rect(4, 4, 2, 2, 2)
    write("planner", "start_is_goal", small + point(1, 1, (0, 0), (10, 10)) +
          point(1, 1, (0, 0), (10, 10)) + u32(1) + u8(0) + u8(20))
    write("planner", "goal_blocked", small + point(5, 5, (0, 0), (10, 10)) +
          point(1, 1, (0, 0), (10, 10)) + u32(1))
    write("planner", "nan_start", small + point(8, 8, (0, 0), (10, 10)) + special(0) +
          value(1, -1, 11) + u32(1))
    write("planner", "one_cell_corridor", head(64, 3, 0.5, o, 2) + rect(0, 0, 64, 1, 2) +
          rect(0, 2, 64, 1, 2) + point(-19.7, -19.25, o, (32, 1.5)) +
          point(11.7, -19.25, o, (32, 1.5)) + u32(5) + u8(0) + u8(127) + u8(0) + u8(127))


if __name__ == "__main__":
    frames_seeds()
    commands_seeds()
    executive_seeds()
    config_seeds()
    world_seeds()
    beams_seeds()
    planner_seeds()
