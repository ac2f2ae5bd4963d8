#!/usr/bin/env bash
# run_target.sh BIN CORPUS WORK SECONDS: one libFuzzer target for SECONDS, starting from the committed seed corpus
# CORPUS (read only: the inputs it finds go to WORK/new, crashes to WORK/artifacts). Writes WORK/result.json
# (inputs run, rate, findings) and prints one line; exits non-zero on a finding (libFuzzer's own status).
set -uo pipefail
bin="$1"; corpus="$2"; work="$3"; seconds="$4"
name="$(basename "$bin")"
if [ ! -x "$bin" ]; then
  echo "$name: $bin is missing; build the fuzz preset (./softjoint fuzz does)" >&2
  exit 1
fi
mkdir -p "$work/new" "$work/artifacts"
# Findings are this run's artifacts only (an earlier run's stay in the directory for inspection).
start_marker="$work/.run_started"
touch "$start_marker"
# Per-target libFuzzer flags (tests/fuzz/<target>.flags, one line), e.g. a shorter -max_len for the node.
flags_file="$(dirname "$corpus")/../$name.flags"
flags=(-max_len=4096)
if [ -f "$flags_file" ]; then read -r -a flags <"$flags_file"; fi
"$bin" -max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 "${flags[@]}" \
  -artifact_prefix="$work/artifacts/" "$work/new" "$corpus" >"$work/log.txt" 2>&1
rc=$?
stat() { sed -n "s/^stat::$1: *//p" "$work/log.txt" | tail -1; }
runs="$(stat number_of_executed_units)"; rate="$(stat average_exec_per_sec)"
findings="$(find "$work/artifacts" -type f -newer "$start_marker" | wc -l)"
seeds="$(find "$corpus" -type f | wc -l)"
printf '{"target": "%s", "seconds": %s, "inputs_run": %s, "inputs_per_s": %s, "seed_inputs": %s, "findings": %s, "exit_code": %s}\n' \
  "$name" "$seconds" "${runs:-0}" "${rate:-0}" "$seeds" "$findings" "$rc" >"$work/result.json"
echo "$name: ${runs:-0} inputs in ${seconds} s (${rate:-0}/s), ${findings} findings, exit ${rc}"
if [ "$rc" != 0 ] || [ "$findings" != 0 ]; then
  tail -40 "$work/log.txt" >&2
  exit 1
fi
