#!/usr/bin/env bash
# bus_run.sh BIN_DIR OUT_DIR SCENARIO [--duration S] [--progress S] [--raw-logs] VARIANT...
# Runs SCENARIO over vcan0/vcan1 in lockstep, once per VARIANT (mpc4, mpc2, mpc4_paper_model; mpc4_split: mpc4
# with the controller node on the boards' split MPC schedule, --mpc split): a fresh
# controller node (with --trace) and the plant node, which merges the trace and writes
# OUT_DIR/SCENARIO_VARIANT.{csv,json,exact}. Meant to run under `./softjoint vcan --`.
# --raw-logs: the plant node writes OUT_DIR/SCENARIO_VARIANT.raw instead and the caller makes the outputs from it
# and the trace with softjoint_bus_finish, outside the VM (where that takes a fraction of the time).
set -euo pipefail
bin="$1"; out="$2"; scenario="$3"; shift 3
extra=()
raw_logs=0
while [ "$#" -gt 0 ]; do
  case "$1" in
    --duration|--progress) extra+=("$1" "$2"); shift 2 ;;
    --raw-logs) raw_logs=1; shift ;;
    *) break ;;
  esac
done
mkdir -p "$out"
# Both nodes on one CPU: each tick is two wake-ups, and under an emulated VM a wake-up on another vCPU (an IPI)
# costs more than the tick's computation (measured: 5.7 ms/tick on two vCPUs, 1.6 ms pinned). SOFTJOINT_BUS_PIN=0
# turns it off.
pin=()
if [ "${SOFTJOINT_BUS_PIN:-1}" = 1 ] && command -v taskset >/dev/null; then pin=(taskset -c 0); fi
status=0
for variant in "$@"; do
  mode=mpc4; sets=()
  case "$variant" in
    mpc4) ;;
    mpc2) mode=mpc2 ;;
    mpc4_paper_model) sets=(--set mpc_model=paper) ;;
    mpc4_split) sets=(--mpc split) ;;
    *) echo "bus_run.sh: unknown variant $variant" >&2; exit 2 ;;
  esac
  trace="$out/${scenario}_${variant}.trace"
  # The controller writes its trace as it goes, a line per tick: into memory (tmpfs), moved to OUT_DIR at the end
  # (under the VM, OUT_DIR is on 9p, where many small writes are slow).
  live_trace="$trace"
  [ -d /dev/shm ] && [ -w /dev/shm ] && live_trace="$(mktemp /dev/shm/bus_run_trace.XXXXXX)"
  outputs=(--controller-trace "$live_trace" --exact-log "$out/${scenario}_${variant}.exact")
  [ "$raw_logs" = 1 ] && outputs=(--raw-log "$out/${scenario}_${variant}.raw")
  "${pin[@]}" "$bin/softjoint_controller_node" --lockstep --trace "$live_trace" --idle-exit 3 ${SOFTJOINT_BUS_SPIN:+--spin} "${sets[@]}" \
    >"$out/controller_${variant}.log" 2>&1 &
  ctl=$!
  # The controller's sockets must be bound before the first frame: it says so once they are.
  for _ in $(seq 600); do
    grep -q '^\[controller\] node' "$out/controller_${variant}.log" 2>/dev/null && break
    kill -0 "$ctl" 2>/dev/null || { cat "$out/controller_${variant}.log" >&2; exit 1; }
    sleep 0.05
  done
  if ! "${pin[@]}" "$bin/softjoint_plant_node" --lockstep --scenario "$scenario" --mode "$mode" --variant "$variant" \
      --out "$out" "${extra[@]}" "${outputs[@]}" \
      --timeout 20 ${SOFTJOINT_BUS_SPIN:+--spin}; then
    status=1
  fi
  kill -TERM "$ctl" 2>/dev/null || true
  wait "$ctl" || true
  [ "$live_trace" = "$trace" ] || { mv "$live_trace" "$trace" && chmod 644 "$trace"; }
  cat "$out/controller_${variant}.log" >&2
done
exit "$status"
