#!/usr/bin/env bash
# Soak: the real-time system run continuously beside the machine's timing floor (usage: --help).
set -uo pipefail
me=soak
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=scripts/lib.sh
. "$root/scripts/lib.sh"

usage() {
  cat <<'EOF'
Usage: scripts/soak.sh --minutes N [--scenario FILE] [--pilot PROG] [--out DIR] [--window-s S] [--rt[=try|require|off]]
       scripts/soak.sh --chaos --minutes N [--seed S] [--scenario FILE] [--out DIR] [--rt[=...]]

One long real-time run of the scenario (default: the bank-into-swerve case, stretched to N
minutes; the aircraft comes to rest and the plant keeps stepping) next to
`rollout clockprobe --continuous` (the bare deadline loop and iceoryx2 ping-pong). Every window
both write a line; `rollout soak-report` prints the per-window and overall report, writes
OUT/soak_report.{md,json} and OUT/soak.{svg,png}, and exits non-zero on a crash, a lost or
dropped sample, or memory growth past the first window.

--chaos: the same long run with restart policies (pilot and gust on-failure, back-off 0.2 s),
and `rollout chaos --seed S` beside it killing the pilot (SIGKILL), stopping the pilot, the gust
and the plant (SIGSTOP/SIGCONT) at seeded random times; `rollout chaos-report` joins its log
with timing.json and writes OUT/chaos_report.{md,json} and OUT/chaos.{svg,png}, exiting non-zero
on a crash, a lost row or command, or a fault not detected or not recovered from.

On SIGINT, SIGTERM or SIGHUP it stops the injector (which resumes what it holds stopped), the
run (which still writes its timing.json) and the probe, and exits 128 + the signal.

Options (each value is checked: a missing or malformed one is an error, exit 2):
  --minutes N        the run's length, whole minutes >= 1 (required)
  --scenario FILE    the scenario (default configs/scenarios/sgs_1_34_bank_into_swerve.toml)
  --pilot PROG       the pilot program, as launch.sh's --pilot (default: the scenario's
                     [processes] pilot), e.g. examples/python/centerline_pilot.py
  --out DIR          output directory (default out/soak-Nmin, out/chaos-soak-Nmin)
  --window-s S       report window, whole seconds >= 1 (default 60)
  --rt[=try|require|off]  the scenario's [realtime] table in the run's processes and in the
                     probe alike (docs/realtime.md), so the floor is measured under the same
                     settings as the plant (default off)
  --chaos            the chaos soak
  --seed S           the chaos schedule's seed, a whole number (default 1)
  -h, --help         this text

ROLLOUT_NO_BUILD=1 skips the build of the workspace binaries; CARGO_TARGET_DIR is respected.
EOF
}

minutes="" scenario="$root/configs/scenarios/sgs_1_34_bank_into_swerve.toml" out="" window=60 rt=off
pilot=()
chaos=0 seed=1
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) whole "$@"; minutes="$2"; shift 2 ;;
    --scenario) arg "$@"; scenario="$2"; shift 2 ;;
    --pilot) arg "$@"; pilot=(--pilot "$2"); shift 2 ;;
    --out) arg "$@"; out="$2"; shift 2 ;;
    --window-s) whole "$@"; window="$2"; shift 2 ;;
    --rt) rt=try; shift ;;
    --rt=*) rt="${1#--rt=}"; shift ;;
    --chaos) chaos=1; shift ;;
    --seed) whole "$@"; seed="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option $1 (see --help)" ;;
  esac
done
[ -n "$minutes" ] || die "--minutes N is required (see --help)"
[ "$minutes" -ge 1 ] || die "--minutes takes a whole number >= 1, got $minutes"
[ "$window" -ge 1 ] || die "--window-s takes a whole number of seconds >= 1, got $window"
case "$rt" in off|try|require) ;; *) die "--rt must be --rt, --rt=try, --rt=require or --rt=off" ;; esac
[ -f "$scenario" ] || die "no scenario file $scenario"
[ -n "$out" ] || { [ "$chaos" = 1 ] && out="out/chaos-soak-${minutes}min" || out="out/soak-${minutes}min"; }
duration=$((minutes * 60))

# The helpers, each ended on any exit: the injector first (it resumes what it holds stopped),
# then the launcher (it stops its processes and writes timing.json), then the probe.
injector="" launcher="" probe=""
stop_helpers() {
  [ -z "$injector" ] || stop_pids 5 INT "$injector"
  [ -z "$launcher" ] || stop_pids 30 TERM "$launcher"
  [ -z "$probe" ] || stop_pids 5 TERM "$probe"
}
stop_on_signals stop_helpers

mkdir -p "$out" || die "cannot create $out"
rm -rf "$out"/windows_*.jsonl "$out"/soak_report.* "$out"/soak.* "$out"/chaos_* "$out"/chaos.* "$out/pids"
build_bins

# launch ARGS...: scripts/launch.sh in the background (a signal to this script is then handled
# at once), its exit status in `status`.
launch() {
  ROLLOUT_NO_BUILD=1 "$root/scripts/launch.sh" "$@" &
  launcher=$!
  track "$launcher"
  wait "$launcher"
  status=$?
  launcher=""
}

if [ "$chaos" = 1 ]; then
  sets=(--set "duration_s=$duration" --set output_every_steps=100)
  "$bin/rollout" chaos --out "$out" --seed "$seed" --duration-s "$duration" &
  injector=$!
  track "$injector"
  launch "$scenario" --mode realtime "${sets[@]}" \
    --out "$out" --run-id "chaos$$" --rt="$rt" "${pilot[@]}" \
    --pilot-restart on-failure --pilot-restart-max 10000 --pilot-restart-backoff-s 0.2 \
    --gust-restart on-failure --gust-restart-max 10000 --gust-restart-backoff-s 0.2
  # A run that ended early leaves the injector nothing to do.
  [ "$status" -eq 0 ] || stop_pids 5 INT "$injector"
  wait "$injector" || echo "soak: the chaos injector exited with $?" >&2
  injector=""
  exec "$bin/rollout" chaos-report --out "$out" --scenario "$scenario" "${sets[@]}" --launch-status "$status"
fi
"$bin/rollout" clockprobe --continuous --duration-s "$duration" --report-every-s "$window" \
  --rt "$rt" --scenario "$scenario" --out "$out/windows_floor.jsonl" &
probe=$!
track "$probe"
launch "$scenario" --mode realtime --duration-s "$duration" \
  --out "$out" --report-every-s "$window" --set output_every_steps=100 --run-id "soak$$" --rt="$rt" "${pilot[@]}"
if [ "$status" -ne 0 ]; then
  # The run is over early: the probe beside it has nothing left to measure against.
  echo "soak: the run failed (launch.sh exited $status): stopping the clock probe" >&2
  stop_pids 5 TERM "$probe"
else
  wait "$probe"
  pstatus=$?
  [ "$pstatus" -eq 0 ] || echo "soak: the clock probe exited with $pstatus" >&2
fi
probe=""
exec "$bin/rollout" soak-report --out "$out" --scenario "$scenario" --launch-status "$status"
