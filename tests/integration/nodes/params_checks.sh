#!/usr/bin/env bash
# params_checks.sh BIN_DIR OUT_DIR: the controller node's parameter storage (--params FILE, the flash record's
# format: sim_host/nodes/linux_port.hpp) over the bus, in one VM boot (runs inside ./softjoint vcan --). The
# controller and a plant node in lockstep; the operator is cansend:
#   1. first start, no file: every heartbeat says stored_params none; a param set of telemetry_rate_hz to 20 Hz
#      (cansend) is accepted and stored in the file
#   2. restart: the start line and every heartbeat say stored_params applied, a param get answers 20 Hz
#   3. the file with one bit flipped: refused on stderr (CRC mismatch), the defaults run (a get answers 50 Hz, the
#      command line's rate), every heartbeat says stored_params refused
#   4. a valid record of another schema version: refused on stderr (schema), the defaults, stored_params refused
# Each part's system bus is captured with candump -l; nothing may be lost from it (candump_check.py account).
set -uo pipefail
bin="$1"; out="$2"
# shellcheck source=nodes_lib.sh
source "$(dirname "${BASH_SOURCE[0]}")/nodes_lib.sh"
file="$out/params.rec"
rm -f "$file"

# heartbeat_stored: stored_params of the next heartbeat (byte 6, bits 4..5: 0 none, 1 applied, 2 refused).
heartbeat_stored() {
  local b
  b="$(next_watched 021 3)"
  [ -n "$b" ] || { echo none; return; }
  # shellcheck disable=SC2086
  set -- $b
  echo $(( (16#$7 >> 4) & 3 ))
}
# boot NAME: controller (with the parameter file) and plant, until the joint is idle.
boot() {
  run="$1"
  start_capture "$run"
  start_controller "$run" lockstep --params "$file"
  start_plant "$run" lockstep
  hb="$(wait_state 1 60)"; [ "$(state_of "$hb")" = 1 ] || fail "$run: the joint did not come up idle ('$hb')"
}
# expect_stored NAME WANT: three heartbeats in a row carry stored_params WANT.
expect_stored() {
  local s
  for _ in 1 2 3; do
    s="$(heartbeat_stored)"
    [ "$s" = "$2" ] || { fail "$1: heartbeat stored_params $s, expected $2"; return 1; }
  done
  echo "$1: stored_params $2 in every heartbeat" >&2
}
# param_get_rate: asks for telemetry_rate_hz (id 2); the param_response goes to the capture (checked after it).
param_get_rate() { cansend vcan0 02B#0002000000000000; snooze 0.5; }
# shutdown NAME: stops both nodes and the capture, queues the capture's account check.
shutdown() {
  stop_plant
  snooze 0.5
  stop_controller
  log="$(basename "$(capture_log)")"
  stop_capture
  post_check account "$out/$1"
}
# expect_response NAME HEX: the capture of NAME holds a param_response (02C) with these data bytes.
expect_response() {
  grep -q " vcan0 02C#$2\$" "$out/$1/$log" || fail "$1: no param_response 02C#$2 in the capture"
}

note "1. no file: the defaults; a param set is stored"
boot first
expect_stored first 0
# param_request set (op 1) telemetry_rate_hz (id 2) = 20.0 (float 0x41A00000, little-endian)
cansend vcan0 02B#010200000000A041
snooze 1
shutdown first
expect_response first 010200000000A041   # set, id 2, status ok, 20.0
[ -s "$file" ] || fail "no parameter file after the set"
grep -q 'stored params none' "$out/first/controller.txt" || fail "first: the counters do not say stored params none"

note "2. restart: the stored rate is applied"
boot restart
grep -q '(stored applied)' "$out/restart/controller.txt" || fail "restart: the start line does not say stored applied"
expect_stored restart 1
param_get_rate
shutdown restart
expect_response restart 000200000000A041   # get, id 2, status ok, 20.0

note "3. one bit of the record flipped: refused, the defaults"
good="$out/params.good"; cp "$file" "$good"
size="$(stat -c %s "$file")"
# The last entry's value, 6 bytes from the end: xor its low bit.
byte="$(od -An -tu1 -j $((size - 6)) -N1 "$file" | tr -d ' ')"
printf "$(printf '\\%03o' $((byte ^ 1)))" | dd of="$file" bs=1 seek=$((size - 6)) conv=notrunc 2>/dev/null
boot crc
grep -q 'parameter file .* refused: parameter record CRC mismatch; running the defaults' "$out/crc/controller.txt" ||
  fail "crc: no refusal on stderr ($(head -3 "$out/crc/controller.txt"))"
expect_stored crc 2
param_get_rate
shutdown crc
expect_response crc 0002000000004842   # get, id 2, status ok, 50.0 (0x42480000): the command line's rate

note "4. a valid record of another schema version: refused"
# The good record with schema word 0 and its CRC-32 recomputed (zlib's CRC-32 is the record's).
/usr/bin/python3 - "$good" "$file" <<'PY'
import struct, sys, zlib
data = bytearray(open(sys.argv[1], "rb").read())
data[4:8] = struct.pack("<I", 0)
data[-4:] = struct.pack("<I", zlib.crc32(bytes(data[:-4])) & 0xFFFFFFFF)
open(sys.argv[2], "wb").write(data)
PY
boot schema
# This build's schema version: the good record's word 1 (param_record.hpp), not a number written here again.
build_schema=$(/usr/bin/python3 -c 'import struct,sys; print(struct.unpack("<I", open(sys.argv[1],"rb").read()[4:8])[0] & 0xFFFF)' "$good")
grep -q "refused: parameter record of another schema version (the file.s 0, this build.s $build_schema)" \
  "$out/schema/controller.txt" || fail "schema: no refusal on stderr ($(head -3 "$out/schema/controller.txt"))"
expect_stored schema 2
shutdown schema
exit "$status"
