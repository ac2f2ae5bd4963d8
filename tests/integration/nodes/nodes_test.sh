#!/usr/bin/env bash
# nodes_test.sh SOFTJOINT RELEASE_BIN FALLBACK_BIN OUT_DIR SCRIPT: one nodes integration test. It picks the node
# binaries (RELEASE_BIN when all of them are there, which `./softjoint test` builds: under an emulated VM the
# Debug + ASan ones are several times slower; else FALLBACK_BIN, this build's own), runs SCRIPT BIN OUT_DIR
# inside `./softjoint vcan --` (one VM boot), then, natively, the log checks SCRIPT queued in OUT_DIR/post_checks
# (candump_check.py: python starts slowly in the emulated VM). Fails if any part fails.
set -uo pipefail
softjoint="$1"; release_bin="$2"; fallback_bin="$3"; out="$4"; script="$5"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="$fallback_bin"
all_there=1
for b in softjoint_plant_node softjoint_controller_node softjoint_bus_compare softjoint_bus_finish; do
  [ -x "$release_bin/$b" ] || all_there=0
done
if [ "$all_there" = 1 ]; then
  bin="$release_bin"
else
  echo "NOTE: no release node binaries in $release_bin (./softjoint test builds them); using $bin" >&2
fi
rm -rf "$out"; mkdir -p "$out"
status=0
"$softjoint" vcan --timeout 400 -- "$script" "$bin" "$out" || { echo "FAILED: $(basename "$script") in the VM" >&2; status=1; }
if [ -f "$out/post_checks" ]; then
  while IFS= read -r line; do
    [ -n "$line" ] || continue
    eval "/usr/bin/python3 \"$here/candump_check.py\" $line" || { echo "FAILED: candump_check.py $line" >&2; status=1; }
  done <"$out/post_checks"
elif [ "$status" = 0 ]; then
  echo "FAILED: $(basename "$script") queued no log checks" >&2; status=1
fi
exit "$status"
