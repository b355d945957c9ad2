#!/usr/bin/env bash
# Fuzz smoke test for CI: installs cargo-fuzz if it is missing, builds every
# target, runs each for ${FUZZ_SECONDS:-20} seconds on a copy of its
# committed seeds, and exits non-zero if any target crashes (or hangs for
# more than 10 s on one input). Crashing inputs are left in
# fuzz/artifacts/<target>/; see fuzz/README.md for turning them into
# regression tests.
set -euo pipefail

cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-20}"
# cargo-fuzz needs nightly flags (-Zsanitizer); this lets stable accept them.
export RUSTC_BOOTSTRAP=1

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "fuzz: installing cargo-fuzz"
    cargo install cargo-fuzz --version '^0.13' --locked
fi

targets=$(cargo fuzz list)
cargo fuzz build

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

failed=()
for target in $targets; do
    mkdir -p "$work/$target"
    cp fuzz/seeds/"$target"/* "$work/$target/"
    args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096)
    if [[ -f fuzz/dicts/$target.dict ]]; then
        args+=(-dict="fuzz/dicts/$target.dict")
    fi
    echo "fuzz: running $target for ${seconds}s"
    if ! cargo fuzz run "$target" "$work/$target" -- "${args[@]}" 2>"$work/$target.log"; then
        tail -n 60 "$work/$target.log" >&2
        echo "fuzz: $target crashed; the input is in fuzz/artifacts/$target/" >&2
        failed+=("$target")
    else
        grep -E '^Done [0-9]+ runs' "$work/$target.log" || true
    fi
done

if ((${#failed[@]})); then
    echo "fuzz: crashes in: ${failed[*]}" >&2
    exit 1
fi
echo "fuzz: no crashes in $(echo $targets | wc -w) targets"
