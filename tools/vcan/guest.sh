#!/bin/bash
# Runs inside the vcan VM, chrooted into the host's root filesystem (see tools/vcan/init).
# $1 is the run directory the host prepared: cmd.sh (the command, its environment and working dir) and,
# optionally, timeout_s. Writes the command's stdout, stderr and exit status (rc) there.
set -u
run="$1"
ip link set lo up
for ifname in vcan0 vcan1; do
  if ! ip link add "$ifname" type vcan || ! ip link set "$ifname" up; then
    echo "guest: could not bring up $ifname" >&2
    : >"$run/setup_failed"
    echo 125 >"$run/rc"
    exit 1
  fi
done
echo "guest: ready $(cut -d' ' -f1 /proc/uptime)"
timeout_cmd=()
if [ -s "$run/timeout_s" ]; then
  # Like coreutils timeout on the host: the command gets SIGTERM, then SIGKILL 5 s later, and rc is 124.
  timeout_cmd=(timeout -k 5 "$(cat "$run/timeout_s")")
fi
if [ -e "$run/stdin_forward" ]; then
  # The host appends its terminal's input to $run/stdin (vm.sh, SOFTJOINT_VCAN_STDIN=1).
  exec {stdin_fd}< <(exec tail -c +1 -s 0.1 -F "$run/stdin" 2>/dev/null)
  tail_pid="${!:-}"
  "${timeout_cmd[@]}" /bin/bash "$run/cmd.sh" >>"$run/stdout" 2>>"$run/stderr" <&"$stdin_fd"
  rc=$?
  exec {stdin_fd}<&-
  [ -n "$tail_pid" ] && kill "$tail_pid" 2>/dev/null
else
  "${timeout_cmd[@]}" /bin/bash "$run/cmd.sh" >>"$run/stdout" 2>>"$run/stderr" </dev/null
  rc=$?
fi
echo "guest: done rc=$rc $(cut -d' ' -f1 /proc/uptime)"
# Write then rename: the host never reads a half-written status.
echo "$rc" >"$run/rc.tmp" && mv "$run/rc.tmp" "$run/rc"
