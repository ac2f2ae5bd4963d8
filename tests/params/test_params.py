#!/usr/bin/python3
"""The one parameter table and the places derived from it (ctest params.*).

  test_params.py --tool build/.../softjoint_params json      protocol/params.json is the table's JSON, byte for byte
  test_params.py --tool ... ctl                              ctl's list shows every parameter with the table's unit,
                                                             type, range and default
  test_params.py --tool ... check                            --check: the shipped files pass, a bad file fails with a
                                                             line number and a reason for each bad line
Standard library only.
"""
import argparse
import difflib
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PARAMS_JSON = os.path.join(ROOT, "protocol", "params.json")


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def test_json(tool):
    rc, fresh, err = run([tool, "--json"])
    if rc != 0:
        print(err)
        return 1
    with open(PARAMS_JSON, encoding="utf-8") as f:
        committed = f.read()
    if fresh != committed:
        sys.stdout.writelines(difflib.unified_diff(committed.splitlines(True), fresh.splitlines(True),
                                                   "protocol/params.json", "softjoint_params --json"))
        print("protocol/params.json disagrees with the table: ./softjoint params --json > protocol/params.json, "
              "then /usr/bin/python3 protocol/generate.py")
        return 1
    table = json.loads(fresh)["params"]
    names = [p["name"] for p in table]
    assert len(names) == len(set(names)) and len(table) > 90, "names unique, every parameter listed"
    print(f"protocol/params.json matches the table ({len(table)} parameters)")
    return 0


def test_ctl(tool):
    _, fresh, _ = run([tool, "--json"])
    table = json.loads(fresh)["params"]
    rc, out, err = run([sys.executable, os.path.join(ROOT, "tools", "ctl", "ctl.py"), "param", "list"])
    if rc != 0:
        print(err)
        return 1
    lines = {line.split()[1]: line for line in out.splitlines() if line.strip()}
    bad = 0
    for p in table:
        line = lines.get(p["name"])
        want = f"[{p['min']}, {p['max']}] default {p['default']}"
        if line is None or want not in line or not line.split()[0] == str(p["id"]) or \
                (p["unit"] and p["unit"] not in line) or p["type"] not in line:
            print(f"ctl param list: {p['name']}: expected id {p['id']}, {p['type']}, {want} {p['unit']}; got {line!r}")
            bad += 1
    if len(lines) != len(table):
        print(f"ctl lists {len(lines)} parameters, the table has {len(table)}")
        bad += 1
    if bad == 0:
        print(f"ctl param list shows the table's {len(table)} parameters with their units and defaults")
    return 1 if bad else 0


BAD_FILE = """# a controller file with one mistake a line
inertia_kg_m2 = 0.0743891156
pid.kp_per_kPa = 100
mpc_limit.theta_max = 1.3
mpc_limit.theta_min_rad = -75 deg
no_such_key = 1
filter_model = best
offset_free = maybe
mpc.max_iterations = 2.5
inertia_kg_m2 = 0.07
this line has no equals sign
mpc_limit.pressure_max_kPa = 139
"""

EXPECTED = [
    "line 3: 'pid.kp_per_kPa' = 100 is outside [0, 10] 1/kPa",
    "line 4: unknown key 'mpc_limit.theta_max': the unit is in the key, 'mpc_limit.theta_max_rad' (rad)",
    "line 5: 'mpc_limit.theta_min_rad' takes a plain number in rad (the unit is in the key), got '-75 deg'",
    "line 6: unknown key 'no_such_key'",
    "line 7: 'filter_model' must be one of constant_velocity|paper_torque|equilibrium_plane, got 'best'",
    "line 8: 'offset_free' needs true or false, got 'maybe'",
    "line 9: 'mpc.max_iterations' needs an integer, got '2.5'",
    "line 10: 'inertia_kg_m2' given twice",
    "line 11: expected 'key = value', got 'this line has no equals sign'",
    "line 12: 'mpc_limit.pressure_max_kPa' = 139 is outside [10, 138] kPa",
    ": missing required key 'damping_Nm_s_per_rad'",
]


def test_check(tool):
    bad = 0
    for name in ("controller_tuned.ini", "controller_identified.ini"):
        rc, out, _ = run([tool, "--check", os.path.join(ROOT, "sim_host", "params", name)])
        if rc != 0:
            print(f"{name} should pass --check:\n{out}")
            bad += 1
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bad.ini")
        with open(path, "w", encoding="utf-8") as f:
            f.write(BAD_FILE)
        rc, out, _ = run([tool, "--check", path])
        got = [line[len(path):] for line in out.splitlines()]
        if rc != 1:
            print(f"--check of a bad file exited {rc}, expected 1")
            bad += 1
        for want in EXPECTED:
            if not any(g.endswith(want) or g == want for g in got):
                print(f"--check did not say: {want}")
                bad += 1
        reported = [g for g in got if g.startswith(" line ")]
        if len(reported) != 10:  # lines 3..12, nothing about the good lines 1 and 2
            print(f"--check reported {len(reported)} bad lines, expected 10:\n{out}")
            bad += 1
        rc, out, _ = run([tool, "--check", path + ".missing"])
        if rc != 2:
            print("--check of a missing file should exit 2")
            bad += 1
    if bad == 0:
        print("--check passes the shipped files and names each bad line of a bad one")
    return 1 if bad else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tool", required=True)
    ap.add_argument("what", choices=["json", "ctl", "check"])
    args = ap.parse_args()
    return {"json": test_json, "ctl": test_ctl, "check": test_check}[args.what](args.tool)


if __name__ == "__main__":
    sys.exit(main())
