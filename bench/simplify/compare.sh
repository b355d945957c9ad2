#!/usr/bin/env bash
# tp simplify against the peers' quadric decimation to 10% of the triangles,
# in one run on the same machine: the peers' times and topology changes
# (../shared/peers/bench_simplify.py), then tp's time, bound and topology.
# Usage: bench/simplify/compare.sh [model ...]   (names in ../shared/models)
# Env: PEERS (default ../shared/peers), VENV (default /tmp/tp-peers/venv).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
peers=${PEERS:-$here/../shared/peers}
venv=${VENV:-/tmp/tp-peers/venv}
models=${TP_CORPUS:-$here/../shared/models}
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(armadillo-igl tray-bottom fandisk rocker-arm)
cargo build --release -q -p tp-cli --manifest-path "$here/Cargo.toml"
if [ -x "$venv/bin/python" ]; then
  (cd "$peers" && REPEATS=${REPEATS:-1} "$venv/bin/python" bench_simplify.py "${names[@]}") || true
else
  echo "no peer venv at $venv (run $peers/setup.sh); tp only"
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for n in "${names[@]}"; do
  "$here/target/release/tp" simplify "$models/$n.obj" --ratio 0.1 -q --json -o "$out/$n.obj" |
    python3 -c "import json,sys; j=json.load(sys.stdin); m=j['mesh']; i=j['input']
print(f\"tp simplify {sys.argv[1]}: {j['input_triangles']} -> {j['triangles']} in {j['seconds']:.2f} s, \"
      f\"certified {j['certified']}, bound {j['hausdorff_bound']:.4g} ({j['hausdorff_bound']/((sum((a-b)**2 for a,b in zip(i['bbox_max'],i['bbox_min'])))**0.5):.2e} of the diagonal), \"
      f\"genus {i['genus']} -> {m['genus']}, components {i['components']} -> {m['components']}\")" "$n"
done
