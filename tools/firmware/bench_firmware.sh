#!/usr/bin/env bash
# The firmware suite of `./softjoint bench` (tools/verbs/bench firmware): builds the firmware images and the
# host programs, runs the full table1 processor-in-the-loop (softjoint_mps2_an386 in qemu-system-arm
# -icount shift=0 against the plant node, tests/pil/pil_closed_loop_test.py) and writes build/bench/firmware.json
# (tools/firmware/firmware_bench_json.py says what each field is and where it comes from).
#
#   SOFTJOINT_BENCH_SCENARIO   scenario for the PIL run (default table1; steps_short for a quick look)
#   SOFTJOINT_BENCH_FW_DIR     firmware build directory (default build/firmware)
#   SOFTJOINT_BENCH_BUILD_DIR  host build directory (default build/host-release)
source "$SOFTJOINT_ROOT/tools/verbs/lib.sh"
out_dir="$SOFTJOINT_ROOT/build/bench"
mkdir -p "$out_dir"
scenario="${SOFTJOINT_BENCH_SCENARIO:-table1}"
fw_dir="${SOFTJOINT_BENCH_FW_DIR:-$SOFTJOINT_ROOT/build/firmware}"
host_dir="${SOFTJOINT_BENCH_BUILD_DIR:-$SOFTJOINT_ROOT/build/host-release}"

[ -f "$fw_dir/build.ninja" ] || cmake --preset firmware -S "$SOFTJOINT_ROOT" -B "$fw_dir" >/dev/null
log "building the firmware images in $fw_dir"
cmake --build "$fw_dir" -j "$(jobs_count)"
[ -f "$host_dir/build.ninja" ] || cmake --preset host-release -S "$SOFTJOINT_ROOT" -B "$host_dir" >/dev/null
log "building the plant node and the PIL reference in $host_dir"
cmake --build "$host_dir" -j "$(jobs_count)" --target softjoint_plant_node softjoint_pil_reference

log "processor in the loop: $scenario, softjoint_mps2_an386 in QEMU (-icount shift=0) against the plant node"
pil_dir="$out_dir/firmware_pil"
rm -rf "$pil_dir"
set +e
"$SOFTJOINT_PYTHON" "$SOFTJOINT_ROOT/tests/pil/pil_closed_loop_test.py" \
  --image "$fw_dir/images/softjoint_mps2_an386.elf" \
  --plant-node "$host_dir/sim_host/nodes/softjoint_plant_node" \
  --reference "$host_dir/sim_host/nodes/softjoint_pil_reference" \
  --scenario "$scenario" --progress 10 --timeout 5400 --out "$pil_dir"
pil_status=$?
set -e
"$SOFTJOINT_PYTHON" "$SOFTJOINT_ROOT/tools/firmware/firmware_bench_json.py" --images "$fw_dir/images" \
  --pil "$pil_dir/pil_summary.json" --pil-status "$pil_status" --out "$out_dir/firmware.json"
log "wrote $out_dir/firmware.json"
exit "$pil_status"
