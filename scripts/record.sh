#!/usr/bin/env bash
# Record the CAN bus into a log (candump .log by default; .asc/.blf by suffix) with a <file>.meta.json
# sidecar; Ctrl-C or SIGTERM stops it with nothing lost. Arguments go to nodes/replay/record.py:
#   scripts/record.sh -o run.log [--duration-s S] [--max-frames N] [-i IFACE -c CHANNEL [-b BITRATE]]
# Without -i/-c: CAN_INTERFACE/CAN_CHANNEL, can.ini, vcan0 if present, else the embedded bus.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
exec python -m nodes.replay.record "$@"
