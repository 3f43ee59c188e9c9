#!/usr/bin/env bash
# Benchmarks, each printed beside its floor measured in the same run:
#   in-process plant RK4 steps/s (criterion), lockstep three-process steps/s against the
#   iceoryx2 round trip, real-time loop latency and tick lateness against the bare ping-pong,
#   the Unix-socket ping-pong and the bare deadline loop.
#
#   scripts/bench.sh [--out DIR]      (default out/bench; about two minutes)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$root/out/bench"
[ "${1:-}" = "--out" ] && out="$2"
mkdir -p "$out"
cd "$root"
cargo build --release --quiet --bins
bin="$root/target/release"
cargo bench -q -p plant --bench plant_step -- --warm-up-time 2 --measurement-time 5 >/dev/null
"$bin/rollout" clockprobe --duration-s 10 --out "$out/floor.json" >/dev/null
taskset -c 0 "$bin/rollout" clockprobe --duration-s 5 --out "$out/floor_cpu0.json" >/dev/null
ROLLOUT_NO_BUILD=1 RUST_LOG=warn scripts/launch.sh configs/scenarios/sgs_1_34_bank_into_swerve.toml \
  --mode lockstep --out "$out/lockstep" --run-id "benchl$$" >/dev/null
ROLLOUT_NO_BUILD=1 RUST_LOG=warn scripts/launch.sh configs/scenarios/sgs_1_34_bank_into_swerve.toml \
  --mode realtime --duration-s 20 --out "$out/realtime" --run-id "benchr$$" >/dev/null
echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(uname -r)"
"$bin/rollout" bench-report --out "$out" --criterion "$root/target/criterion"
