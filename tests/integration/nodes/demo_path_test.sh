#!/usr/bin/env bash
# demo_path_test.sh SOFTJOINT RELEASE_BIN FALLBACK_BIN OUT_DIR: the demo's path (./softjoint demo) on a short
# table1 (7 s simulated: the -60 deg hold and the first step), the way tools/verbs/demo goes: both nodes over vcan
# in lockstep (one VM boot) leaving a raw log and the controller's trace; natively, softjoint_bus_finish makes
# the outputs, the bus run must be bit-identical to the in-process run of the same bus-rounded scenario, and the
# summary must hold the step. The same with the controller node on the boards' split MPC schedule (--mpc split,
# JointApp's mailbox: the result applies at the next tick): bit-identical to softjoint_pil_reference --schedule
# split, the firmware's reference. Binaries as nodes_test.sh picks them.
set -uo pipefail
softjoint="$1"; release_bin="$2"; fallback_bin="$3"; out="$4"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="$release_bin"
for b in softjoint_plant_node softjoint_controller_node softjoint_bus_compare softjoint_bus_finish; do
  [ -x "$release_bin/$b" ] || bin="$fallback_bin"
done
[ "$bin" = "$release_bin" ] || echo "NOTE: no release node binaries in $release_bin; using $bin" >&2
rm -rf "$out"; mkdir -p "$out"
"$softjoint" vcan --timeout 400 -- "$here/../../../sim_host/nodes/bus_run.sh" "$bin" "$out" table1 --duration 7 \
  --raw-logs mpc4 mpc4_split || { echo "FAILED: the bus run" >&2; exit 1; }
for v in mpc4 mpc4_split; do
  "$bin/softjoint_bus_finish" --raw-log "$out/table1_$v.raw" --controller-trace "$out/table1_$v.trace" \
    --variant "$v" --out "$out" --exact-log "$out/table1_$v.exact" || { echo "FAILED: softjoint_bus_finish $v" >&2; exit 1; }
done
status=0
reference="$bin/softjoint_pil_reference"; [ -x "$reference" ] || reference="$fallback_bin/softjoint_pil_reference"
"$reference" --scenario table1 --mode mpc4 --duration 7 --schedule split --exact-log "$out/split_reference.exact" \
  --json "$out/split_reference.json" || { echo "FAILED: softjoint_pil_reference" >&2; status=1; }
if cmp -s "$out/split_reference.exact" "$out/table1_mpc4_split.exact"; then
  echo "table1 split schedule: bus run (--mpc split) vs softjoint_pil_reference --schedule split: BIT-IDENTICAL"
else
  echo "FAILED: the split-schedule bus run differs from the split reference ($(cmp "$out/split_reference.exact" \
    "$out/table1_mpc4_split.exact" 2>&1 | head -1))" >&2
  status=1
fi
grep -q 'mpc split' "$out/controller_mpc4_split.log" || { echo "FAILED: the split run's controller was not on --mpc split" >&2; status=1; }
"$bin/softjoint_bus_compare" --scenario table1 --mode mpc4 --duration 7 --out "$out/inprocess.exact" \
  --against "$out/table1_mpc4.exact" || { echo "FAILED: not bit-identical" >&2; status=1; }
/usr/bin/python3 - "$out/table1_mpc4.json" <<'PY' || status=1
import json, sys
s = json.load(open(sys.argv[1]))
# The step's metrics are the controller's business (tests/functional); here the summary must be there, cover the
# step and show no fault.
assert s["available"] and s["steps"] == 1 and s["faults"] == 0, s
fmt = lambda x: "not reached" if x is None else "%.3f" % x
print("short table1 over the bus: rise %s s, settling %s s, overshoot %s %%"
      % (fmt(s["rise_s"]), fmt(s["settling_s"]), fmt(s["overshoot_pct"])))
PY
rows="$(($(wc -l <"$out/table1_mpc4.csv") - 1))"
[ "$rows" = 7000 ] || { echo "FAILED: the CSV has $rows rows, not one per tick (7000)" >&2; status=1; }
exit "$status"
