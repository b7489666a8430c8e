#!/usr/bin/env bash
# Replay a CAN log onto vcan0 (canplayer when it can), the embedded bus (default without vcan0) or
# -i/-c, and print the timing fidelity. Arguments go to nodes/replay/replay.py:
#   scripts/replay.sh LOG [--speed F] [--loop N] [--start-s S] [--skip-s S] [--ignore-timestamps --gap-ms MS]
#                         [--skip-bad] [-i IFACE -c CHANNEL] [--allow-real-bus]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
exec python -m nodes.replay.replay "$@"
