#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/), so the seeds are reproducible and say
what they are. Run: tools/fuzz/make_seeds.py [ROOT]. The formats are those the targets read (tests/fuzz/*.cpp)."""
import json
import pathlib
import struct
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2])
corpus = root / "tests" / "fuzz" / "corpus"
spec = json.loads((root / "protocol" / "softjoint.json").read_text())
COMMAND_BITS = 5


def write(target, name, data):
    d = corpus / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


# ---- can_codec: 11-byte records (id LE16, dlc, 8 data bytes) ----
def record(frame_id, data, dlc=8):
    return struct.pack("<HB", frame_id, dlc) + bytes(data).ljust(8, b"\0")[:8]


for msg in spec["messages"]:
    cmd = msg["command"]
    recs = [record((node << COMMAND_BITS) | cmd, payload)
            for node in (1, 7) for payload in (b"\0" * 8, b"\xff" * 8, b"\x01\x02\x03\x04\x05\x06\x07\x08")]
    write("can_codec", f"msg_{msg['name']}", b"".join(recs))
write("can_codec", "defect4_telemetry_rail", record(0x027, bytes.fromhex("E803FF7F0000002C")))
write("can_codec", "valve_floats", record((1 << COMMAND_BITS) | 16, struct.pack("<ff", 0.5, -1.0)))
write("can_codec", "bad_headers", record(0x7FF, b"\0") + record(0x000, b"\0") + record(0x027, b"", dlc=3) +
      record(0x027, b"", dlc=15))

# ---- slcan: a byte stream of lines ----
lines = [b"t0278E803FF7F0000002C\r", b"t0270\r", b"t7ff8ffffffffffffffff\r", b"t1238deadbeefcafef00d\r",
         b"O\r", b"C\r", b"S6\r", b"V\r", b"N\r", b"F\r", b"\r", b"\a", b"T1234567881122334455667788\r",
         b"r1230\r", b"t12391122334455667788\r", b"t12\r", b"t0278E803FF7F0000002C\r\n",
         b"t" + b"0" * 40 + b"\r"]
for i, line in enumerate(lines):
    write("slcan", f"line_{i:02d}", line)
write("slcan", "stream", b"".join(lines))

# ---- param_files: selector byte + text ----
params = root / "sim_host" / "params"
write("param_files", "controller_tuned", b"\x00" + (params / "controller_tuned.ini").read_bytes())
write("param_files", "controller_identified", b"\x00" + (params / "controller_identified.ini").read_bytes())
write("param_files", "plant_nominal", b"\x01" + (params / "plant_nominal.ini").read_bytes())
for i, fault in enumerate([b"valve_stuck 0 2.0 1.5 0.4", b"sensor_drift 0 3.0 100 1000000", b"sensor_nan 3 1 1 0",
                           b"burst_bladder 1 0.5 2 3", b"valve_leak 0 inf 1 0.2"]):
    write("param_files", f"fault_{i}", b"\x02" + fault)
for i, o in enumerate([b"pid.kp_per_kPa=1e39", b"mpc_period_ticks = 4", b"mpc_model=paper", b"mpc.warm_start=true",
                       b"stiffness.pressure_min_kPa=20", b"filter.max_step_s=1e-50"]):
    write("param_files", f"override_{i}", b"\x03" + o)

# ---- joint_node: operations (fuzz_joint_node.cpp, Harness::step) ----
TABLE = [p["name"] for p in spec["params"]]
LIMITS = {p["name"]: (p["min"], p["max"]) for p in spec["params"]}


def value(v, lo, hi):
    return bytes([8]) + struct.pack("<H", round((v - lo) / (hi - lo) * 65535))


def ticks(n32=1):
    return bytes([7, (7 << 5) | 7]) * n32  # bursts of 32 ticks, 1 ms apart, with samples


def arm(action=1):
    return bytes([0, 0, action])


def mode(m):
    return bytes([0, 1, m])


def setpoint(theta, ps):
    return bytes([0, 2]) + value(theta, -3.1416, 3.1416) + value(ps, 0, 300)


def direct(p0, p1):
    return bytes([0, 3]) + value(p0, 0, 300) + value(p1, 0, 300)


def param_set(name, v):
    lo, hi = LIMITS[name]
    return bytes([0, 7, 1, TABLE.index(name)]) + value(v, lo, hi)


def heartbeat():
    return bytes([0, 4])


start = ticks(1)
write("joint_node", "mpc4_run", start + arm() + mode(2) + setpoint(0.5, 40) + ticks(8) + heartbeat() + ticks(8))
write("joint_node", "mpc2_run", start + arm() + mode(3) + setpoint(-0.5, 40) + ticks(8))
write("joint_node", "defect1_direct_then_lower_limit",
      start + direct(130, 130) + param_set("pressure_max_kPa", 66) + arm() + mode(4) + ticks(8))
write("joint_node", "defect2_goal_then_lower_limit",
      start + setpoint(1.2, 40) + param_set("theta_max_rad", 0.011) + arm() + mode(3) + ticks(8))
write("joint_node", "defect3_step_back",
      start + arm() + mode(4) + direct(40, 40) + ticks(4) + bytes([7, 1]) + ticks(4))
write("joint_node", "defect6_pressure_min", start + param_set("pressure_min_kPa", 20) + arm() + mode(2) + ticks(4))
write("joint_node", "fault_and_reset",
      start + arm() + mode(1) + ticks(2) + bytes([0, 5]) + ticks(1) + arm(2) + ticks(1) + arm() + ticks(1))
write("joint_node", "silent_operator", start + arm() + mode(4) + direct(50, 50) + bytes([5, 2, 0]) + ticks(20))
write("joint_node", "sensor_garbage", start + arm() + mode(1) + bytes([4, 0, 0, 0, 0, 0, 0, 0]) + ticks(1))
write("joint_node", "params_armed", start + arm() + param_set("pid_kp", 5) + param_set("node_id", 3) + ticks(1))
