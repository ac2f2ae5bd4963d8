#!/usr/bin/env bash
# demo_path_test.sh SOFTJOINT BIN_DIR OUT_DIR: the demo's path on a short table1 (7 s simulated: the -60 deg hold
# and the first step): both nodes over vcan in lockstep (one VM boot), then, natively, the bus run must be
# bit-identical to the in-process run of the same bus-rounded scenario, and the summary must hold the step.
set -uo pipefail
softjoint="$1"; bin="$2"; out="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
rm -rf "$out"; mkdir -p "$out"
"$softjoint" vcan --timeout 600 -- "$here/../../../sim_host/nodes/bus_run.sh" "$bin" "$out" table1 --duration 7 mpc4 \
  || { echo "FAILED: the bus run" >&2; exit 1; }
status=0
"$bin/softjoint_bus_compare" --scenario table1 --mode mpc4 --duration 7 --out "$out/inprocess.exact" \
  --against "$out/table1_mpc4.exact" || { echo "FAILED: not bit-identical" >&2; status=1; }
/usr/bin/python3 - "$out/table1_mpc4.json" <<'PY' || status=1
import json, sys
s = json.load(open(sys.argv[1]))
assert s["available"] and s["steps"] == 1, s
assert s["rise_s"] is not None and 0.05 < s["rise_s"] < 1.5, s
assert s["faults"] == 0, s
print("short table1 over the bus: rise %.3f s, overshoot %.1f %%" % (s["rise_s"], s["overshoot_pct"]))
PY
[ -s "$out/table1_mpc4.csv" ] || { echo "FAILED: no CSV" >&2; status=1; }
exit "$status"
