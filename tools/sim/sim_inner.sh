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
# SOFTJOINT_SIM_SPIN=1: both nodes busy-wait on their sockets instead of sleeping in poll() (each wake-up costs
# the emulated VM a lot; spinning wants a core per node).
spin=(); [ "${SOFTJOINT_SIM_SPIN:-0}" = 1 ] && spin=(--spin)
"$bin/softjoint_controller_node" --lockstep --node "$node" "${spin[@]}" "${sets[@]}" >"$out/controller.txt" 2>&1 &
ctl=$!
for _ in $(seq 600); do grep -q '^\[controller\] node' "$out/controller.txt" && break; sleep 0.05; done
# The plant keeps its log in memory (about 150 bytes a simulated millisecond): 20 minutes unless DURATION says.
sim_s=1200; [ "$duration" != 0 ] && sim_s="$duration"
"$bin/softjoint_plant_node" --pace "${spin[@]}" --scenario idle --no-operator --duration "$sim_s" --progress 10 --node "$node" \
  --variant sim --out "$out" >"$out/plant.txt" 2>&1 &
plant=$!
hb="$(printf '%03X' $(( node << 5 | 1 )))"
# (candump -T exits 0 on its timeout too: what counts is a frame on its output.)
if [ -z "$(candump -n 1 -T 60000 "vcan0,$hb:7FF" 2>/dev/null)" ]; then
  say "no heartbeat from the joint within 60 s"; cat "$out/controller.txt" "$out/plant.txt" >&2; exit 1
fi
say "up: the joint (node $node) on vcan0, its plant on vcan1, at wall-clock pace; logs in $out"
status=0
if [ "$#" -gt 0 ]; then
  SOFTJOINT_SIM_OUT="$out" "$@"; status=$?
else
  say "Ctrl-C stops it (or the end of the $sim_s s simulated)"; while kill -0 "$plant" 2>/dev/null; do sleep 1; done
fi
stop
grep '^\[plant' "$out/plant.txt" | tail -n 2 >&2
mv "$out"/candump-*.log "$out/candump.log" 2>/dev/null
exit "$status"
