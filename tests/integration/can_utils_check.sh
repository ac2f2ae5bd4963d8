#!/usr/bin/env bash
# can-utils on vcan0, as a user drives the joint: what cansend sends, candump (log format) prints, and candump's
# kernel filter passes only what it should. Needs vcan0 up: runs inside `./softjoint vcan --`.
set -euo pipefail
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT

raw_receivers() { cat /proc/net/can/rcvlist_* | grep -c ' raw$' || true; }
before="$(raw_receivers)"
timeout 20 candump -L -n 3 vcan0 >"$dir/all.log" &
all_pid=$!
timeout 20 candump -L -n 1 vcan0,7FF:7FF >"$dir/filtered.log" &
filtered_pid=$!
# Send only once both candumps have their sockets bound (each adds one receive-list entry), else frames are missed.
for _ in $(seq 200); do
  [ "$(raw_receivers)" -ge $((before + 2)) ] && break
  sleep 0.05
done

cansend vcan0 123#DEADBEEF
cansend vcan0 7FF#
cansend vcan0 000#0102030405060708
wait "$all_pid"
wait "$filtered_pid"

# candump -L lines are "(seconds.micros) vcan0 ID#DATA"; the stamp varies, the rest must not.
cut -d' ' -f2- "$dir/all.log" >"$dir/all.frames"
printf 'vcan0 123#DEADBEEF\nvcan0 7FF#\nvcan0 000#0102030405060708\n' >"$dir/all.expected"
cut -d' ' -f2- "$dir/filtered.log" >"$dir/filtered.frames"
printf 'vcan0 7FF#\n' >"$dir/filtered.expected"
status=0
diff -u "$dir/all.expected" "$dir/all.frames" || status=1
diff -u "$dir/filtered.expected" "$dir/filtered.frames" || status=1
grep -Eq '^\([0-9]+\.[0-9]{6}\) ' "$dir/all.log" || { echo "no kernel timestamps in candump -L output" >&2; status=1; }
[ "$status" = 0 ] && echo "can-utils check passed"
exit "$status"
