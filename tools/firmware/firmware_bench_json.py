#!/usr/bin/python3
"""Write build/bench/firmware.json for `./softjoint bench firmware`.

    firmware_bench_json.py --images FW_BUILD/images --pil PIL_DIR/pil_summary.json --pil-status N --out FILE

Fields (sizes from the images' .size.json, made by cmake/SoftjointFirmware.cmake on every build):
  flash_bytes, ram_bytes        the stm32f405 image softjoint_stm32f405 (the real board): flash and static RAM
                                (.data + .bss); null if that image was not built
  stack_bytes                   the stack high-water mark measured by stack painting on the PIL run of the same
                                application on mps2_an386 (softjoint_mps2_an386 under QEMU): the deepest stack
                                of the run, boot (JointController::configure) included; the firmware prints the
                                boot's and the running joint's separately (mps2_an386.statistics)
  tick_instructions_max         the longest inner tick of the PIL run, in instructions (qemu -icount shift=0:
                                1 instruction = 1 ns; APB timer 1 counts in steps of 40 instructions)
  tick_instructions_mean        the mean inner tick of the run
  tick_worst                    the run's longest ticks, longest first (fw::app::TickProfile, joint_app.hpp): the
                                tick's index, its instructions, those of its phases (plant_rx: the plant frames
                                decoded; system_rx: the mailbox taken, the system-bus frames handled and answered;
                                control: the controller's tick with the heartbeat and telemetry queued; tx: the MPC
                                request handed over, the frames sent, the watchdog), the frames taken and sent, and
                                its events (MPC result arrived / applied / requested, heartbeat, telemetry, state
                                change, lockstep)
  mpc_instructions_median, _max the MPC solves of the PIL run (median from a log histogram, within 3.1 %;
                                max exact to 40 instructions)
  mpc_budget_exhausted          solves of the PIL run that ran out of their work budget (best feasible plan used)
  mpc_over_budget               solves whose measured instructions exceeded the work budget (must be 0)
  mpc_overruns                  MPC steps skipped because the previous solve still held the mailbox (QEMU time)
  mpc_overruns_168MHz           solves longer than the MPC period at 168 MHz, one instruction per cycle
  mps2_an386                    the mps2 image's own sizes and the rest of its statistics
  pil                           the PIL run's metrics, the references' and the differences (pil_summary.json)
"""
import argparse
import json
import os


def size_json(images, name):
    path = os.path.join(images, f"{name}.size.json")
    return json.load(open(path)) if os.path.exists(path) else None


# fw::app::TickEvent bits (firmware/app/include/softjoint_fw/app/joint_app.hpp), in their order.
TICK_EVENTS = ("mpc_arrived", "mpc_applied", "mpc_requested", "heartbeat", "telemetry", "state_change", "lockstep")
TICK_FIELDS = ("index", "instructions", "plant_rx", "system_rx", "control", "tx", "plant_frames", "system_frames",
               "frames_sent")


def worst_ticks(fw):
    """The board's worst_tick_<rank>_<field> statistics as a list, longest first (filled ranks only)."""
    ticks = []
    rank = 0
    while f"worst_tick_{rank}_instructions" in fw:
        t = {field: int(fw.get(f"worst_tick_{rank}_{field}", 0)) for field in TICK_FIELDS}
        bits = int(fw.get(f"worst_tick_{rank}_events", 0))
        t["events"] = [name for i, name in enumerate(TICK_EVENTS) if bits & (1 << i)]
        if t["instructions"] > 0:
            ticks.append(t)
        rank += 1
    return ticks


def max_or_none(*values):
    known = [v for v in values if v is not None]
    return max(known) if known else None


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--images", required=True)
    p.add_argument("--pil", required=True)
    p.add_argument("--pil-status", type=int, default=0)
    p.add_argument("--out", required=True)
    a = p.parse_args()
    stm32 = size_json(a.images, "softjoint_stm32f405")
    mps2 = size_json(a.images, "softjoint_mps2_an386")
    pil = json.load(open(a.pil)) if os.path.exists(a.pil) else {}
    fw = pil.get("firmware", {})

    def stat(key):
        v = fw.get(key)
        return int(v) if v is not None else None

    out = {
        "flash_bytes": stm32["flash_bytes"] if stm32 else None,
        "ram_bytes": stm32["ram_bytes"] if stm32 else None,
        "stack_bytes": max_or_none(stat("stack_high_water_boot_bytes"), stat("stack_high_water_run_bytes"),
                                   stat("stack_high_water_bytes")),
        "tick_instructions_max": stat("tick_instructions_max"),
        "tick_instructions_mean": fw.get("tick_instructions_mean"),
        "tick_worst": worst_ticks(fw),
        "mpc_instructions_median": stat("mpc_instructions_median"),
        "mpc_instructions_max": stat("mpc_instructions_max"),
        "mpc_budget_exhausted": stat("mpc_budget_exhausted"),
        "mpc_over_budget": stat("mpc_over_budget"),
        "mpc_overruns": stat("mpc_overruns"),
        "mpc_overruns_168MHz": stat("mpc_overruns_168MHz"),
        "sources": {
            "flash_bytes": "softjoint_stm32f405.size.json" if stm32 else "softjoint_stm32f405 not built",
            "ram_bytes": "softjoint_stm32f405.size.json (static: .data + .bss)" if stm32 else "not built",
            "stack_bytes": "stack painting, softjoint_mps2_an386 PIL run (same application)",
            "instructions": "softjoint_mps2_an386 PIL run, qemu-system-arm -icount shift=0",
        },
        "stm32f405": stm32,
        "mps2_an386": {"size": mps2, "statistics": fw},
        "pil": {k: pil.get(k) for k in ("scenario", "wall_s", "pil", "references", "vs_split", "vs_combined",
                                        "failures")},
        "pil_passed": a.pil_status == 0,
    }
    with open(a.out, "w") as f:
        json.dump(out, f, indent=2)
    print(json.dumps({k: out[k] for k in ("flash_bytes", "ram_bytes", "stack_bytes", "tick_instructions_max",
                                          "tick_instructions_mean",
                                          "mpc_instructions_median", "mpc_instructions_max",
                                          "mpc_budget_exhausted", "mpc_over_budget", "mpc_overruns",
                                          "mpc_overruns_168MHz", "pil_passed")},
                     indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
