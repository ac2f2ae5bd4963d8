#!/usr/bin/python3
"""Reads protocol/softjoint.dbc with a deliberately strict reader, as the least forgiving DBC parsers do: every
BO_ and SG_ line must match the grammar with plain decimal numbers (no exponent: a JavaScript DBC parser silently
dropped a signal whose factor was written 1e-06), and every signal must come back with the factor, offset and
limits of protocol/softjoint.json. Exit 1 with the offending lines otherwise.

    test_dbc_strict.py [--dbc FILE] [--spec FILE]
"""
import argparse
import json
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NUM = r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?"  # plain decimal only
BO = re.compile(r"^BO_ ([0-9]+) ([A-Za-z_][A-Za-z0-9_]*): ([0-8]) ([A-Za-z_][A-Za-z0-9_]*)$")
SG = re.compile(rf'^ SG_ ([A-Za-z_][A-Za-z0-9_]*) : ([0-9]+)\|([0-9]+)@1([+-]) \(({NUM}),({NUM})\) '
                rf'\[({NUM})\|({NUM})\] "[^"]*" [A-Za-z_][A-Za-z0-9_,]*$')


def read_strict(path):
    """{message name: {signal name: (start, bits, signed, factor, offset, min, max)}} and the problems found."""
    messages, problems, current = {}, [], None
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if line.startswith("BO_ "):
                m = BO.match(line)
                if not m:
                    problems.append(f"line {n}: not a strict BO_ line: {line!r}")
                    current = None
                    continue
                current = messages.setdefault(m.group(2), {})
            elif line.startswith(" SG_ "):
                m = SG.match(line)
                if not m or current is None:
                    problems.append(f"line {n}: not a strict SG_ line: {line!r}")
                    continue
                g = m.groups()
                current[g[0]] = (int(g[1]), int(g[2]), g[3] == "-", float(g[4]), float(g[5]), float(g[6]),
                                 float(g[7]))
            elif re.search(r"[0-9]e[-+]?[0-9]", line, re.IGNORECASE) and not line.startswith("CM_"):
                problems.append(f"line {n}: exponent notation: {line!r}")
    return messages, problems


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dbc", default=os.path.join(ROOT, "protocol", "softjoint.dbc"))
    ap.add_argument("--spec", default=os.path.join(ROOT, "protocol", "softjoint.json"))
    args = ap.parse_args()
    messages, problems = read_strict(args.dbc)
    with open(args.spec, encoding="utf-8") as f:
        spec = json.load(f)
    signals = 0
    for msg in spec["messages"]:
        got = messages.get(msg["name"])
        if got is None:
            problems.append(f"{msg['name']}: missing from the DBC (or its BO_ line was refused)")
            continue
        for sig in msg["signals"]:
            g = got.get(sig["name"])
            if g is None:
                problems.append(f"{msg['name']}.{sig['name']}: missing (its SG_ line was refused)")
                continue
            signals += 1
            factor = float(sig.get("factor", 1.0)) if sig["kind"] != "float32" else 1.0
            if g[0] != sig["start"] or g[1] != sig["bits"] or g[3] != factor or g[4] != float(sig.get("offset", 0)):
                problems.append(f"{msg['name']}.{sig['name']}: layout or scaling differs: {g}")
            if "min" in sig and (g[5] != float(sig["min"]) or g[6] != float(sig["max"])):
                problems.append(f"{msg['name']}.{sig['name']}: limits [{g[5]}, {g[6]}], "
                                f"spec [{sig['min']}, {sig['max']}]")
    for p in problems:
        print(f"FAILED: {p}")
    print(f"{args.dbc}: {len(messages)} messages, {signals} signals read strictly"
          + (f", {len(problems)} problems" if problems else ", all as the spec says"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
