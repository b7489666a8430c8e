#!/usr/bin/env bash
# The main job: set up what is missing, then run the whole graph on a scenario (default: the
# bundled "default" drive) and print its summary. Extra arguments go to nodes/launch/run_hil.py
# (--scenario short|FILE, --clock-mode realtime, --run-dir DIR, -i/-c for the CAN bus).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
exec python -m nodes.launch.run_hil "$@"
