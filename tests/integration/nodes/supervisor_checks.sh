#!/usr/bin/env bash
# supervisor_checks.sh BIN_DIR OUT_DIR: the safety supervisor's sensor paths triggered over the bus, in one VM boot
# (runs inside ./softjoint vcan --; nodes_test.sh runs the log checks after it). The operator is cansend.
#   1. over-pressure: the plant's pressure sensor 0 drifts up 1000 kPa/s from plant time 3 s (sim_host/plant's
#      fault injection, --fault) while the joint runs closed loop (lockstep paced to the wall clock): fault with
#      the over-pressure bit, or the pressure-response bit (0x400) that the drift trips first (the loop vents
#      bladder 0 hard and its reading goes on rising; core/joint/plant_monitor), valves vent, clear_faults
#      refused while the reading stays high.
#   2. kill the plant node while the joint runs closed loop. In lockstep the plant's ticks are the controller's
#      clock, so the controller runs with a tick watchdog (--tick-timeout): without ticks it goes on on its own
#      clock, as a board's timer would. Stale pressure and IMU samples, fault with both stale bits, valves vent,
#      clear_faults refused while no samples come; a new plant node (real time), and clear_faults brings the
#      joint back to idle. At exit the controller prints its real-time loop's wake-up latency histogram.
# Each part captures the system bus with candump -l; nothing may be lost from it (candump_check.py account).
set -uo pipefail
bin="$1"; out="$2"
# shellcheck source=nodes_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/nodes_lib.sh"

note "1. over-pressure"
run=overpressure
start_capture "$run"
start_controller "$run" lockstep --set supervisor.command_timeout_s=2
start_plant "$run" lockstep --fault "sensor_drift 0 3.0 100 1000000"
hb="$(wait_state 1 60)"; [ "$(state_of "$hb")" = 1 ] || fail "the joint did not come up idle (heartbeat '$hb')"
operator_alive
cansend vcan0 023#0100000000000000; cansend vcan0 024#0100000000000000   # arm, hold pressures
hb="$(wait_state 3 10)"; [ "$(state_of "$hb")" = 3 ] || fail "no closed loop before the over-pressure ('$hb')"
hb="$(wait_state 4 60)"; expect_fault "$hb" $((16 | 1024)) "over-pressure"; expect_vent "over-pressure"
cansend vcan0 023#0200000000000000   # clear_faults: refused, the sensor still reads too high
snooze 0.5
hb="$(heartbeat)"; expect_fault "$hb" 16 "over-pressure, after clear_faults"
operator_silent
stop_plant
snooze 0.5
stop_controller
stop_capture
post_check account "$out/$run"

note "2. kill the plant node"
run=kill
start_capture "$run"
# Lockstep with a tick watchdog: 1 s of wall time without a tick (generous: the VM stalls), and the controller
# goes on on its own clock.
start_controller "$run" lockstep --tick-timeout 1 --set supervisor.command_timeout_s=2
start_plant "$run" lockstep
hb="$(wait_state 1 60)"; [ "$(state_of "$hb")" = 1 ] || fail "the joint did not come up idle (heartbeat '$hb')"
operator_alive
cansend vcan0 023#0100000000000000; cansend vcan0 024#0100000000000000   # arm, hold pressures
hb="$(wait_state 3 10)"; [ "$hb" = "3 0" ] || fail "no closed loop before the kill (heartbeat '$hb')"
kill -KILL "$plant"; wait "$plant" 2>/dev/null; plant=""
# The first fault heartbeat may carry either stale bit (the streams stop a tick or two apart); both are latched
# by the time of the heartbeat after clear_faults below.
hb="$(wait_state 4 15)"; expect_fault "$hb" 6 "plant killed"; expect_vent "plant killed"
grep -q "no lockstep tick" "$out/$run/controller.txt" || fail "the controller did not report the missing ticks"
cansend vcan0 023#0200000000000000   # clear_faults: refused, still no pressure samples
snooze 0.5
hb="$(heartbeat)"; expect_fault "$hb" 2 "plant killed, after clear_faults"; expect_fault "$hb" 4 "plant killed, the IMU too"
# A new plant node, in real time (the controller runs on its own clock now): samples come again.
start_plant "$run" realtime
cleared=0
for _ in $(seq 10); do
  # Under the emulated VM a real-time sample can come late and latch a stale fault again: retry.
  cansend vcan0 023#0200000000000000   # clear_faults
  hb="$(wait_state 1 2)"
  [ "$(state_of "$hb")" = 1 ] && { cleared=1; break; }
done
[ "$cleared" = 1 ] || fail "clear_faults never returned to idle with a new plant node (heartbeat '$hb')"
operator_silent
stop_plant
snooze 0.5
stop_controller
stop_capture
post_check account "$out/$run"
sed -n '/^# Total/,/^# Missed/p' "$out/$run/controller.txt" >&2
exit "$status"
