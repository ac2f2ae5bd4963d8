#!/usr/bin/python3
"""Processor in the loop: the mps2_an386 firmware image in qemu-system-arm closes the loop with the plant node
over the board's SLCAN UART, in lockstep, and its result matches the host's.

    pil_closed_loop_test.py --image softjoint_mps2_an386.elf --plant-node softjoint_plant_node
        --reference softjoint_pil_reference [--scenario steps_short] [--duration S] [--out DIR]
        [--timeout S] [--no-check]

References (softjoint_pil_reference, in process, the same controller parameter file the image compiled in):
  split     the firmware's schedule (MPC result applied at the next inner tick): the same code on the same inputs;
            only ARM vs x86 floating point differs (newlib vs glibc libm, fused multiply-add contraction on the
            M4F, float vs x87/SSE evaluation of intermediate expressions). Checked: max |theta_PIL - theta_split|
            <= 2 deg over the run, per-step rise within 10 ms, overshoot within 3 percentage points, the same
            steps reaching the rise threshold, no faults.
  combined  the host controller node's schedule (MPC solved inside the tick): one tick less MPC latency. Checked
            loosely (max |theta difference| <= 8 deg, rise within 40 ms, overshoot within 6 points) and printed.
Why these numbers: they are ~2.5x what was measured (steps_short, 8.1 s: vs split 0.80 deg, 2.8 ms, 1.24 points;
vs combined 3.7 deg, 26 ms, 3.0 points). Last-bit float differences do not stay small here: the MPC's active set
(which input limit binds at which step) can flip on a 1e-7 difference and the trajectories then separate by a
fraction of a degree for a few hundred ms before the loop pulls them together again, so a bit-level tolerance
would be wrong; a bug in the firmware path (a wrong config value, a dropped or reordered frame, a stale MPC
result) shows up as degrees and tens of ms (the combined schedule, one tick of latency, already gives 3.7 deg).

Writes DIR/pil_summary.json: the firmware's statistics (instruction counts, stack), the three runs' metrics and
the differences. Exit 0 when all checks pass.
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import qemu_board  # noqa: E402

SPLIT_THETA_DEG = 2.0
SPLIT_RISE_S = 0.010
SPLIT_OVERSHOOT_PCT = 3.0
COMBINED_THETA_DEG = 8.0
COMBINED_RISE_S = 0.040
COMBINED_OVERSHOOT_PCT = 6.0


def read_exact(path):
    rows = []
    for line in open(path):
        parts = line.split()
        if not parts or parts[0] == "refusal":
            continue
        rows.append([float.fromhex(p) if i < 16 else int(p) for i, p in enumerate(parts)])
    return rows


def max_theta_diff_deg(a, b):
    n = min(len(a), len(b))
    if n == 0 or len(a) != len(b):
        return float("inf")
    return max(abs(a[i][3] - b[i][3]) for i in range(n)) * 180.0 / 3.141592653589793


def compare(name, pil, ref, theta_deg, rise_tol, over_tol, failures, strict):
    diffs = {"max_theta_difference_deg": theta_deg}
    for key in ("rise_not_reached", "settling_not_reached", "faults", "steps"):
        if strict and pil[key] != ref[key]:
            failures.append(f"{name}: {key} {pil[key]} != {ref[key]}")
    for key, tol in (("rise_s_per_step", rise_tol), ("overshoot_pct_per_step", over_tol)):
        worst = 0.0
        for a, b in zip(pil[key], ref[key]):
            if a is None or b is None:
                if strict and (a is None) != (b is None):
                    failures.append(f"{name}: {key} reached in one run only")
                continue
            worst = max(worst, abs(a - b))
        diffs[key.replace("_per_step", "_max_difference")] = worst
        if worst > tol:
            failures.append(f"{name}: {key} differs by {worst:.4g} > {tol}")
    return diffs


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--image", required=True)
    p.add_argument("--plant-node", required=True)
    p.add_argument("--reference", required=True)
    p.add_argument("--scenario", default="steps_short")
    p.add_argument("--duration", type=float, default=-1.0)
    p.add_argument("--out", default="pil_out")
    p.add_argument("--timeout", type=float, default=600.0)
    p.add_argument("--progress", type=float, default=0.0)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    failures = []

    port = qemu_board.free_port()
    qemu_log = os.path.join(a.out, "qemu.log")
    qemu, qemu_cmd = qemu_board.start(a.image, port, lockstep=True, output_path=qemu_log)
    plant_cmd = [a.plant_node, "--scenario", a.scenario, "--mode", "mpc4", "--variant", "pil",
                 "--slcan", f"tcp:127.0.0.1:{port}", "--out", a.out, "--exact-log", os.path.join(a.out, "pil.exact"),
                 "--timeout", "30"]
    if a.duration > 0:
        plant_cmd += ["--duration", str(a.duration)]
    if a.progress > 0:
        plant_cmd += ["--progress", str(a.progress)]
    print("qemu:", " ".join(qemu_cmd))
    print("plant:", " ".join(plant_cmd))
    t0 = time.time()
    try:
        plant = subprocess.run(plant_cmd, timeout=a.timeout, check=False)
    except subprocess.TimeoutExpired:
        qemu.kill()
        print(f"FAIL: the PIL run did not finish within {a.timeout} s")
        return 1
    wall_s = time.time() - t0
    try:
        qemu.wait(timeout=30)
    except subprocess.TimeoutExpired:
        qemu.kill()
        failures.append("QEMU did not exit after the plant node closed the link")
    text = open(qemu_log).read()
    print(text)
    stats = qemu_board.statistics(text)
    if plant.returncode != 0:
        failures.append(f"plant node exit status {plant.returncode}")
    if qemu.returncode != 0:
        failures.append(f"QEMU exit status {qemu.returncode}")
    if stats is None:
        failures.append("the firmware printed no statistics")
        stats = {}

    refs = {}
    for schedule in ("split", "combined"):
        cmd = [a.reference, "--scenario", a.scenario, "--schedule", schedule,
               "--json", os.path.join(a.out, f"ref_{schedule}.json"),
               "--exact-log", os.path.join(a.out, f"ref_{schedule}.exact")]
        if a.duration > 0:
            cmd += ["--duration", str(a.duration)]
        if subprocess.run(cmd, check=False).returncode != 0:
            failures.append(f"reference {schedule} failed")
            continue
        refs[schedule] = json.load(open(os.path.join(a.out, f"ref_{schedule}.json")))

    summary = {"scenario": a.scenario, "duration_s": a.duration, "wall_s": wall_s, "firmware": stats}
    pil_json = os.path.join(a.out, f"{a.scenario}_pil.json")
    if os.path.exists(pil_json) and len(refs) == 2:
        pil = json.load(open(pil_json))
        pil_rows = read_exact(os.path.join(a.out, "pil.exact"))
        summary["pil"] = pil
        summary["references"] = refs
        for schedule, strict, tols in (("split", True, (SPLIT_THETA_DEG, SPLIT_RISE_S, SPLIT_OVERSHOOT_PCT)),
                                       ("combined", False, (COMBINED_THETA_DEG, COMBINED_RISE_S,
                                                            COMBINED_OVERSHOOT_PCT))):
            ref_rows = read_exact(os.path.join(a.out, f"ref_{schedule}.exact"))
            theta = max_theta_diff_deg(pil_rows, ref_rows)
            if theta > tols[0]:
                failures.append(f"{schedule}: max |theta difference| {theta:.4g} deg > {tols[0]}")
            summary[f"vs_{schedule}"] = compare(schedule, pil, refs[schedule], theta, tols[1], tols[2], failures,
                                                strict)
        if pil.get("faults", 1) != 0:
            failures.append(f"faults in the PIL run: {pil.get('faults')}")
        print(f"{'':24}{'PIL':>12}{'split':>12}{'combined':>12}")
        for key in ("rise_s", "settling_s", "overshoot_pct", "rise_not_reached", "settling_not_reached"):
            row = [pil.get(key)] + [refs[s].get(key) for s in ("split", "combined")]
            print(f"{key:24}" + "".join(f"{v:>12.5g}" if isinstance(v, (int, float)) else f"{'-':>12}" for v in row))
        for schedule in ("split", "combined"):
            print(f"vs {schedule}: {summary['vs_' + schedule]}")
    else:
        failures.append("no PIL summary or reference")
    if stats:
        for key in ("mpc_overruns", "tick_overruns", "slcan_bad_lines", "slcan_rx_dropped", "tx_dropped"):
            if stats.get(key, 0) != 0:
                failures.append(f"firmware {key} = {stats[key]}")
    summary["failures"] = failures
    with open(os.path.join(a.out, "pil_summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(f"PIL wall time {wall_s:.1f} s")
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else "FAILED")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
