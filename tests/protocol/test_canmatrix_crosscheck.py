#!/usr/bin/python3
"""The C++ codec and python3-canmatrix (reading protocol/softjoint.dbc) agree, both ways.

For every message in the DBC, random physical values inside each signal's range are
  1. encoded by the C++ codec (through softjoint_frame_text) and decoded by canmatrix, and
  2. encoded by canmatrix and decoded by the C++ codec,
and both decoders must give the input back to within half a resolution step (exactly for float32 and integers).
Also: the DBC's VERSION line is the protocol version, ids follow node << 5 | command, and frames the DBC calls
valid but the codec must refuse (NaN, out of range, wrong length, reserved ids) come back as errors.
"""
import argparse
import decimal
import json
import math
import os
import random
import re
import struct
import subprocess
import sys
import unittest

import canmatrix.formats

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ARGS = None


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


class FrameTool:
    """softjoint_frame_text as a co-process: one line in, one line out."""

    def __init__(self, path):
        self.proc = subprocess.Popen([path], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)

    def ask(self, line):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        return self.proc.stdout.readline().strip()

    def encode(self, name, node, values):
        fields = " ".join(f"{k}={v!r}" for k, v in values.items())
        answer = self.ask(f"encode {name} {node} {fields}")
        if not answer.startswith("ok "):
            return None, answer
        ident, data = answer[3:].split("#")
        return (int(ident, 16), bytes.fromhex(data)), answer

    def decode(self, ident, data):
        answer = self.ask(f"decode {ident:03X}#{data.hex().upper()}")
        if not answer.startswith("ok "):
            return None, answer
        words = answer.split()
        values = {k: float(v) for k, v in (w.split("=") for w in words[3:])}
        return (words[1], int(words[2]), values), answer

    def close(self):
        self.proc.stdin.close()
        self.proc.wait(timeout=10)


def random_physical(sig, rng):
    """A random physical value for a signal, and the tolerance a decoder may differ from it by."""
    if sig.is_float:
        lo, hi = float(sig.min), float(sig.max)
        return f32(rng.uniform(lo, hi)), 0.0
    if sig.values:
        return float(rng.choice(sorted(sig.values))), 0.0
    factor, offset = float(sig.factor), float(sig.offset)
    raw_lo = round((float(sig.min) - offset) / factor)
    raw_hi = round((float(sig.max) - offset) / factor)
    if factor == 1.0 and offset == 0.0:
        return float(rng.randint(raw_lo, raw_hi)), 0.0
    # off-grid values on purpose: both encoders must round to the nearest step
    value = rng.uniform(raw_lo * factor + offset, raw_hi * factor + offset)
    return value, factor / 2 + 1e-6 * max(1.0, abs(value))


def canmatrix_encode(frame, values):
    raw = {}
    for sig in frame.signals:
        if sig.is_float:
            raw[sig.name] = values[sig.name]
        else:
            # canmatrix's phys2raw truncates toward zero (int()); the codec rounds to the nearest step. Snap the value
            # to the nearest step first (half away from zero, as llround), so canmatrix's conversion is exact.
            steps = ((decimal.Decimal(repr(values[sig.name])) - sig.offset) / sig.factor).to_integral_value(
                decimal.ROUND_HALF_UP)
            raw[sig.name] = int(sig.phys2raw(steps * sig.factor + sig.offset))
    return bytes(frame.encode(raw))


def canmatrix_decode(frame, data):
    return {name: float(sig.phys_value) for name, sig in frame.decode(bytearray(data)).items()}


class CrossCheck(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.db = canmatrix.formats.loadp_flat(ARGS.dbc)
        with open(os.path.join(ROOT, "protocol", "softjoint.json"), encoding="utf-8") as f:
            cls.spec = json.load(f)
        cls.tool = FrameTool(ARGS.tool)

    @classmethod
    def tearDownClass(cls):
        cls.tool.close()

    def test_dbc_matches_the_spec(self):
        with open(ARGS.dbc, encoding="utf-8") as f:
            first = f.readline().strip()
        v = self.spec["protocol_version"]
        self.assertEqual(first, f'VERSION "{v["major"]}.{v["minor"]}"')
        self.assertEqual(len(self.db.frames), len(self.spec["messages"]))
        for msg in self.spec["messages"]:
            frame = self.db.frame_by_name(msg["name"])
            self.assertIsNotNone(frame, msg["name"])
            self.assertEqual(frame.arbitration_id.id, (1 << 5) | msg["command"])
            self.assertEqual(frame.size, 8)
            self.assertEqual(sorted(s.name for s in frame.signals), sorted(s["name"] for s in msg["signals"]))

    def check_values(self, frame, expected, tolerance, got, direction):
        for name, want in expected.items():
            have = got[name]
            tol = tolerance[name]
            self.assertLessEqual(abs(have - want), tol, f"{direction} {frame.name}.{name}: {have} vs {want}")

    def test_cpp_encodes_canmatrix_decodes_and_reverse(self):
        rng = random.Random(2026)
        for frame in self.db.frames:
            for _ in range(40):
                node = rng.randint(1, 55)
                values, tolerance = {}, {}
                for sig in frame.signals:
                    values[sig.name], tolerance[sig.name] = random_physical(sig, rng)
                # C++ -> canmatrix
                encoded, answer = self.tool.encode(frame.name, node, values)
                self.assertIsNotNone(encoded, f"C++ refused {frame.name} {values}: {answer}")
                ident, data = encoded
                self.assertEqual(ident, (node << 5) | (frame.arbitration_id.id & 0x1F))
                self.assertEqual(len(data), 8)
                self.check_values(frame, values, tolerance, canmatrix_decode(frame, data), "C++->canmatrix")
                # canmatrix -> C++
                data2 = canmatrix_encode(frame, values)
                decoded, answer = self.tool.decode(ident, data2)
                self.assertIsNotNone(decoded, f"C++ refused canmatrix's {frame.name} {data2.hex()}: {answer}")
                self.assertEqual(decoded[0], frame.name)
                self.assertEqual(decoded[1], node)
                self.check_values(frame, values, tolerance, decoded[2], "canmatrix->C++")
                # both rounded the same way: the same raw bits on the wire
                self.assertEqual(data, data2, f"{frame.name} {values}")

    def test_cpp_refuses_what_the_codec_must_refuse(self):
        valve = self.db.frame_by_name("valve_command")
        nan_frame = canmatrix_encode(valve, {"valve_0": float("nan"), "valve_1": 0.0})
        self.assertEqual(self.tool.decode((1 << 5) | 0x10, nan_frame)[1], "error not a number")
        too_big = canmatrix_encode(valve, {"valve_0": 2.0, "valve_1": 0.0})
        self.assertEqual(self.tool.decode((1 << 5) | 0x10, too_big)[1], "error out of range")
        self.assertEqual(self.tool.decode(0x025, bytes(7))[1], "error wrong dlc")
        self.assertEqual(self.tool.decode(0x000, bytes(8))[1], "error reserved id")
        self.assertEqual(self.tool.decode(0x705, bytes(8))[1], "error reserved id")
        self.assertEqual(self.tool.decode(0x03F, bytes(8))[1], "error unknown id")
        self.assertEqual(self.tool.encode("setpoint", 1, {"theta_goal_rad": float("nan")})[1], "error not a number")
        self.assertEqual(self.tool.encode("setpoint", 56, {})[1], "error bad node id")
        self.assertEqual(self.tool.encode("setpoint", 1, {"theta_goal_rad": 4.0})[1], "error out of range")


def main():
    global ARGS
    ap = argparse.ArgumentParser()
    ap.add_argument("--tool", required=True, help="path to softjoint_frame_text")
    ap.add_argument("--dbc", default=os.path.join(ROOT, "protocol", "softjoint.dbc"))
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
