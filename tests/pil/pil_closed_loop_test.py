#!/usr/bin/python3
"""Processor in the loop: the mps2_an386 firmware image in qemu-system-arm closes the loop with the plant node
over the board's SLCAN UART, in lockstep, and its result matches the host's.

    pil_closed_loop_test.py --image softjoint_mps2_an386.elf --plant-node softjoint_plant_node
        --reference softjoint_pil_reference [--scenario steps_short] [--duration S] [--out DIR]
        [--timeout S] [--no-check]

References (softjoint_pil_reference, in process, the same controller parameter file the image compiled in):
  split     the firmware's schedule (MPC result applied at the next inner tick): the same code on the same inputs;
            only ARM vs x86 floating point differs. Checked: max |theta_PIL - theta_split| <= 4 deg over the run,
            per-step rise within 70 ms and overshoot within 14 percentage points, the same steps reaching the
            rise threshold, no faults.
  combined  the host controller node's schedule (MPC solved inside the tick, one tick less latency): printed
            for comparison, not checked (it is a different controller timing, not a float tolerance).
Why these numbers: they are ~1.7x what was measured on the 5 s cut of steps_short with the float32 MPC
(ce201d7): 1.84 deg, 35 ms, 7.1 points. Almost all of it is fused multiply-add: arm-none-eabi-gcc contracts
a*b+c into VFMA by default (-ffp-contract=fast), the x86-64 build has no FMA, and the float32 MPC's active set
(which input limit binds when) flips on last-bit differences, after which the trajectories separate for a few
hundred ms. The same image built with -ffp-contract=off measured 0.94 deg, 0.4 ms, 1.3 points. A bug in the
firmware path (a wrong configuration value, a dropped or reordered frame, a stale MPC result) is not hidden by
the tolerance: it changes every step, while these differences come and go (see the per-step values printed).
Since arming starts from a hold of the current angle (protocol 1.1; before, the goal was 0 until the first
setpoint) the same run measured 3.72 deg, 60.2 ms, 12.6 points (and the old limits, 60 ms and 12, failed by a
hair): rise and overshoot limits now ~1.15x that; with the hold disabled the run was back inside the old ones.

Also checked: the firmware's counters of overruns and lost frames are 0, and its longest inner tick takes at most
TICK_BUDGET_INSTRUCTIONS (10 000) instructions and is the first of the worst ticks it reports.

Writes DIR/pil_summary.json: the firmware's statistics (instruction counts, stack, the worst ticks), the three
runs' metrics and the differences. Exit 0 when all checks pass.
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import qemu_board  # noqa: E402

# The inner tick's budget on the M4F (issue 11): at most this many instructions in the worst tick of the run.
TICK_BUDGET_INSTRUCTIONS = 10000
SPLIT_THETA_DEG = 4.0
SPLIT_RISE_S = 0.070
SPLIT_OVERSHOOT_PCT = 14.0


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
    for key in ("rise_not_reached", "faults", "steps"):
        if strict and pil[key] != ref[key]:
            failures.append(f"{name}: {key} {pil[key]} != {ref[key]}")
    for key, tol in (("rise_s_per_step", rise_tol), ("overshoot_pct_per_step", over_tol)):
        worst = 0.0
        for a, b in zip(pil[key], ref[key]):
            if a is None or b is None:
                if strict and key == "rise_s_per_step" and (a is None) != (b is None):
                    failures.append(f"{name}: {key} reached in one run only")
                continue
            worst = max(worst, abs(a - b))
        diffs[key.replace("_per_step", "_max_difference")] = worst
        if worst > tol:
            failures.append(f"{name}: {key} differs by {worst:.4g} > {tol}")
    return diffs


def run_pil(a, failures):
    """Runs QEMU and the plant node; returns (the firmware's statistics, wall time)."""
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
        failures.append(f"the PIL run did not finish within {a.timeout} s")
        return {}, None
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

    return stats, wall_s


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
    p.add_argument("--compare-only", action="store_true",
                   help="do not run: compare the PIL run already in --out (qemu.log, pil.exact, the JSON)")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    failures = []

    if a.compare_only:
        text = open(os.path.join(a.out, "qemu.log")).read()
        stats = qemu_board.statistics(text) or {}
        prev = os.path.join(a.out, "pil_summary.json")
        wall_s = json.load(open(prev)).get("wall_s") if os.path.exists(prev) else None
    else:
        stats, wall_s = run_pil(a, failures)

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
    if wall_s is not None:
        print(f"PIL wall time {wall_s:.1f} s")
    pil_json = os.path.join(a.out, f"{a.scenario}_pil.json")
    if os.path.exists(pil_json) and len(refs) == 2:
        pil = json.load(open(pil_json))
        pil_rows = read_exact(os.path.join(a.out, "pil.exact"))
        summary["pil"] = pil
        summary["references"] = refs
        split_rows = read_exact(os.path.join(a.out, "ref_split.exact"))
        theta = max_theta_diff_deg(pil_rows, split_rows)
        if theta > SPLIT_THETA_DEG:
            failures.append(f"split: max |theta difference| {theta:.4g} deg > {SPLIT_THETA_DEG}")
        summary["vs_split"] = compare("split", pil, refs["split"], theta, SPLIT_RISE_S, SPLIT_OVERSHOOT_PCT,
                                      failures, True)
        ignored = []
        combined_rows = read_exact(os.path.join(a.out, "ref_combined.exact"))
        summary["vs_combined"] = compare("combined", pil, refs["combined"],
                                         max_theta_diff_deg(pil_rows, combined_rows), 1e9, 1e9, ignored, False)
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
        # mpc_overruns_168MHz: a solve longer than the MPC period at 168 MHz (one instruction per cycle). In QEMU's
        # lockstep a solve cannot overrun, so this count is what says the shipped controller (its work budget,
        # controller_tuned.ini) keeps its period on silicon.
        for key in ("mpc_overruns", "mpc_over_budget", "mpc_overruns_168MHz", "tick_overruns", "slcan_bad_lines",
                    "slcan_rx_dropped", "tx_dropped"):
            if stats.get(key, 0) != 0:
                failures.append(f"firmware {key} = {stats[key]}")
        if stats.get("tick_instructions_max", 0) > TICK_BUDGET_INSTRUCTIONS:
            failures.append(f"firmware tick_instructions_max {stats['tick_instructions_max']:.0f} > "
                            f"{TICK_BUDGET_INSTRUCTIONS}")
        if stats.get("worst_tick_0_instructions") != stats.get("tick_instructions_max"):
            failures.append("the firmware's longest tick (worst_tick_0) is not its tick_instructions_max")
    summary["failures"] = failures
    with open(os.path.join(a.out, "pil_summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else "FAILED")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())
