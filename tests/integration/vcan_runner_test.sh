#!/usr/bin/env bash
# vcan_runner_test.sh SOFTJOINT: ./softjoint vcan -- passes the command's arguments, working directory and
# environment in, and its stdout, stderr and exit code (3 here) out, unchanged; --timeout gives 124. Two VM boots
# (or none, where the kernel has vcan).
set -uo pipefail
softjoint="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir "$work/dir with space"
cd "$work/dir with space"

SOFTJOINT_VCAN_TEST_VAR='x "y" $z' "$softjoint" vcan --timeout 300 -- \
  bash "$here/vcan_runner_inner.sh" 'two words' "it's" '' '*' >"$work/out" 2>"$work/err"
rc=$?

{
  printf 'arg:[two words]\narg:[it'"'"'s]\narg:[]\narg:[*]\n'
  printf 'cwd:[%s]\n' "$work/dir with space"
  printf 'env:[x "y" $z]\n'
  printf 'vcan0:up\nvcan1:up\n'
} >"$work/out.expected"
printf 'this goes to stderr\n' >"$work/err.expected"

status=0
[ "$rc" = 3 ] || { echo "exit code: want 3, got $rc" >&2; status=1; }
diff -u "$work/out.expected" "$work/out" || status=1
diff -u "$work/err.expected" "$work/err" || status=1
[ "$status" = 0 ] && echo "vcan runner passes arguments, cwd, environment, stdout, stderr and exit code through"

# --timeout ends a command that runs too long with 124, as timeout(1) does, and keeps what it printed so far.
"$softjoint" vcan --timeout 8 -- bash -c 'echo started; sleep 100; echo never' >"$work/out" 2>"$work/err"
rc=$?
[ "$rc" = 124 ] || { echo "timeout exit code: want 124, got $rc" >&2; cat "$work/err" >&2; status=1; }
[ "$(cat "$work/out")" = started ] || { echo "timeout output: want 'started', got '$(cat "$work/out")'" >&2; status=1; }
[ "$rc" = 124 ] && echo "vcan runner --timeout gives 124"
exit "$status"
