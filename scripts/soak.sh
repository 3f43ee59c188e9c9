#!/usr/bin/env bash
# Soak: run the real-time system continuously and compare its timing with the machine's floor
# measured beside it in the same run.
#
#   scripts/soak.sh --minutes N [--scenario FILE] [--out DIR] [--window-s S] [--rt[=try|require]]
#
# --rt applies the scenario's [realtime] table to the run's processes and to the probe alike
# (docs/realtime.md), so the floor is measured under the same settings as the plant.
# One long real-time run of the scenario (default: the bank-into-swerve case, stretched to
# N minutes; the aircraft comes to rest and the plant keeps stepping) next to
# `rollout clockprobe --continuous` (the bare deadline loop and iceoryx2 ping-pong). Every
# window (default 60 s) both write a line; `rollout soak-report` prints the per-window and
# overall report, writes OUT/soak_report.{md,json} and OUT/soak.{svg,png}, and exits non-zero
# on a crash, a lost or dropped sample, or memory growth past the first window.
set -uo pipefail
die() { echo "soak: $*" >&2; exit 2; }
root="$(cd "$(dirname "$0")/.." && pwd)"
minutes="" scenario="$root/configs/scenarios/sgs_1_34_bank_into_swerve.toml" out="" window=60 rt=off
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="${2:-}"; shift 2 ;;
    --scenario) scenario="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --window-s) window="${2:-}"; shift 2 ;;
    --rt) rt=try; shift ;;
    --rt=*) rt="${1#--rt=}"; shift ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
    *) die "unknown option $1" ;;
  esac
done
[[ "$minutes" =~ ^[0-9]+$ ]] && [ "$minutes" -ge 1 ] || die "--minutes takes a whole number >= 1"
[[ "$window" =~ ^[0-9]+$ ]] && [ "$window" -ge 1 ] || die "--window-s takes a whole number of seconds >= 1"
[ -n "$out" ] || out="out/soak-${minutes}min"
duration=$((minutes * 60))
mkdir -p "$out" || die "cannot create $out"
rm -f "$out"/windows_*.jsonl "$out"/soak_report.* "$out"/soak.*
if [ -z "${ROLLOUT_NO_BUILD:-}" ]; then
  (cd "$root" && cargo build --release --quiet --bins) || die "build failed"
fi
bin="$root/target/release"

case "$rt" in off|try|require) ;; *) die "--rt must be --rt, --rt=try, --rt=require or --rt=off" ;; esac
"$bin/rollout" clockprobe --continuous --duration-s "$duration" --report-every-s "$window" \
  --rt "$rt" --scenario "$scenario" --out "$out/windows_floor.jsonl" &
probe=$!
trap 'kill -INT $probe 2>/dev/null' INT TERM
ROLLOUT_NO_BUILD=1 "$root/scripts/launch.sh" "$scenario" --mode realtime --duration-s "$duration" \
  --out "$out" --report-every-s "$window" --set output_every_steps=100 --run-id "soak$$" --rt="$rt"
status=$?
wait "$probe"
pstatus=$?
[ "$pstatus" -eq 0 ] || echo "soak: the clock probe exited with $pstatus" >&2
"$bin/rollout" soak-report --out "$out" --scenario "$scenario" --launch-status "$status"
