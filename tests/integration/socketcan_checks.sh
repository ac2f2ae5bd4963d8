#!/usr/bin/env bash
# socketcan_checks.sh TEST_BINARY: everything that needs SocketCAN, in one VM boot (each boot costs seconds
# under TCG): the SocketCanBus tests on vcan0/vcan1, then the can-utils check. Runs inside ./softjoint vcan --.
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
status=0
"$1" --gtest_brief=1 || { echo "FAILED: SocketCanBus tests" >&2; status=1; }
bash "$here/can_utils_check.sh" || { echo "FAILED: can-utils check" >&2; status=1; }
exit "$status"
