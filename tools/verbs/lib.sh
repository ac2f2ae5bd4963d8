# Shared by the verb scripts (sourced, not a verb: it is not executable).
set -euo pipefail
: "${SOFTJOINT_ROOT:?run verbs through ./softjoint}"
# Debian's python3 has the Debian python3-* packages; a python3 earlier on PATH (pyenv) may not.
SOFTJOINT_PYTHON=/usr/bin/python3
export SOFTJOINT_PYTHON

log() { printf '\033[1m[softjoint]\033[0m %s\n' "$*" >&2; }

jobs_count() { nproc 2>/dev/null || echo 2; }

# configure_and_build PRESET [TARGET...]
configure_and_build() {
  local preset="$1"; shift
  local dir="$SOFTJOINT_ROOT/build/$preset"
  if [ ! -f "$dir/build.ninja" ]; then
    log "configuring preset $preset"
    cmake --preset "$preset" -S "$SOFTJOINT_ROOT" >/dev/null
  fi
  log "building preset $preset"
  if [ "$#" -gt 0 ]; then
    cmake --build "$dir" -j "$(jobs_count)" --target "$@"
  else
    cmake --build "$dir" -j "$(jobs_count)"
  fi
}
