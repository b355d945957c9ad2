#!/usr/bin/env bash
# Runs bench/mc/compare.py in the peers' venv (created on first use).
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
PEERS=${PEERS:-$(cd "$HERE/../../../shared/peers" 2>/dev/null && pwd || echo /work/shared/peers)}
export TP_PEERS_OUT=${TP_PEERS_OUT:-${TMPDIR:-/tmp}/tp-peers}
bash "$PEERS/setup.sh"
PEERS="$PEERS" exec "$TP_PEERS_OUT/venv/bin/python" "$HERE/compare.py" "$@"
