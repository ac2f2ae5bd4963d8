#!/usr/bin/python3
"""The operator CLI (tools/ctl) against a fake joint on python-can's virtual bus, in one process (or, with
--interface socketcan --channel vcan0, over SocketCAN: two sockets on one vcan).

The fake joint answers as the protocol says a joint must: heartbeats, arm/disarm, mode, setpoints, parameter get/set
with the table's limits and the armed rule, the version query, and telemetry. It is deliberately small; it checks
the CLI's side of the conversation, not the firmware's state machine. The CLI's Python encoding is also checked
against the C++ codec through softjoint_frame_text.
"""
import argparse
import contextlib
import csv
import io
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import can

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "ctl"))
import ctl  # noqa: E402
import logs  # noqa: E402
from sjproto import PSI_TO_KPA, Protocol, ProtocolError  # noqa: E402

ARGS = None
NODE = 5


class FakeJoint(threading.Thread):
    def __init__(self, interface, channel, protocol, period_s=0.02):
        super().__init__(daemon=True)
        self.p = protocol
        self.bus = can.Bus(interface=interface, channel=channel)
        self.period_s = period_s
        self.stop_event = threading.Event()
        self.state = "idle"
        self.mode = "vent"
        self.theta = 0.0
        self.goal = 0.0
        self.stiffness_kpa = 0.0
        self.received = []
        self.params = {q["id"]: float(q["default"]) for q in protocol.spec["params"]}
        self.counter = 0

    def send(self, name, **values):
        ident, data = self.p.encode(name, NODE, **values)
        self.bus.send(can.Message(arbitration_id=ident, data=data, is_extended_id=False))

    def ack(self, name, detail, reason="accepted"):
        self.send("command_ack", command=self.p.command_of(name), detail=detail, accepted=int(reason == "accepted"),
                  reason=reason, counter=0)

    def handle(self, name, values, data):
        self.received.append((name, values))
        if name in ("emergency_stop", "arm_request", "setpoint", "direct_pressure"):
            self.ack(name, data[0])
        if name == "arm_request":
            action = self.p.enum_name("ArmAction", int(values["action"]))
            self.state = {"arm": "armed", "disarm": "idle", "clear_faults": "idle"}[action]
        elif name == "set_mode":
            if self.state == "idle":
                self.ack(name, data[0], "not_armed")
                return
            self.ack(name, data[0])
            self.mode = self.p.enum_name("ControlMode", int(values["mode"]))
        elif name == "setpoint":
            self.goal = values["theta_goal_rad"]
            self.stiffness_kpa = values["stiffness_pressure_kPa"]
        elif name == "version_request":
            major, minor = (int(x) for x in self.p.version.split("."))
            self.send("version_reply", protocol_major=major, protocol_minor=minor, firmware_major=0,
                      firmware_minor=1, firmware_patch=0, param_schema=self.p.spec["param_schema_version"])
        elif name == "param_request":
            pid = int(values["param_id"])
            info = self.p.params_by_id.get(pid)
            status = "ok"
            if info is None:
                status = "unknown_id"
            elif self.p.enum_name("ParamOp", int(values["op"])) == "set":
                v = values["value"]
                if info.get("read_only"):
                    status = "read_only"
                elif self.state != "idle":
                    status = "busy_armed"
                elif not info["min"] <= v <= info["max"]:
                    status = "out_of_range"
                elif info["type"] != "float32" and v != int(v):
                    status = "not_integer"
                else:
                    self.params[pid] = v
            self.send("param_response", op=int(values["op"]), param_id=pid, status=status,
                      value=self.params.get(pid, 0.0))
            self.ack(name, data[0], {"ok": "accepted", "unknown_id": "unknown_param", "busy_armed": "armed"}.get(
                status, status))

    def run(self):
        next_tx = time.monotonic()
        while not self.stop_event.is_set():
            msg = self.bus.recv(timeout=0.005)
            if msg is not None:
                decoded = self.p.decode(msg.arbitration_id, bytes(msg.data))
                if decoded and decoded[1] == NODE:
                    self.handle(decoded[0], decoded[2], bytes(msg.data))
            if time.monotonic() >= next_tx:
                next_tx += self.period_s
                self.counter = (self.counter + 1) % 256
                self.send("heartbeat", state=self.state, mode=self.mode, error_bits=0, loop_overrun=0,
                          counter=self.counter)
                if self.state == "armed":
                    self.theta += 0.2 * (self.goal - self.theta)
                self.send("telemetry_state", theta_rad=self.theta, thetadot_rad_per_s=0.0,
                          pressure_0_kPa=self.stiffness_kpa, pressure_1_kPa=self.stiffness_kpa + 10.0)
                self.send("telemetry_control", pressure_d0_kPa=self.stiffness_kpa, pressure_d1_kPa=20.0,
                          mpc_status="solved", mpc_iterations=7, solve_time_s=0.000250)
        self.bus.shutdown()


class CtlTest(unittest.TestCase):
    def setUp(self):
        self.p = Protocol()
        self.interface = ARGS.interface
        self.channel = ARGS.channel or f"ctl_test_{id(self)}"  # virtual: a fresh bus per test
        self.joint = FakeJoint(self.interface, self.channel, self.p)
        self.joint.start()
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.joint.stop_event.set()
        self.joint.join(timeout=5)
        self.tmp.cleanup()

    def ctl(self, *argv):
        out = io.StringIO()
        err = io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = ctl.main(["--interface", self.interface, "--channel", self.channel, "--node", str(NODE), *argv])
        return rc, out.getvalue(), err.getvalue()

    def test_arm_set_angle_and_disarm(self):
        rc, out, _ = self.ctl("arm")
        self.assertEqual(rc, 0)
        self.assertIn("state=armed", out)
        rc, out, _ = self.ctl("mode", "mpc")
        self.assertEqual(rc, 0)
        self.assertIn("mode=mpc", out)
        rc, _, _ = self.ctl("set", "--angle-deg", "30", "--stiffness-psig", "10")
        self.assertEqual(rc, 0)
        time.sleep(0.1)
        self.assertAlmostEqual(self.joint.goal, math.radians(30), delta=0.5e-4 + 1e-7)
        self.assertAlmostEqual(self.joint.stiffness_kpa, 10 * PSI_TO_KPA, delta=0.005 + 1e-6)
        rc, _, _ = self.ctl("set", "--angle-rad", "-0.25", "--stiffness-kpa", "55")
        time.sleep(0.1)
        self.assertAlmostEqual(self.joint.goal, -0.25, delta=1e-6)
        self.assertAlmostEqual(self.joint.stiffness_kpa, 55.0, delta=1e-6)
        rc, out, _ = self.ctl("disarm")
        self.assertEqual(rc, 0)
        self.assertIn("state=idle", out)

    def test_refusal_is_explained_from_the_acknowledgement(self):
        rc, _, err = self.ctl("mode", "mpc")  # the fake joint is idle
        self.assertEqual(rc, 1)
        self.assertIn("mode: refused: not_armed (the joint is not armed: arm first)", err)
        rc, _, err = self.ctl("param", "set", "mpc_limit.pressure_max_kPa", "500")
        self.assertEqual(rc, 1)
        self.assertIn("mpc_limit.pressure_max_kPa = 500: refused (out_of_range); limits [10, 138]", err)

    def test_no_acknowledgement_is_an_error(self):
        self.joint.stop_event.set()
        self.joint.join(timeout=5)
        rc, _, err = self._ctl_timeout("set", "--angle-deg", "10", "--stiffness-psig", "5")
        self.assertEqual(rc, 1)
        self.assertIn("no command_ack", err)

    def test_arm_hold_keeps_the_operator_heartbeat_and_disarms(self):
        rc, out, _ = self.ctl("arm", "--hold", "--duration", "0.5")
        self.assertEqual(rc, 0, out)
        time.sleep(0.05)
        names = [name for name, _ in self.joint.received]
        self.assertGreaterEqual(names.count("operator_heartbeat"), 4)
        self.assertEqual([n for n in names if n == "arm_request"], ["arm_request", "arm_request"])
        self.assertEqual(self.joint.state, "idle")

    def test_session_runs_commands_with_the_operator_heartbeat_on(self):
        rc, out, err = self.ctl("session", "--commands",
                                "arm; mode mpc; set --angle-deg 30 --stiffness-psig 10; sleep 0.3; mode nope")
        self.assertEqual(rc, 1, err)  # the last line is not a valid command
        self.assertIn("> set --angle-deg 30 --stiffness-psig 10", out)
        self.assertIn("session over: disarm acknowledged", out)
        self.assertAlmostEqual(self.joint.goal, math.radians(30), delta=1e-4)
        names = [name for name, _ in self.joint.received]
        self.assertGreaterEqual(names.count("operator_heartbeat"), 3)
        self.assertEqual(self.joint.state, "idle")

    def test_out_of_range_setpoint_is_refused_before_the_bus(self):
        rc, _, err = self.ctl("set", "--angle-deg", "200", "--stiffness-psig", "10")
        self.assertEqual(rc, 2)
        self.assertIn("theta_goal_rad", err)
        time.sleep(0.05)
        self.assertFalse([m for m in self.joint.received if m[0] == "setpoint"])

    def test_params_get_set_and_refusals(self):
        rc, out, _ = self.ctl("param", "get", "supervisor.command_timeout_s")
        self.assertEqual((rc, out.strip()), (0, "supervisor.command_timeout_s = 0.5 s"))
        rc, out, _ = self.ctl("param", "set", "telemetry_rate_hz", "200")
        self.assertEqual((rc, out.strip()), (0, "telemetry_rate_hz = 200 Hz"))
        rc, out, _ = self.ctl("param", "get", "2")  # by id
        self.assertEqual((rc, out.strip()), (0, "telemetry_rate_hz = 200 Hz"))
        rc, out, _ = self.ctl("param", "set", "mpc_limit.pressure_max_kPa", "500")
        self.assertEqual(rc, 1)
        self.assertIn("[out_of_range]", out)
        rc, out, _ = self.ctl("param", "set", "node_id", "2.5")
        self.assertIn("[not_integer]", out)
        self.ctl("arm")
        rc, out, _ = self.ctl("param", "set", "pid.kp_per_kPa", "3")
        self.assertEqual(rc, 1)
        self.assertIn("[busy_armed]", out)
        rc, _, err = self.ctl("param", "get", "no_such_param")
        self.assertEqual(rc, 2)

    def test_keepalive_sends_operator_heartbeats(self):
        rc, _, _ = self.ctl("keepalive", "--duration", "0.45")
        self.assertEqual(rc, 0)
        time.sleep(0.05)
        beats = [v for name, v in self.joint.received if name == "operator_heartbeat"]
        self.assertGreaterEqual(len(beats), 3)
        self.assertEqual([int(v["counter"]) for v in beats[:3]], [0, 1, 2])
        before = len(beats)
        rc, _, _ = self.ctl("stream", "--count", "2", "--keepalive")
        self.assertEqual(rc, 0)
        time.sleep(0.05)
        self.assertGreater(len([1 for name, _ in self.joint.received if name == "operator_heartbeat"]), before)

    def test_decode_prints_a_log(self):
        log = os.path.join(self.tmp.name, "in.log")
        with open(log, "w", encoding="utf-8") as f:
            f.write("(1.000000) vcan0 025#74140000EF1A0000\n")   # setpoint 30 deg, 10 psig
            f.write("(1.100000) vcan0 025#7414\n")               # wrong length
            f.write("garbage\n")
            f.write("(1.200000) vcan0 0A3#0100000000000000\n")   # arm, node 5
        rc, out, _ = self.ctl("decode", log)
        self.assertEqual(rc, 0)
        lines = out.strip().splitlines()
        self.assertEqual(len(lines), 3)
        self.assertEqual(lines[0], "(1.000000) node 1 setpoint theta_goal_rad=0.5236 stiffness_pressure_kPa=68.95")
        self.assertIn("not a valid softjoint frame", lines[1])
        self.assertEqual(lines[2], "(1.200000) node 5 arm_request action=1")

    def test_version_and_status(self):
        rc, out, _ = self.ctl("version")
        self.assertEqual(rc, 0)
        self.assertIn(f"protocol {self.p.version}", out)
        rc, out, _ = self.ctl("status")
        self.assertEqual(rc, 0)
        self.assertIn("state=idle mode=vent errors=0x00000000", out)

    def test_no_joint_means_exit_1(self):
        self.joint.stop_event.set()
        self.joint.join(timeout=5)
        rc, _, err = self._ctl_timeout("version")
        self.assertEqual(rc, 1)
        self.assertIn("no reply", err)

    def _ctl_timeout(self, *argv):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = ctl.main(["--interface", self.interface, "--channel", self.channel, "--node", str(NODE),
                           "--timeout", "0.2", *argv])
        return rc, out.getvalue(), err.getvalue()

    def test_stream_record_csv_and_plot(self):
        self.ctl("arm")
        self.ctl("set", "--angle-deg", "20", "--stiffness-psig", "8")
        rc, out, _ = self.ctl("stream", "--count", "3")
        self.assertEqual(rc, 0)
        self.assertEqual(len(out.strip().splitlines()), 3)
        self.assertIn("mpc=solved/7 250 us", out)
        log = os.path.join(self.tmp.name, "run.log")
        csv_path = os.path.join(self.tmp.name, "run.csv")
        rc, out, _ = self.ctl("record", "--log", log, "--csv", csv_path, "--count", "10")
        self.assertEqual(rc, 0)
        with open(log, encoding="utf-8") as f:
            lines = f.readlines()
        self.assertGreaterEqual(len(lines), 20)
        for line in lines:
            self.assertRegex(line, logs.CANDUMP_LINE.pattern)  # candump -l format, canplayer reads it
        # can-utils' own parser of that format (log2asc shares canplayer's reader) takes every line
        channel_in_log = lines[0].split()[1]
        asc = subprocess.run(["log2asc", "-I", log, channel_in_log], capture_output=True, text=True, check=True)
        self.assertEqual(sum(1 for x in asc.stdout.splitlines() if " Rx " in x), len(lines))
        with open(csv_path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 10)
        self.assertEqual(list(rows[0].keys()), logs.CSV_COLUMNS)
        self.assertEqual(rows[-1]["state"], "armed")
        self.assertTrue(all(math.isfinite(float(r["theta_rad"])) for r in rows))
        thetas = [float(r["theta_rad"]) for r in rows]
        self.assertGreater(thetas[-1], thetas[0])  # the fake joint moves toward the goal
        # the log converts offline to the same rows
        csv2 = os.path.join(self.tmp.name, "again.csv")
        rc, _, _ = self.ctl("csv", log, "--out", csv2)
        self.assertEqual(rc, 0)
        with open(csv2, newline="", encoding="utf-8") as f:
            again = list(csv.DictReader(f))
        self.assertGreaterEqual(len(again), 10)
        self.assertEqual(again[0]["theta_rad"][:8], rows[0]["theta_rad"][:8])
        for source in (log, csv_path):
            png = os.path.join(self.tmp.name, os.path.basename(source) + ".png")
            rc, _, _ = self.ctl("plot", source, "--out", png)
            self.assertEqual(rc, 0)
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")


class PythonEncodingMatchesCpp(unittest.TestCase):
    """sjproto (what the CLI sends) against the C++ codec (what the joint runs)."""

    def test_frames_agree(self):
        if not ARGS.tool:
            self.skipTest("no --tool")
        p = Protocol()
        tool = subprocess.Popen([ARGS.tool], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        cases = [
            ("setpoint", {"theta_goal_rad": math.radians(30), "stiffness_pressure_kPa": 10 * PSI_TO_KPA}),
            ("arm_request", {"action": "arm"}),
            ("set_mode", {"mode": "direct_pressure"}),
            ("direct_pressure", {"pressure_d0_kPa": 12.345, "pressure_d1_kPa": 99.994}),
            ("param_request", {"op": "set", "param_id": 40, "value": -37.25}),
            ("emergency_stop", {}),
        ]
        try:
            for name, values in cases:
                ident, data = p.encode(name, NODE, **values)
                tool.stdin.write(f"decode {ident:03X}#{data.hex()}\n")
                tool.stdin.flush()
                words = tool.stdout.readline().split()
                self.assertEqual(words[:3], ["ok", name, str(NODE)], f"{name}: {words}")
                cpp = {k: float(v) for k, v in (w.split("=") for w in words[3:])}
                back = p.decode(ident, data)[2]
                for k, v in back.items():
                    self.assertAlmostEqual(cpp[k], v, delta=1e-6 * max(1.0, abs(v)), msg=f"{name}.{k}")
            with self.assertRaises(ProtocolError):
                p.encode("valve_command", NODE, valve_0=float("nan"))
            with self.assertRaises(ProtocolError):
                p.encode("setpoint", 56)
        finally:
            tool.stdin.close()
            tool.wait(timeout=10)
            tool.stdout.close()


def main():
    global ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("--tool", help="path to softjoint_frame_text")
    ap.add_argument("--interface", default="virtual", help="python-can interface for the CLI and the fake joint")
    ap.add_argument("--channel", default=None, help="e.g. vcan0 with --interface socketcan")
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
