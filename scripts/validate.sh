#!/usr/bin/env bash
# scripts/validate.sh [suite ...] [--out FILE.jsonl] [--out-dir DIR]: prints a table and writes one JSON
# line per figure ({"suite","metric","value","unit","target","ok"}); default file results/validate.jsonl.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
exec python -m nodes.tools.evidence validate "$@"
