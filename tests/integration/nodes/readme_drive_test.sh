#!/usr/bin/env bash
# readme_drive_test.sh SOFTJOINT OUT_DIR: the README's "Drive it yourself" script, taken from README.md as it is
# printed, run with `./softjoint sim -- /usr/bin/python3 drive.py` (one VM boot where the kernel has no vcan).
# Then, natively, from sim's candump log of the system bus: the joint went to closed loop, reached +30 deg
# within 1.5 deg, both bladders rose with the stiffer setpoint, it ended idle, and every command was accepted.
set -uo pipefail
softjoint="$1"; out="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
readme="$(dirname "$softjoint")/README.md"
rm -rf "$out"; mkdir -p "$out"
# The python block after the marker comment, verbatim.
awk '/drive-it-yourself script/ {found=1; next} found && /^```python$/ {inside=1; next}
     inside && /^```$/ {exit} inside {print}' "$readme" >"$out/drive.py"
lines="$(grep -c . "$out/drive.py")"
[ "$lines" -ge 5 ] || { echo "FAILED: no script found in $readme" >&2; exit 1; }
echo "the README's script: $lines lines" >&2
status=0
t0="$EPOCHREALTIME"
"$softjoint" sim --out "$out/sim" -- /usr/bin/python3 "$out/drive.py" || { echo "FAILED: the script or sim failed" >&2; status=1; }
echo "sim -- python3 drive.py: $(awk "BEGIN {printf \"%.1f\", $EPOCHREALTIME - $t0}") s wall, VM boot included" >&2
log="$out/sim/candump.log"
[ -f "$log" ] || { echo "FAILED: no candump log from sim" >&2; exit 1; }
check() { /usr/bin/python3 "$here/candump_check.py" "$@" || { echo "FAILED: candump_check.py $*" >&2; status=1; }; }
check states "$log" --expect '(.* )?3( .*)? 1'
check reach "$log" --theta-deg 30 --tol-deg 1.5 --stiffer
check acks "$log" --all-accepted
grep '^\[plant' "$out/sim/plant.txt" | tail -n 1 >&2
exit "$status"
