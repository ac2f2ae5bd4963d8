"""The softjoint CAN protocol for Python tools, read from protocol/softjoint.json (the one source the DBC, the C++
codec and PROTOCOL.md are generated from) with protocol/generate.py's own checks. Standard library only, so the
CLI starts fast (python3-canmatrix took most of a second natively and a minute in the emulated VM; the canmatrix
cross-check test still reads the DBC with it). The DBC lists ids for node 1; node n uses (n << 5) | command.

Physical values are the internal units (rad, rad/s, kPa, s); conversions to degrees or psig belong to the callers
at the edge. Encoding refuses values outside a signal's [min, max] and NaN, as the C++ codec does; decoding
refuses (None) what the C++ codec refuses: the wrong length, NaN, a raw value outside [min, max].
"""
import decimal
import importlib.util
import json
import math
import os
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SPEC_PATH = os.path.join(ROOT, "protocol", "softjoint.json")
PARAMS_PATH = os.path.join(ROOT, "protocol", "params.json")  # the one parameter table's list (softjoint_params)
GENERATE_PATH = os.path.join(ROOT, "protocol", "generate.py")

PSI_TO_KPA = 6.894757293168361
COMMAND_BITS = 5


class ProtocolError(ValueError):
    pass


def _load(spec_path, params_path):
    """generate.py's loading (the messages and the parameter table's list), validation and signal roles (raw
    ranges, factors), so both read the JSON the same way."""
    loader = importlib.util.spec_from_file_location("softjoint_generate", GENERATE_PATH)
    module = importlib.util.module_from_spec(loader)
    loader.loader.exec_module(module)
    return module.load(spec_path, params_path)


class Protocol:
    def __init__(self, spec_path=SPEC_PATH, params_path=PARAMS_PATH):
        self.spec = _load(spec_path, params_path)
        layout = self.spec["id_layout"]
        self.node_min, self.node_max = layout["node_min"], layout["node_max"]
        self.reserved_from = layout["reserved_from"]
        self.by_command = {m["command"]: m for m in self.spec["messages"]}
        self.by_name = {m["name"]: m for m in self.spec["messages"]}
        self.params_by_id = {p["id"]: p for p in self.spec["params"]}
        self.params_by_name = {p["name"]: p for p in self.spec["params"]}
        self.enums = {name: e["values"] for name, e in self.spec["enums"].items()}
        v = self.spec["protocol_version"]
        self.version = f"{v['major']}.{v['minor']}"

    # -- ids --------------------------------------------------------------------------------------------------
    def make_id(self, node, command):
        if not self.node_min <= node <= self.node_max:
            raise ProtocolError(f"node {node} outside {self.node_min}..{self.node_max}")
        return (node << COMMAND_BITS) | command

    @staticmethod
    def split_id(arbitration_id):
        return arbitration_id >> COMMAND_BITS, arbitration_id & ((1 << COMMAND_BITS) - 1)

    def command_of(self, name):
        return self.by_name[name]["command"]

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
        msg = self.by_name.get(name)
        if msg is None:
            raise ProtocolError(f"unknown message {name}")
        payload = 0
        for sig in msg["signals"]:
            value = values.pop(sig["name"], 0)
            if isinstance(value, str):
                names = self.enums.get(sig["ctype"], {})
                if value not in names:
                    raise ProtocolError(f"{name}.{sig['name']}: {value!r} is not one of {sorted(names)}")
                value = names[value]
            value = float(value)
            if math.isnan(value) or math.isinf(value):
                raise ProtocolError(f"{name}.{sig['name']}: not a number")
            if not float(sig["min"]) <= value <= float(sig["max"]):
                raise ProtocolError(f"{name}.{sig['name']}: {value} outside [{sig['min']}, {sig['max']}]")
            bits = sig["bits"]
            if sig["role"] == "float32":
                raw = struct.unpack("<I", struct.pack("<f", value))[0]
            elif sig["role"] == "scaled":
                # round to the nearest step, halves away from zero, as the C++ codec does
                steps = ((decimal.Decimal(repr(value)) - decimal.Decimal(repr(sig["offset"]))) /
                         decimal.Decimal(repr(sig["factor"]))).to_integral_value(decimal.ROUND_HALF_UP)
                raw = int(steps) & ((1 << bits) - 1)
            else:
                if value != int(value):
                    raise ProtocolError(f"{name}.{sig['name']}: {value} is not an integer")
                raw = int(value)
            payload |= raw << sig["start"]
        if values:
            raise ProtocolError(f"{name}: unknown signals {sorted(values)}")
        return self.make_id(node, msg["command"]), payload.to_bytes(8, "little")

    def decode(self, arbitration_id, data):
        """Returns (name, node, {signal: physical float}) or None for a frame that is not ours or is malformed."""
        if arbitration_id == 0 or arbitration_id >= self.reserved_from or len(data) != 8:
            return None
        node, command = self.split_id(arbitration_id)
        msg = self.by_command.get(command)
        if msg is None or not self.node_min <= node <= self.node_max:
            return None
        payload = int.from_bytes(bytes(data), "little")
        values = {}
        for sig in msg["signals"]:
            bits = sig["bits"]
            raw = (payload >> sig["start"]) & ((1 << bits) - 1)
            if sig["role"] == "float32":
                value = struct.unpack("<f", struct.pack("<I", raw))[0]
                if math.isnan(value) or math.isinf(value) or not sig["min"] <= value <= sig["max"]:
                    return None
            elif sig["role"] == "scaled":
                if sig["kind"] == "int" and raw >= 1 << (bits - 1):
                    raw -= 1 << bits
                if not sig["raw_min"] <= raw <= sig["raw_max"]:
                    return None
                value = raw * sig["factor"] + sig["offset"]
            else:
                if not sig["min"] <= raw <= sig["max"]:
                    return None
                value = float(raw)
            values[sig["name"]] = value
        return msg["name"], node, values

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
