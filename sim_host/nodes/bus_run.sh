#!/usr/bin/env bash
# bus_run.sh BIN_DIR OUT_DIR SCENARIO [--duration S] [--progress S] VARIANT...
# Runs SCENARIO over vcan0/vcan1 in lockstep, once per VARIANT (mpc4, mpc2, mpc4_paper_model): a fresh
# controller node (with --trace) and the plant node, which merges the trace and writes
# OUT_DIR/SCENARIO_VARIANT.{csv,json,exact}. Meant to run under `./softjoint vcan --`.
set -euo pipefail
bin="$1"; out="$2"; scenario="$3"; shift 3
extra=()
while [ "$#" -gt 0 ]; do
  case "$1" in
    --duration|--progress) extra+=("$1" "$2"); shift 2 ;;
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
    *) echo "bus_run.sh: unknown variant $variant" >&2; exit 2 ;;
  esac
  trace="$out/${scenario}_${variant}.trace"
  "${pin[@]}" "$bin/softjoint_controller_node" --lockstep --trace "$trace" --idle-exit 3 ${SOFTJOINT_BUS_SPIN:+--spin} "${sets[@]}" \
    >"$out/controller_${variant}.log" 2>&1 &
  ctl=$!
  # The controller's sockets must be bound before the first frame: it says so once they are.
  for _ in $(seq 600); do
    grep -q '^\[controller\] node' "$out/controller_${variant}.log" 2>/dev/null && break
    kill -0 "$ctl" 2>/dev/null || { cat "$out/controller_${variant}.log" >&2; exit 1; }
    sleep 0.05
  done
  if ! "${pin[@]}" "$bin/softjoint_plant_node" --lockstep --scenario "$scenario" --mode "$mode" --variant "$variant" \
      --out "$out" "${extra[@]}" --controller-trace "$trace" --exact-log "$out/${scenario}_${variant}.exact" \
      --timeout 20 ${SOFTJOINT_BUS_SPIN:+--spin}; then
    status=1
  fi
  kill -TERM "$ctl" 2>/dev/null || true
  wait "$ctl" || true
  cat "$out/controller_${variant}.log" >&2
done
exit "$status"
