#!/usr/bin/env bash
# Soak: run the real-time system continuously and compare its timing with the machine's floor
# measured beside it in the same run.
#
#   scripts/soak.sh --minutes N [--scenario FILE] [--out DIR] [--window-s S] [--rt[=try|require]]
#   scripts/soak.sh --chaos --minutes N [--seed S] [--scenario FILE] [--out DIR] [--rt[=...]]
#
# --rt applies the scenario's [realtime] table to the run's processes and to the probe alike
# (docs/realtime.md), so the floor is measured under the same settings as the plant.
# One long real-time run of the scenario (default: the bank-into-swerve case, stretched to
# N minutes; the aircraft comes to rest and the plant keeps stepping) next to
# `rollout clockprobe --continuous` (the bare deadline loop and iceoryx2 ping-pong). Every
# window (default 60 s) both write a line; `rollout soak-report` prints the per-window and
# overall report, writes OUT/soak_report.{md,json} and OUT/soak.{svg,png}, and exits non-zero
# on a crash, a lost or dropped sample, or memory growth past the first window.
# --chaos: the same long run with restart policies (pilot and gust on-failure, back-off 0.2 s),
# and `rollout chaos --seed S` beside it killing the pilot (SIGKILL), stopping the pilot, the
# gust and the plant (SIGSTOP/SIGCONT) at seeded random times; `rollout chaos-report` joins its
# log with timing.json and writes OUT/chaos_report.{md,json} and OUT/chaos.{svg,png}, exiting
# non-zero on a crash, a lost row or command, or a fault not detected or not recovered from.
set -uo pipefail
die() { echo "soak: $*" >&2; exit 2; }
root="$(cd "$(dirname "$0")/.." && pwd)"
minutes="" scenario="$root/configs/scenarios/sgs_1_34_bank_into_swerve.toml" out="" window=60 rt=off
chaos=0 seed=1
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="${2:-}"; shift 2 ;;
    --scenario) scenario="${2:-}"; shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --window-s) window="${2:-}"; shift 2 ;;
    --rt) rt=try; shift ;;
    --rt=*) rt="${1#--rt=}"; shift ;;
    --chaos) chaos=1; shift ;;
    --seed) seed="${2:-}"; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
    *) die "unknown option $1" ;;
  esac
done
[[ "$minutes" =~ ^[0-9]+$ ]] && [ "$minutes" -ge 1 ] || die "--minutes takes a whole number >= 1"
[[ "$window" =~ ^[0-9]+$ ]] && [ "$window" -ge 1 ] || die "--window-s takes a whole number of seconds >= 1"
[[ "$seed" =~ ^[0-9]+$ ]] || die "--seed takes a whole number"
[ -n "$out" ] || { [ "$chaos" = 1 ] && out="out/chaos-soak-${minutes}min" || out="out/soak-${minutes}min"; }
duration=$((minutes * 60))
mkdir -p "$out" || die "cannot create $out"
rm -rf "$out"/windows_*.jsonl "$out"/soak_report.* "$out"/soak.* "$out"/chaos_* "$out"/chaos.* "$out/pids"
if [ -z "${ROLLOUT_NO_BUILD:-}" ]; then
  (cd "$root" && cargo build --release --quiet --bins) || die "build failed"
fi
bin="$root/target/release"

case "$rt" in off|try|require) ;; *) die "--rt must be --rt, --rt=try, --rt=require or --rt=off" ;; esac
if [ "$chaos" = 1 ]; then
  sets=(--set "duration_s=$duration" --set output_every_steps=100)
  "$bin/rollout" chaos --out "$out" --seed "$seed" --duration-s "$duration" &
  injector=$!
  trap 'kill -INT $injector 2>/dev/null' INT TERM
  ROLLOUT_NO_BUILD=1 "$root/scripts/launch.sh" "$scenario" --mode realtime "${sets[@]}" \
    --out "$out" --run-id "chaos$$" --rt="$rt" \
    --pilot-restart on-failure --pilot-restart-max 10000 --pilot-restart-backoff-s 0.2 \
    --gust-restart on-failure --gust-restart-max 10000 --gust-restart-backoff-s 0.2
  status=$?
  wait "$injector" || echo "soak: the chaos injector exited with $?" >&2
  exec "$bin/rollout" chaos-report --out "$out" --scenario "$scenario" "${sets[@]}" --launch-status "$status"
fi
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
