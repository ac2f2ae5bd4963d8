# shellcheck shell=bash
# nodes_lib.sh: sourced by the nodes integration scripts, which run inside `./softjoint vcan --` (vcan0 = system
# bus, vcan1 = plant I/O bus). It starts and stops the two nodes and candump captures, and reads the joint's
# heartbeat, telemetry and valve commands with can-utils, as an operator would. Node 1 throughout:
#   021 heartbeat (joint)   022 emergency_stop   023 arm_request (00 disarm, 01 arm, 02 clear_faults)
#   024 set_mode (01 hold, 02 mpc)   025 setpoint   027 telemetry_state (joint)   02D operator_heartbeat
#   02E command_ack (joint: the answer to every command)
#   030 valve_command (controller, plant bus)
# The caller sets: bin (the nodes' binaries), out (the output directory); and `set -uo pipefail`.
#
# Under the emulated VM, and more so on a loaded host, starting a process costs 0.1-0.5 s and python several
# seconds: the helpers here poll with shell builtins only (snooze, reads of a line-buffered candump's output), the
# operator heartbeat is one cangen, and the log checks run after the VM (post_check).

status=0
fail() { echo "FAILED: $*" >&2; status=1; }
note() { printf -- '--- %(%T)T %s\n' -1 "$*" >&2; }
# post_check ARGS...: a candump_check.py check to run after the VM, natively (python starts slowly in the emulated
# VM); nodes_test.sh runs them from $out/post_checks.
post_check() { printf '%q ' "$@" >>"$out/post_checks"; echo >>"$out/post_checks"; }

# snooze SECONDS: sleep without starting a process (a read that times out on a pipe nobody writes).
exec {snooze_fd}<> <(:)
snooze() { read -r -t "$1" -u "$snooze_fd" _ 2>/dev/null || true; }

ctl=""; plant=""; ophb=""; capture=""; watch=""; capture_dir=""; capture_name=""; watch_fd=""; watch_partial=""
stop_all() {
  for p in $ophb $plant $ctl $capture $watch; do kill -TERM "$p" 2>/dev/null; done
  wait 2>/dev/null
  [ -n "$capture_dir" ] && [ -d "$capture_dir" ] && rm -rf "$capture_dir"
}
trap stop_all EXIT

raw_receivers() { cat /proc/net/can/rcvlist_* 2>/dev/null | grep -c ' raw$' || true; }

# start_capture NAME: candump -l of the system bus (the plant I/O bus is the simulated board's wiring, 5 frames per
# tick: logging it too would slow the emulated VM several times) into guest memory (tmpfs; writing over 9p as it
# goes is slower), copied to $out/NAME/ by stop_capture. A large socket buffer, so a flood loses nothing here, and
# -d reports any drop. Returns once candump's socket is bound.
start_capture() {
  local before
  capture_dir="$(mktemp -d /dev/shm/nodes-capture.XXXXXX)"
  capture_name="$1"
  before="$(raw_receivers)"
  (cd "$capture_dir" && exec candump -d -r 33554432 -l vcan0) >"$capture_dir/candump.stdout" 2>&1 &
  capture=$!
  # The watcher: the joint's heartbeats and telemetry_state, line by line as they come, for heartbeat / theta.
  : >"$capture_dir/watch.txt"
  stdbuf -oL candump vcan0,021:7FF,027:7FF >"$capture_dir/watch.txt" 2>/dev/null &
  watch=$!
  exec {watch_fd}<"$capture_dir/watch.txt"
  watch_partial=""
  for _ in $(seq 200); do [ "$(raw_receivers)" -ge $((before + 2)) ] && break; snooze 0.05; done
}
# capture_log: the log being written (it may end in a partial line).
capture_log() { ls "$capture_dir"/candump-*.log 2>/dev/null | head -1; }
# stop_capture: ends candump (SIGINT flushes its log) and moves the capture to $out/NAME/.
stop_capture() {
  kill -INT "$capture" 2>/dev/null; wait "$capture" 2>/dev/null; capture=""
  kill -TERM "$watch" 2>/dev/null; wait "$watch" 2>/dev/null; watch=""
  exec {watch_fd}<&-
  mkdir -p "$out/$capture_name"
  mv "$capture_dir"/* "$out/$capture_name/" && rmdir "$capture_dir"
}

# start_controller NAME lockstep|realtime [ARGS...]: the controller node, its stderr in $out/NAME/controller.txt.
start_controller() {
  local name="$1" timing="$2"; shift 2
  mkdir -p "$out/$name"
  "$bin/softjoint_controller_node" "--$timing" --telemetry-hz 50 "$@" \
    >"$out/$name/controller.txt" 2>&1 &
  ctl=$!
  # The sockets are bound once it says so; frames sent before would not reach it.
  for _ in $(seq 400); do
    grep -q '^\[controller\] node' "$out/$name/controller.txt" && return 0
    kill -0 "$ctl" 2>/dev/null || break
    snooze 0.05
  done
  fail "the controller node did not start ($(cat "$out/$name/controller.txt"))"
}
# start_plant NAME lockstep|realtime [ARGS...]: the plant node on scenario idle with no operator of its own (the
# operator is this script); lockstep is paced to the wall clock, as the operator's timeouts are wall time.
start_plant() {
  local name="$1" timing="$2"; shift 2
  local pace=(); [ "$timing" = lockstep ] && pace=(--pace)
  "$bin/softjoint_plant_node" "--$timing" "${pace[@]}" --scenario idle --no-operator --duration 600 \
    --out "$out/$name" "$@" >>"$out/$name/plant.txt" 2>&1 &
  plant=$!
}
# stop_controller: SIGTERM; the controller prints its final counters line and must exit 0.
stop_controller() {
  kill -TERM "$ctl" 2>/dev/null
  wait "$ctl"; local rc=$?
  [ "$rc" = 0 ] || fail "the controller node exited with $rc"
  ctl=""
}
stop_plant() { kill -TERM "$plant" 2>/dev/null; wait "$plant" 2>/dev/null; plant=""; }

# The operator's heartbeat every 100 ms until operator_silent (one cangen, not a cansend per frame).
operator_alive() { cangen vcan0 -g 100 -I 02D -L 8 -D 0000000000000000 & ophb=$!; }
operator_silent() { [ -n "$ophb" ] && { kill -TERM "$ophb"; wait "$ophb" 2>/dev/null; }; ophb=""; }

# next_watched ID SECONDS: the data bytes ("b0 b1 .. b7") of the next frame with ID the watcher sees after
# everything it has seen so far; empty after SECONDS without one.
next_watched() {
  local id="$1" line
  # Skip what came before: the caller wants the joint's state from now on.
  while IFS= read -r -u "$watch_fd" line; do watch_partial=""; done
  watch_partial+="$line"
  local until=$(( EPOCHSECONDS + $2 ))
  while [ "$EPOCHSECONDS" -le "$until" ]; do
    if IFS= read -r -u "$watch_fd" line; then
      line="$watch_partial$line"; watch_partial=""
      # "  vcan0  021   [8]  01 00 00 00 00 00 00 2A"
      # shellcheck disable=SC2086
      set -- $line
      if [ "$#" -ge 11 ] && [ "$2" = "$id" ]; then shift 3; echo "$*"; return 0; fi
    else
      watch_partial+="$line"  # a line still being written, or nothing yet
      snooze 0.02
    fi
  done
}
# heartbeat: "STATE ERRORBITS" of the next heartbeat of node 1 (empty after 3 s without one).
heartbeat() {
  local b
  b="$(next_watched 021 3)"
  [ -n "$b" ] || return 0
  # shellcheck disable=SC2086
  set -- $b  # state b0, error_bits b2..b5 little-endian
  echo "$((16#$1)) $((16#$6$5$4$3))"
}
# wait_state STATE SECONDS: polls the heartbeat until it shows STATE; prints the last "STATE ERRORBITS".
wait_state() {
  local want="$1" until=$(( EPOCHSECONDS + $2 )) hb=""
  while [ "$EPOCHSECONDS" -le "$until" ]; do
    hb="$(heartbeat)"
    [ "${hb%% *}" = "$want" ] && break
  done
  echo "$hb"
}
# state_of "STATE ERRORBITS" / bits_of ...: the two fields.
state_of() { echo "${1%% *}"; }
bits_of() { [ -n "$1" ] && echo "${1#* }" || echo 0; }
# expect_fault HB MASK WHAT: the heartbeat shows the fault state with one of MASK's error bits latched.
expect_fault() {
  local hb="$1" mask="$2" what="$3"
  if [ "$(state_of "$hb")" != 4 ] || [ $(( $(bits_of "$hb") & mask )) -eq 0 ]; then
    fail "$what: no fault with any of the error bits 0x$(printf %x "$mask") latched (heartbeat '$hb')"
    return 1
  fi
  echo "$what: fault, error bits 0x$(printf %x "$(bits_of "$hb")")" >&2
}
# valves: the next valve_command's data bytes as hex ("0000803F0000803F"); the safe state vents both valves:
# valve_0 = valve_1 = -1.0f, which is 000080BF000080BF little-endian. (Shell only, no python: starting python in
# the emulated VM takes long.)
kVentValves=000080BF000080BF
valves() {
  local line; line="$(candump -n 1 -T 3000 vcan1,030:7FF 2>/dev/null)"
  # shellcheck disable=SC2086
  set -- $line
  [ "$#" -ge 11 ] && echo "$4$5$6$7$8$9${10}${11}"
}
expect_vent() {
  local v; v="$(valves)"
  [ "$v" = "$kVentValves" ] || { fail "$1: the valves do not vent (valve_command data '$v')"; return 1; }
}
# theta: telemetry theta of the next telemetry_state frame, in its wire unit 1e-4 rad (a signed integer).
theta() {
  local b v
  b="$(next_watched 027 3)"
  [ -n "$b" ] || { echo none; return; }
  # shellcheck disable=SC2086
  set -- $b
  v=$((16#$2$1)); [ "$v" -gt 32767 ] && v=$((v - 65536))
  echo "$v"
}
# wait_theta GOAL SECONDS (1e-4 rad): polls the telemetry until theta is within 500 (0.05 rad) of GOAL; prints the
# last theta and returns 1 if it never got there.
wait_theta() {
  local goal="$1" until=$(( EPOCHSECONDS + $2 )) th=none d
  while [ "$EPOCHSECONDS" -le "$until" ]; do
    th="$(theta)"
    if [ "$th" != none ]; then
      d=$((th - goal)); [ "$d" -lt 0 ] && d=$((-d))
      [ "$d" -lt 500 ] && { echo "$th"; return 0; }
    fi
  done
  echo "$th"; return 1
}
# counters: asks the controller (SIGUSR1) for its counters line and prints it.
counters() {
  local f="$1" n
  n="$(grep -c '^\[controller\] ticks' "$f")"
  kill -USR1 "$ctl" 2>/dev/null
  for _ in $(seq 100); do
    [ "$(grep -c '^\[controller\] ticks' "$f")" -gt "$n" ] && break
    snooze 0.05
  done
  grep '^\[controller\] ticks' "$f" | tail -1
}
# count KEY LINE: the number after "KEY " in a counters line (KEY: malformed, unknown, ignored, ticks, ...).
count() { echo "$2" | sed -n "s/.*[ ,(]$1 \([0-9]*\).*/\1/p" | head -1; }
