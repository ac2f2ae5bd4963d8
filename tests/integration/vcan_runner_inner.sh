#!/usr/bin/env bash
# Runs inside `./softjoint vcan --` for vcan_runner_test.sh: reports what it was given and exits 3.
printf 'arg:[%s]\n' "$@"
printf 'cwd:[%s]\n' "$(pwd)"
printf 'env:[%s]\n' "${SOFTJOINT_VCAN_TEST_VAR:-unset}"
for ifname in vcan0 vcan1; do
  if ip link show dev "$ifname" up | grep -q 'UP'; then echo "$ifname:up"; else echo "$ifname:missing"; fi
done
echo "this goes to stderr" >&2
exit 3
