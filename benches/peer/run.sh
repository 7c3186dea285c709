#!/usr/bin/env bash
# Side-by-side step time of ndo and mikhel1984/ext_observer (README.md beside this file).
#
# Usage: benches/peer/run.sh PEER_DIR EIGEN_INCLUDE_DIR
#   PEER_DIR           a copy of ext_observer (the directory holding lib/momentum_observer.h);
#                      it is only read, and nothing of it is copied here
#   EIGEN_INCLUDE_DIR  the directory holding eigen3/Eigen (the peer includes
#                      <eigen3/Eigen/Geometry>), or that eigen3 directory itself
#
# Environment (defaults in brackets):
#   OUT [/tmp/ndo-peer-bench]   where the log, the binaries and the results go
#   ROUNDS [10]                 rounds of C++, then Rust, then Python, in one run
#   PASSES [50]                 C++ and Rust passes over the 10 000-row log per round
#   PY_PASSES [20]              Python passes per round
#   CXX [g++], CXXFLAGS [-O2 -DNDEBUG]   the peer's build: portable, no -march
#   PYTHON [the repository's .venv/bin/python]
#   CARGO_TARGET_DIR [/tmp/t-helper-peer]
#   PEER_COMMIT                 recorded in machine.txt when PEER_DIR is not a git work tree
#
# It writes $OUT/summary.md (the timing table), $OUT/accuracy.md (the estimates compared),
# $OUT/machine.txt and the raw $OUT/round*.jsonl, and prints the first two.
set -euo pipefail

if [ "$#" -ne 2 ]; then
    sed -n '2,9p' "$0" >&2
    exit 2
fi
peer=$(cd "$1" && pwd)
eigen=$(cd "$2" && pwd)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)

if [ ! -f "$peer/lib/momentum_observer.h" ]; then
    echo "$peer: no lib/momentum_observer.h (not a copy of ext_observer?)" >&2
    exit 2
fi
if [ -d "$eigen/eigen3/Eigen" ]; then
    eigen_root=$eigen
elif [ -d "$eigen/Eigen" ] && [ "$(basename "$eigen")" = eigen3 ]; then
    eigen_root=$(dirname "$eigen")
else
    echo "$eigen: neither eigen3/Eigen nor an eigen3 directory holding Eigen" >&2
    exit 2
fi

out=${OUT:-/tmp/ndo-peer-bench}
rounds=${ROUNDS:-10}
passes=${PASSES:-50}
py_passes=${PY_PASSES:-20}
cxx=${CXX:-g++}
read -r -a cxxflags <<<"${CXXFLAGS:--O2 -DNDEBUG}"
python=${PYTHON:-$repo/.venv/bin/python}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-/tmp/t-helper-peer}
mkdir -p "$out"
rm -f "$out"/round*.jsonl "$out"/allocs.jsonl

echo "== the log"
"$python" "$here/peer.py" log "$out/log.csv"

echo "== the peer's harness: $cxx ${cxxflags[*]}"
includes=(-I "$peer/lib" -I "$eigen_root")
"$cxx" -std=c++17 "${cxxflags[@]}" -Wall "${includes[@]}" "$here/harness.cpp" -o "$out/harness"
"$cxx" -std=c++17 "${cxxflags[@]}" -Wall -DNDO_PEER_COUNT_ALLOCS "${includes[@]}" \
    "$here/harness.cpp" -o "$out/harness-allocs"

echo "== ndo's harness: cargo build --release (CARGO_TARGET_DIR=$CARGO_TARGET_DIR)"
crate="$out/ndo-peer-bench"
mkdir -p "$crate/src"
cp "$here/ndo_bench.rs" "$crate/src/main.rs"
cp "$repo/Cargo.lock" "$crate/Cargo.lock"
cat >"$crate/Cargo.toml" <<EOF
[package]
name = "ndo-peer-bench"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
ndo-core = { path = "$repo/crates/ndo-core" }
ndo-alloc-count = { path = "$repo/crates/ndo-alloc-count" }

# As the workspace's release profile.
[profile.release]
codegen-units = 1
lto = "thin"

[workspace]
EOF
cargo build --release --quiet --manifest-path "$crate/Cargo.toml" --offline ||
    cargo build --release --quiet --manifest-path "$crate/Cargo.toml"
ndo_bench="$CARGO_TARGET_DIR/release/ndo-peer-bench"

{
    echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
    echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores"
    echo "kernel: $(uname -sr)"
    echo "c++: $("$cxx" --version | head -n1), flags: -std=c++17 ${cxxflags[*]}"
    macros="$eigen_root/eigen3/Eigen/src/Core/util/Macros.h"
    echo "eigen: $(grep -E '#define EIGEN_(WORLD|MAJOR|MINOR)_VERSION' "$macros" | awk '{print $3}' | paste -sd.)"
    echo "rust: $(rustc --version), release profile (opt-level 3, codegen-units 1, thin LTO)"
    echo "python: $("$python" --version), numpy $("$python" -c 'import numpy; print(numpy.__version__)')"
    echo "peer: ${PEER_COMMIT:-$(git -C "$peer" rev-parse HEAD 2>/dev/null || echo "commit unknown")} ($peer)"
    echo "load average before the timing: $(cut -d' ' -f1-3 /proc/loadavg)"
} >"$out/machine.txt"
cat "$out/machine.txt"

echo "== estimates"
"$ndo_bench" estimates "$out/log.csv" "$out/ndo_rust.csv"
"$out/harness" estimates "$out/log.csv" "$out/peer.csv"
"$out/harness" estimates "$out/log.csv" "$out/peer_held.csv" held
"$python" "$here/peer.py" estimates "$out/log.csv" "$out/ndo_py.csv"
"$python" "$here/peer.py" compare "$out/log.csv" "$out/ndo_rust.csv" "$out/peer.csv" \
    "$out/peer_held.csv" "$out/ndo_py.csv" >"$out/accuracy.md"

echo "== allocations per step"
{
    "$out/harness-allocs" allocs "$out/log.csv"
    "$ndo_bench" allocs "$out/log.csv"
} >"$out/allocs.jsonl"

for round in $(seq 1 "$rounds"); do
    echo "== round $round of $rounds"
    "$out/harness" time "$out/log.csv" "$passes" "$round" >"$out/round$round.jsonl"
    "$ndo_bench" time "$out/log.csv" "$passes" "$round" >>"$out/round$round.jsonl"
    "$python" "$here/peer.py" time "$out/log.csv" "$py_passes" "$round" >>"$out/round$round.jsonl"
done

echo "load average after the timing: $(cut -d' ' -f1-3 /proc/loadavg)" >>"$out/machine.txt"
"$python" "$here/peer.py" summarize "$out"/round*.jsonl "$out/allocs.jsonl" >"$out/summary.md"
echo
cat "$out/summary.md"
echo
cat "$out/accuracy.md"
