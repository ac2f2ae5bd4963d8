#!/usr/bin/env bash
# realtime_run.sh BIN_DIR SECONDS [MODE...]: the real-time jitter measurement, under `./softjoint vcan --`.
# For each MODE (1 hold pressures, 2 the MPC; default both) a real-time controller node (SCHED_FIFO 50, mlockall,
# 5 ms sensor age limit) and a real-time plant node run for SECONDS, the operator being cangen (heartbeat every
# 100 ms) and cansend (clear_faults, arm, mode, setpoint 0.3 rad, three times a second apart). Prints the
# controller's cyclictest-style summary (wake-up latency min / avg / max, 99 % / 99.9 %, missed deadlines), the
# histogram in four bands and its counters line. The full histograms are left in $TMPDIR or /tmp.
#   ./softjoint vcan --timeout 200 -- sim_host/nodes/realtime_run.sh build/host-release/sim_host/nodes 20
set -uo pipefail
bin="$1"; dur="$2"; shift 2
modes=("$@"); [ "${#modes[@]}" -gt 0 ] || modes=(1 2)
base="$(mktemp -d "${TMPDIR:-/tmp}/realtime_run.XXXXXX")"
for mode in "${modes[@]}"; do
  out="$base/mode$mode"; mkdir -p "$out"
  "$bin/softjoint_controller_node" --realtime --fifo 50 --mlockall --duration "$dur" --telemetry-hz 50 \
    --set supervisor.max_sensor_age_s=0.005 >"$out/controller.txt" 2>&1 &
  ctl=$!
  sleep 0.5
  "$bin/softjoint_plant_node" --realtime --scenario idle --no-operator --duration $((dur + 5)) --out "$out" \
    >"$out/plant.txt" 2>&1 &
  plant=$!
  cangen vcan0 -g 100 -I 02D -L 8 -D 0000000000000000 &
  hb=$!
  sleep 1
  for _ in 1 2 3; do
    cansend vcan0 023#0200000000000000; cansend vcan0 023#0100000000000000
    cansend vcan0 024#0${mode}00000000000000; cansend vcan0 025#B80B000088130000
    sleep 1
  done
  wait "$ctl"
  kill "$hb" "$plant" 2>/dev/null; wait "$hb" "$plant" 2>/dev/null
  echo "== mode $mode ($([ "$mode" = 1 ] && echo hold pressures || echo MPC)), $dur s, $(nproc) CPUs," \
       "clocksource $(cat /sys/devices/system/clocksource/clocksource0/current_clocksource 2>/dev/null)"
  grep -E "^# (Total|Min|Avg|Max|99|Missed)" "$out/controller.txt"
  awk '/^[0-9][0-9][0-9][0-9][0-9][0-9] / { b = $1 + 0; if (b < 100) a += $2; else if (b < 500) c += $2;
       else if (b < 1000) d += $2; else e += $2 }
       END { printf "wake-up latency: < 100 us %d, 100-499 us %d, 500-999 us %d, >= 1 ms %d\n", a, c, d, e }' \
    "$out/controller.txt"
  grep '^\[controller\] ticks' "$out/controller.txt"
done
echo "histograms: $base"
