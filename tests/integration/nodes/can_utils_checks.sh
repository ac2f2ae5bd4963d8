#!/usr/bin/env bash
# can_utils_checks.sh BIN_DIR OUT_DIR: the joint driven with can-utils only, as an operator would, in one VM boot
# (runs inside ./softjoint vcan --). One controller node and one plant node, in lockstep paced to the wall clock
# (the operator's timeouts are wall time), the whole session captured with `candump -l`:
#   1. arm, mpc mode, setpoint (cansend, as sim_host/nodes/README.md shows): the heartbeat goes armed -> closed
#      loop, telemetry shows the joint at the goal; disarm: idle. candump -l records the operator's frames
#   2. ... and canplayer replays that log: the joint goes through closed loop and back to idle again
#   3. garbage while closed loop (wrong length, out of range, NaN, unknown ids, another node's, NaN on the plant
#      bus): each counted as exactly what it is, the joint keeps control, no fault
#   4. a flood of 20000 back-to-back frames: the heartbeat goes on; the joint is still in closed loop or, if the
#      flood starved the operator's heartbeats, faulted with the command timeout only
#   5. emergency stop with no payload (`022#`): fault bit latched, valves vent, counted as an odd stop; arm is
#      refused (fault_latched) until an explicit clear_faults
#   6. a setpoint sent while idle is not executed by the next arm + mpc: the joint holds where it was
#   7. the operator falls silent while closed loop: command timeout fault, valves vent, still latched when the
#      operator is back, cleared only by clear_faults
# Every command of the session (garbage included) has its command_ack in the log, every param_request its
# param_response (candump_check.py acks).
# Finally nothing may be lost: every heartbeat and telemetry frame the controller sent is in the candump log with
# consecutive heartbeat counters, and every frame on the buses was read by the controller or counted as dropped
# by its socket (candump_check.py account, run after the VM by nodes_test.sh, as the replay's state check).
set -uo pipefail
bin="$1"; out="$2"
# shellcheck source=nodes_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/nodes_lib.sh"
run=session

start_capture "$run"
start_controller "$run" lockstep --set supervisor.command_timeout_s=1
start_plant "$run" lockstep
hb="$(wait_state 1 60)"; [ "$(state_of "$hb")" = 1 ] || fail "the joint did not come up idle (heartbeat '$hb')"
operator_alive

note "1. arm, move and disarm with cansend, recorded with candump -l"
mkdir -p "$out/recorded"
# The operator's frames of node 1 only (arm_request, set_mode, setpoint, operator_heartbeat).
before="$(raw_receivers)"
(cd "$out/recorded" && exec candump -l vcan0,023:7FF,024:7FF,025:7FF,02D:7FF) >/dev/null 2>&1 &
recorder=$!
for _ in $(seq 200); do [ "$(raw_receivers)" -gt "$before" ] && break; snooze 0.05; done
cansend vcan0 023#0100000000000000   # arm
hb="$(wait_state 2 10)"; [ "$(state_of "$hb")" = 2 ] || fail "arm: no armed state (heartbeat '$hb')"
cansend vcan0 024#0200000000000000   # mode 2: the position + stiffness MPC
cansend vcan0 025#B80B000088130000   # setpoint: theta_goal 0.3 rad (3000 x 1e-4), P_S 50 kPa (5000 x 0.01)
hb="$(wait_state 3 10)"; [ "$(state_of "$hb")" = 3 ] || fail "no closed loop after arm + mode (heartbeat '$hb')"
th="$(wait_theta 3000 15)" || fail "the joint did not move to 0.3 rad (telemetry theta $th x 1e-4 rad)"
echo "telemetry theta: $th x 1e-4 rad (goal 0.3 rad)" >&2
cansend vcan0 023#0000000000000000   # disarm
hb="$(wait_state 1 10)"; [ "$(state_of "$hb")" = 1 ] || fail "disarm did not return to idle (heartbeat '$hb')"
kill -INT "$recorder"; wait "$recorder" 2>/dev/null   # candump writes the rest of its log at exit

note "2. replay that log with canplayer"
recorded="$(ls "$out"/recorded/candump-*.log 2>/dev/null | head -1)"
if [ -z "$recorded" ] || ! grep -q "vcan0 023#01" "$recorded" || ! grep -q "vcan0 023#00" "$recorded"; then
  fail "the recorded log lacks the arm or the disarm frame (${recorded:-no log})"
fi
echo "replaying $(wc -l <"$recorded") operator frames" >&2
t_begin="$EPOCHREALTIME"
canplayer -I "$recorded" || fail "canplayer failed"
hb="$(wait_state 1 10)"
t_end="$EPOCHREALTIME"
[ "$(state_of "$hb")" = 1 ] || fail "the replay did not end idle (heartbeat '$hb')"
# During the replay the joint must go through closed loop (3) and end idle (1).
post_check states "$out/$run/$(basename "$(capture_log)")" --from "$t_begin" --to "$t_end" --expect '(.* )?3 (.* )?1'

note "3. garbage frames while closed loop (holding pressures: the cheapest mode in the emulated VM)"
cansend vcan0 023#0100000000000000; cansend vcan0 024#0100000000000000   # arm, mode 1: hold pressures
hb="$(wait_state 3 10)"; [ "$(state_of "$hb")" = 3 ] || fail "no closed loop before the garbage (heartbeat '$hb')"
before="$(counters "$out/$run/controller.txt")"
cangen vcan0 -n 50 -g 0 -I 025 -L 4 -D B80B0000          # setpoint of the wrong length: malformed
cangen vcan0 -n 50 -g 0 -I 03F -L 8 -D 0000000000000000  # command 0x1F of node 1 exists not: unknown
cansend vcan0 025#409C000088130000    # setpoint 4.0 rad, outside [-pi, pi]: malformed
cansend vcan0 02B#010300000000C07F    # param set command_timeout_s = NaN: malformed (param_response out_of_range)
cansend vcan0 02B#050300000000803F    # param op 5 (no such op): malformed (param_response bad_op)
cansend vcan0 043#0100000000000000    # arm for node 2: ignored
cansend vcan1 031#0000C07F0000C07F    # a NaN pressure sample on the plant bus: malformed
snooze 0.5
after="$(counters "$out/$run/controller.txt")"
for k in malformed:54 unknown:50 ignored:1; do
  d=$(( $(count "${k%%:*}" "$after") - $(count "${k%%:*}" "$before") ))
  [ "$d" = "${k#*:}" ] || fail "garbage: ${k%%:*} frames counted $d, sent ${k#*:}"
done
hb="$(heartbeat)"
[ "$hb" = "3 0" ] || fail "the garbage disturbed the joint (heartbeat '$hb', want closed loop without faults)"

note "4. flood: 20000 back-to-back frames of the highest priority (id 0x001, node 0: unknown)"
cangen vcan0 -g 0 -p 10 -n 20000 -I 001 -L 8 -D r
hb="$(heartbeat)"; [ -n "$hb" ] || fail "no heartbeat after the flood"
case "$hb" in
  "3 0") echo "flood: the joint kept closed loop" >&2 ;;
  "4 1") echo "flood: the operator's heartbeats were starved: command timeout" >&2 ;;
  *) fail "flood: neither closed loop nor a command-timeout fault (heartbeat '$hb')" ;;
esac

note "5. emergency stop with no payload; arm refused until clear_faults"
before="$(counters "$out/$run/controller.txt")"
cansend vcan0 022#                   # emergency stop, zero length: the id alone stops the joint
hb="$(wait_state 4 10)"; expect_fault "$hb" 128 "emergency stop (022#)"; expect_vent "emergency stop (022#)"
after="$(counters "$out/$run/controller.txt")"
d=$(( $(count stops "$after") - $(count stops "$before") ))
[ "$d" = 1 ] || fail "the zero-length emergency stop was not counted as odd (odd stops +$d)"
cansend vcan0 023#0100000000000000   # arm: refused, a fault is latched
snooze 0.5
hb="$(heartbeat)"; expect_fault "$hb" 128 "emergency stop, after an arm request"
cansend vcan0 023#0200000000000000   # clear_faults
hb="$(wait_state 1 10)"; [ "$hb" = "1 0" ] || fail "clear_faults did not return to idle (heartbeat '$hb')"

note "6. a setpoint sent while idle is not executed after arming"
th0="$(theta)"
cansend vcan0 025#78ECFFFF88130000   # setpoint while idle: theta_goal -0.5 rad (-5000 x 1e-4), P_S 50 kPa
snooze 0.3
cansend vcan0 023#0100000000000000; cansend vcan0 024#0200000000000000   # arm, mpc
hb="$(wait_state 3 10)"; [ "$(state_of "$hb")" = 3 ] || fail "no closed loop after arm + mpc (heartbeat '$hb')"
snooze 3
th="$(theta)"
echo "idle setpoint -0.5 rad: theta at arm $th0, 3 s after arm + mpc $th (x 1e-4 rad)" >&2
if [ "$th" = none ] || [ "$th0" = none ] || [ $(( th - th0 )) -lt -1000 ] || [ $(( th - th0 )) -gt 1000 ]; then
  fail "after arm + mpc the joint left its angle ($th0 -> $th x 1e-4 rad): the idle setpoint ran"
fi
cansend vcan0 023#0000000000000000   # disarm
hb="$(wait_state 1 10)"; [ "$(state_of "$hb")" = 1 ] || fail "disarm did not return to idle (heartbeat '$hb')"

note "7. the operator falls silent while closed loop -> command timeout (1 s)"
cansend vcan0 023#0100000000000000; cansend vcan0 024#0100000000000000   # arm, hold pressures
hb="$(wait_state 3 10)"; [ "$(state_of "$hb")" = 3 ] || fail "no closed loop before the timeout (heartbeat '$hb')"
operator_silent
hb="$(wait_state 4 10)"; expect_fault "$hb" 1 "command timeout"; expect_vent "command timeout"
operator_alive
snooze 1
hb="$(heartbeat)"; expect_fault "$hb" 1 "command timeout, the operator back"
cansend vcan0 023#0200000000000000   # clear_faults
hb="$(wait_state 1 10)"; [ "$hb" = "1 0" ] || fail "clear_faults after the timeout did not return to idle ('$hb')"

note "nothing lost"
operator_silent
stop_plant
snooze 0.5   # the controller reads what is still queued for it
stop_controller
session_log="$(basename "$(capture_log)")"
stop_capture
post_check account "$out/$run"
post_check acks "$out/$run/$session_log" --expect-reason malformed --expect-reason out_of_range \
  --expect-reason fault_latched --expect-reason bad_op
grep '^\[controller\] ticks' "$out/$run/controller.txt" | tail -1 >&2
exit "$status"
