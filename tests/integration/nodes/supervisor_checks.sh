#!/usr/bin/env bash
# supervisor_checks.sh BIN_DIR OUT_DIR: the controller node and the plant node on vcan0/vcan1, driven with
# can-utils as an operator would, in one VM boot. The nodes run in lockstep (the plant's ticks are the clock, as
# fast as the VM allows) except for the plant kill, which needs the controller's own real-time clock: under an
# emulated VM a 1 kHz loop misses deadlines and may see stale sensors before the kill (that check then only
# asserts the safe state at the end, and says so). Checks, in order:
#   1. arm, mpc mode, setpoint, move, disarm with cansend (heartbeat states, telemetry angle)
#   2. kill the plant node while closed loop -> stale sensors -> fault, valves vent
#   3. stop the operator heartbeats while armed -> command timeout -> fault
#   4. over-pressure (a drifting pressure sensor in the plant) -> fault, valves vent
#   5. garbage frames (cangen, random ids/lengths/data) -> counted, the joint keeps its heartbeat
#   6. a bus flood -> the joint keeps its heartbeat; ends in the safe state (emergency stop)
# The whole run is logged with `candump -l` (kept in OUT_DIR) and checked for dropped frames.
# Runs inside ./softjoint vcan --.
set -uo pipefail
bin="$1"; out="$2"
mkdir -p "$out"; rm -f "$out"/*.log
status=0
fail() { echo "FAILED: $*" >&2; status=1; }
note() { echo "--- $*" >&2; }

# -r: a socket buffer large enough for the flood (candump writes slower than cangen sends under TCG).
(cd "$out" && exec candump -d -r 33554432 -l vcan0 vcan1) >"$out/candump.stdout" 2>&1 &
dump=$!
ctl=""; plant=""; ophb=""
cleanup() {
  for p in $ophb $plant $ctl; do kill -TERM "$p" 2>/dev/null; done
  wait 2>/dev/null
}
trap cleanup EXIT

start_nodes() {  # start_nodes NAME lockstep|realtime [plant args...]
  local name="$1" timing="$2"; shift 2
  local rt=(); [ "$timing" = realtime ] && rt=(--fifo 50 --mlockall --duration 120)
  # Lockstep: both on one CPU (see sim_host/nodes/bus_run.sh: 3.6x faster under TCG).
  local pin=(); [ "$timing" = lockstep ] && command -v taskset >/dev/null && pin=(taskset -c 0)
  "${pin[@]}" "$bin/softjoint_controller_node" "--$timing" "${rt[@]}" --telemetry-hz 50 --set supervisor.command_timeout_s=2 >"$out/controller_$name.txt" 2>&1 &
  ctl=$!
  for _ in $(seq 600); do grep -q '^\[controller\] node' "$out/controller_$name.txt" && break; sleep 0.05; done
  local pace=(); [ "$timing" = lockstep ] && pace=(--pace)
  "${pin[@]}" "$bin/softjoint_plant_node" "--$timing" "${pace[@]}" --scenario idle --no-operator --duration 300 --out "$out/plant" "$@" \
    >"$out/plant_$name.txt" 2>&1 &
  plant=$!
}
stop_nodes() {
  for p in $ophb $plant $ctl; do kill -TERM "$p" 2>/dev/null; done
  for p in $ophb $plant $ctl; do wait "$p" 2>/dev/null; done
  ophb=""; plant=""; ctl=""
}
# Operator heartbeat every 100 ms until killed.
operator_alive() { (while :; do cansend vcan0 02D#0000000000000000; sleep 0.1; done) & ophb=$!; }
# Prints "STATE ERRORBITS" of the next heartbeat of node 1 (empty after 3 s without one).
heartbeat() {
  local line
  line="$(candump -n 1 -T 3000 vcan0,021:7FF 2>/dev/null)"
  [ -n "$line" ] || return 0
  # shellcheck disable=SC2086
  set -- $line  # vcan0 021 [8] b0 b1 ... b7; error_bits = bytes 2..5, little-endian
  echo "$((16#$4)) $((16#$9$8$7$6))"
}
# Waits up to $2 s for heartbeat state $1; prints the last "STATE ERRORBITS".
wait_state() {
  local want="$1" until=$(( $(date +%s) + $2 )) hb=""
  while [ "$(date +%s)" -le "$until" ]; do
    hb="$(heartbeat)"
    [ "${hb%% *}" = "$want" ] && break
  done
  echo "$hb"
}
# Valve commands of the next valve_command frame as "u0 u1".
valves() {
  candump -n 1 -T 3000 vcan1,030:7FF 2>/dev/null | /usr/bin/python3 -c '
import struct, sys
w = sys.stdin.read().split()
if len(w) >= 11:
    b = bytes(int(x, 16) for x in w[3:11]); print("%g %g" % struct.unpack("<ff", b))'
}
bit_set() { [ $(( $1 & $2 )) -ne 0 ]; }
arm_mpc() {
  cansend vcan0 023#0100000000000000   # arm
  sleep 0.3
  cansend vcan0 024#0200000000000000   # mode 2: mpc
  cansend vcan0 025#B80B000088130000   # setpoint: theta_goal 0.3 rad (3000 x 1e-4), P_S 50 kPa (5000 x 0.01)
}

note "1. arm, move and disarm with cansend"
start_nodes arm lockstep
hb="$(wait_state 1 60)"; [ "${hb%% *}" = 1 ] || fail "the joint did not come up idle (heartbeat '$hb')"
operator_alive
arm_mpc
hb="$(wait_state 3 20)"; [ "${hb%% *}" = 3 ] || fail "no closed loop after arm + mode (heartbeat '$hb')"
sleep 5
theta="$(candump -n 1 -T 3000 vcan0,027:7FF | /usr/bin/python3 -c '
import struct, sys
w = sys.stdin.read().split(); print(struct.unpack("<h", bytes(int(x, 16) for x in w[3:5]))[0] * 1e-4)')"
echo "telemetry theta after 5 s: $theta rad (goal 0.3)" >&2
/usr/bin/python3 -c "import sys; sys.exit(0 if abs($theta - 0.3) < 0.1 else 1)" || fail "the joint did not move to 0.3 rad ($theta)"
cansend vcan0 023#0000000000000000     # disarm
hb="$(wait_state 1 10)"; [ "${hb%% *}" = 1 ] || fail "disarm did not return to idle (heartbeat '$hb')"

stop_nodes

note "2. kill the plant node -> stale sensors -> fault (real time)"
start_nodes kill realtime
hb="$(wait_state 1 60)"
operator_alive
armed=0
for _ in 1 2 3 4 5; do  # the VM's latency may trip a stale fault first: clear it and try again
  cansend vcan0 023#0200000000000000   # clear faults
  sleep 0.3
  cansend vcan0 023#0100000000000000   # arm
  cansend vcan0 024#0100000000000000   # mode 1: hold pressures (no MPC: the cheapest tick)
  hb="$(wait_state 3 3)"
  [ "${hb%% *}" = 3 ] && { armed=1; break; }
done
kill -KILL "$plant"; wait "$plant" 2>/dev/null; plant=""
hb="$(wait_state 4 10)"
if [ "$armed" = 1 ]; then
  { [ "${hb%% *}" = 4 ] && bit_set "${hb#* }" 2; } || fail "no pressure-stale fault after the plant died ($hb)"
else
  echo "NOTE: the real-time controller never stayed armed in this VM (stale sensors from missed deadlines);" \
       "only the safe state after the kill is checked" >&2
fi
v="$(valves)"; [ "$v" = "-1 -1" ] || fail "valves not venting after the plant died ($v)"
stop_nodes

note "3. stop the operator heartbeats -> command timeout"
start_nodes timeout lockstep
hb="$(wait_state 1 60)"
operator_alive
arm_mpc
hb="$(wait_state 3 20)"; [ "${hb%% *}" = 3 ] || fail "no closed loop before the timeout check ($hb)"
kill -TERM "$ophb"; wait "$ophb" 2>/dev/null; ophb=""
hb="$(wait_state 4 10)"
{ [ "${hb%% *}" = 4 ] && bit_set "${hb#* }" 1; } || fail "no command-timeout fault ($hb)"
v="$(valves)"; [ "$v" = "-1 -1" ] || fail "valves not venting after the command timeout ($v)"
stop_nodes

note "4. over-pressure: pressure sensor 0 drifts up 1000 kPa/s from plant time 5 s"
start_nodes overpressure lockstep --fault "sensor_drift 0 5.0 100 1000000"
hb="$(wait_state 1 60)"
operator_alive
arm_mpc
hb="$(wait_state 4 120)"
{ [ "${hb%% *}" = 4 ] && bit_set "${hb#* }" 16; } || fail "no over-pressure fault ($hb)"
v="$(valves)"; [ "$v" = "-1 -1" ] || fail "valves not venting after over-pressure ($v)"
stop_nodes

note "5. garbage frames, 6. bus flood"
start_nodes garbage lockstep
hb="$(wait_state 1 60)"
cangen vcan0 -g 0 -n 3000 -I r -L r -D r -p 10 2>/dev/null
cangen vcan1 -g 0 -n 3000 -I r -L r -D r -p 10 2>/dev/null
hb="$(heartbeat)"; [ -n "$hb" ] || fail "no heartbeat after the garbage frames"
# Flood: 20000 back-to-back highest-priority frames (id 0x001, an unknown command of node 0).
cangen vcan0 -g 0 -n 20000 -I 1 -L 8 -D r -p 10 2>/dev/null
hb="$(heartbeat)"; [ -n "$hb" ] || fail "no heartbeat after the flood"
cansend vcan0 022#0000000000000000      # emergency stop
hb="$(wait_state 4 10)"
{ [ "${hb%% *}" = 4 ] && bit_set "${hb#* }" 128; } || fail "emergency stop not latched after garbage and flood ($hb)"
v="$(valves)"; [ "$v" = "-1 -1" ] || fail "valves not venting after the emergency stop ($v)"
stop_nodes
grep -h "malformed" "$out"/controller_garbage.txt >&2
grep -q "malformed [1-9]" "$out/controller_garbage.txt" || fail "the controller counted no malformed frames"

kill -INT "$dump"; wait "$dump" 2>/dev/null
log="$(ls "$out"/candump-*.log 2>/dev/null | head -1)"
if [ -z "$log" ]; then
  fail "no candump log"
else
  echo "candump log: $log, $(wc -l <"$log") frames" >&2
  if grep -q "DROPCOUNT" "$log" "$out/candump.stdout"; then fail "candump dropped frames: $(grep -h DROPCOUNT "$log" "$out/candump.stdout" | tail -1)"; fi
fi
for f in "$out"/controller_*.txt; do echo "== $f" >&2; grep -v "^[0-9]\{6\} " "$f" >&2; done
exit "$status"
