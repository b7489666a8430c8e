#!/usr/bin/env bash
# The tests: sets up what is missing, then pytest over tests/ (unit tier, graph tier with real
# node processes, setup checks). Extra arguments go to pytest, e.g. scripts/test.sh -m "not slow" -x
# The vcan tier (real SocketCAN: canplayer/candump, TP 2.0, link outage) runs with OCTAVIA_VCAN=1,
# through scripts/with_vcan.sh: natively where the kernel has vcan, else in a virtme-ng VM (~12 min
# here, 2 of its 4 tests passing so far: see issue 7), so it is not yet part of the default run.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
cd "$ROOT"
if [ "${OCTAVIA_VCAN:-0}" != 1 ]; then
  exec python -m pytest "$@"
fi
rc=0
python -m pytest "$@" || rc=$?
bash "$ROOT/scripts/with_vcan.sh" python -m pytest -m vcan tests/vcan || rc=$?
exit "$rc"
