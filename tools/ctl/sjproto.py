"""The softjoint CAN protocol for Python tools: messages from the DBC (through python3-canmatrix), the parameter
table from protocol/softjoint.json. The DBC lists ids for node 1; node n uses (n << 5) | command.

Physical values are the internal units (rad, rad/s, kPa, s); conversions to degrees or psig belong to the callers
at the edge. Encoding refuses values outside a signal's [min, max] and NaN, as the C++ codec does.
"""
import decimal
import json
import logging
import math
import os
import re

logging.getLogger("canmatrix").setLevel(logging.ERROR)  # it warns about optional formats it cannot load
import canmatrix.formats  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DBC_PATH = os.path.join(ROOT, "protocol", "softjoint.dbc")
SPEC_PATH = os.path.join(ROOT, "protocol", "softjoint.json")

PSI_TO_KPA = 6.894757293168361
COMMAND_BITS = 5


class ProtocolError(ValueError):
    pass


class Protocol:
    def __init__(self, dbc_path=DBC_PATH, spec_path=SPEC_PATH):
        self.db = canmatrix.formats.loadp_flat(dbc_path)
        with open(spec_path, encoding="utf-8") as f:
            self.spec = json.load(f)
        layout = self.spec["id_layout"]
        self.node_min, self.node_max = layout["node_min"], layout["node_max"]
        self.by_command = {}
        self.by_name = {}
        for frame in self.db.frames:
            command = frame.arbitration_id.id & ((1 << COMMAND_BITS) - 1)
            self.by_command[command] = frame
            self.by_name[frame.name] = frame
        self.params_by_id = {p["id"]: p for p in self.spec["params"]}
        self.params_by_name = {p["name"]: p for p in self.spec["params"]}
        self.enums = {name: e["values"] for name, e in self.spec["enums"].items()}
        with open(dbc_path, encoding="utf-8") as f:
            m = re.match(r'VERSION "([^"]*)"', f.readline())
        self.version = m.group(1) if m else ""

    # -- ids --------------------------------------------------------------------------------------------------
    def make_id(self, node, command):
        if not self.node_min <= node <= self.node_max:
            raise ProtocolError(f"node {node} outside {self.node_min}..{self.node_max}")
        return (node << COMMAND_BITS) | command

    @staticmethod
    def split_id(arbitration_id):
        return arbitration_id >> COMMAND_BITS, arbitration_id & ((1 << COMMAND_BITS) - 1)

    def enum_value(self, enum, name):
        return self.enums[enum][name]

    def enum_name(self, enum, value):
        for k, v in self.enums[enum].items():
            if v == value:
                return k
        return str(value)

    # -- frames -----------------------------------------------------------------------------------------------
    def encode(self, name, node, **values):
        """Returns (arbitration_id, 8 data bytes). Missing signals are 0."""
        frame = self.by_name.get(name)
        if frame is None:
            raise ProtocolError(f"unknown message {name}")
        raw = {}
        for sig in frame.signals:
            value = values.pop(sig.name, 0)
            if isinstance(value, str):
                if value not in sig.values.values():
                    raise ProtocolError(f"{name}.{sig.name}: {value!r} is not one of {sorted(sig.values.values())}")
                value = next(k for k, v in sig.values.items() if v == value)
            value = float(value)
            if math.isnan(value) or math.isinf(value):
                raise ProtocolError(f"{name}.{sig.name}: not a number")
            if not float(sig.min) <= value <= float(sig.max):
                raise ProtocolError(f"{name}.{sig.name}: {value} outside [{sig.min}, {sig.max}]")
            if sig.is_float:
                raw[sig.name] = value
            else:
                # canmatrix's phys2raw truncates toward zero; round to the nearest step like the C++ codec does.
                steps = ((decimal.Decimal(repr(value)) - sig.offset) / sig.factor).to_integral_value(
                    decimal.ROUND_HALF_UP)
                raw[sig.name] = int(steps)
        if values:
            raise ProtocolError(f"{name}: unknown signals {sorted(values)}")
        return self.make_id(node, frame.arbitration_id.id & 0x1F), bytes(frame.encode(raw))

    def decode(self, arbitration_id, data):
        """Returns (name, node, {signal: physical float}) or None for a frame that is not ours or is malformed."""
        if arbitration_id == 0 or arbitration_id >= 0x700 or len(data) != 8:
            return None
        node, command = self.split_id(arbitration_id)
        frame = self.by_command.get(command)
        if frame is None or not self.node_min <= node <= self.node_max:
            return None
        values = {}
        for name, sig in frame.decode(bytearray(data)).items():
            value = float(sig.phys_value)
            if math.isnan(value) or math.isinf(value):
                return None
            values[name] = value
        return frame.name, node, values

    # -- parameters -------------------------------------------------------------------------------------------
    def param(self, key):
        """A parameter by name or numeric id."""
        if isinstance(key, int) or (isinstance(key, str) and key.isdigit()):
            p = self.params_by_id.get(int(key))
        else:
            p = self.params_by_name.get(key)
        if p is None:
            raise ProtocolError(f"unknown parameter {key}")
        return p
