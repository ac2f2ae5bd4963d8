#!/usr/bin/env bash
# sim_inner.sh BIN OUT NODE DURATION [--set K=V]... -- [CMD...]: the body of ./softjoint sim, run where vcan0/vcan1
# are up (natively or in the VM). Starts the controller node and the paced plant node, waits for the joint's
# first heartbeat, runs CMD (or waits for DURATION s, 0 = until a signal), then stops the plant with SIGINT (it
# writes its logs) and the controller with SIGTERM (its counters line). Exit status: CMD's, else 0.
set -uo pipefail
bin="$1"; out="$2"; node="$3"; duration="$4"; shift 4
sets=()
while [ "$#" -gt 0 ] && [ "$1" != -- ]; do sets+=("$1"); shift; done
[ "$#" -gt 0 ] && shift
say() { printf '[sim] %s\n' "$*" >&2; }
pids=()
stop() {
  [ -n "${capture:-}" ] && kill -INT "$capture" 2>/dev/null
  [ -n "${plant:-}" ] && kill -INT "$plant" 2>/dev/null && wait "$plant" 2>/dev/null
  [ -n "${ctl:-}" ] && kill -TERM "$ctl" 2>/dev/null && wait "$ctl" 2>/dev/null
  [ -n "${capture:-}" ] && wait "$capture" 2>/dev/null
  plant=""; ctl=""; capture=""
}
trap 'stop; exit 130' INT TERM
trap stop EXIT
: >"$out/controller.txt"; : >"$out/plant.txt"
(cd "$out" && rm -f candump-*.log && exec candump -l vcan0) >/dev/null 2>&1 &
capture=$!
"$bin/softjoint_controller_node" --lockstep --node "$node" "${sets[@]}" >"$out/controller.txt" 2>&1 &
ctl=$!
for _ in $(seq 600); do grep -q '^\[controller\] node' "$out/controller.txt" && break; sleep 0.05; done
"$bin/softjoint_plant_node" --pace --scenario idle --no-operator --duration 1000000 --progress 10 --node "$node" \
  --variant sim --out "$out" >"$out/plant.txt" 2>&1 &
plant=$!
hb="$(printf '%03X' $(( node << 5 | 1 )))"
if ! candump -n 1 -T 60000 "vcan0,$hb:7FF" >/dev/null 2>&1; then
  say "no heartbeat from the joint within 60 s"; cat "$out/controller.txt" "$out/plant.txt" >&2; exit 1
fi
say "up: the joint (node $node) on vcan0, its plant on vcan1, at wall-clock pace; logs in $out"
status=0
if [ "$#" -gt 0 ]; then
  SOFTJOINT_SIM_OUT="$out" "$@"; status=$?
elif [ "$duration" != 0 ]; then
  sleep "$duration"
else
  say "Ctrl-C stops it"; while kill -0 "$plant" 2>/dev/null; do sleep 1; done
fi
stop
grep '^\[plant' "$out/plant.txt" | tail -n 2 >&2
mv "$out"/candump-*.log "$out/candump.log" 2>/dev/null
exit "$status"
