#!/usr/bin/env bash
# Launch a scenario as separate processes: plant, pilot and gust over iceoryx2.
#
#   scripts/launch.sh SCENARIO [--mode realtime|lockstep] [--pilot PROG] [--gust PROG]
#                     [--duration-s S] [--out DIR] [--set KEY=VALUE]... [--run-id ID]
#                     [--cpus LIST] [--pace] [--keep-going] [--report-every-s S]
#                     [--rt[=try|require|off]]
#                     [--pilot-restart never|on-failure|always] [--pilot-restart-max N]
#                     [--pilot-restart-backoff-s S] [--gust-restart ...] [--gust-restart-max N]
#                     [--gust-restart-backoff-s S]
#
# Removes iceoryx2 resources left by killed runs, starts the processes of the scenario's
# [processes] table (or --pilot/--gust), waits, and stops everything on Ctrl-C/SIGTERM or on
# the first failure, exiting non-zero with the failing process named.
# Writes OUT/timeseries.csv, OUT/summary.json, OUT/timing.json and the plot OUT/timeseries.svg/png.
# PROG (--pilot, --gust, or [processes] pilot/gust) is looked up in this order:
#   a name without a slash: a workspace binary in target/release, else a program on PATH;
#   a path with a slash: as given if absolute, else relative to the scenario file's
#   directory, else relative to the working directory.
# It must be an executable file (a script needs its shebang line and the executable bit);
# every process gets --scenario --run-id --mode --out --set... [--rt MODE].
# Build: with cargo on PATH the workspace binaries are built first (cargo build --release
# --bins, quick when up to date); without cargo a missing Rust binary is an error.
# ROLLOUT_NO_BUILD=1 skips the build (a missing Rust binary is then an error).
# --rt (= --rt=try) applies the scenario's [realtime] table in every process (FIFO priorities,
# mlockall, /dev/cpu_dma_latency, cores; a refused part is one warning and the run goes on);
# --rt=require makes a refusal an error; without it the table's own `mode` decides.
# --keep-going: a pilot or gust that dies does not stop the run (the plant's fallback takes over
# and a new pilot may be started by hand); only the plant's exit ends it.
# Restart policies (the scenario's [processes] pilot_restart, pilot_restart_max,
# pilot_restart_backoff_s and gust_*; the flags are --set processes.KEY=VALUE, checked alike):
# on-failure restarts a peer that exits non-zero or is killed, always also one that exits 0,
# while the plant runs, after the back-off, at most MAX times; never (the default) is the
# behaviour above. Each restart is a line of OUT/restarts.jsonl, joined with the plant's
# episodes into timing.json's `restarts`; OUT/pids/ROLE holds each role's current pid.
# --report-every-s S: the plant also writes OUT/windows_plant.jsonl every S seconds (soaks).
# --pace runs lockstep at the scenario rate instead of as fast as possible.
# --cpus pins every process to those CPUs (taskset); lockstep runs default to CPU 0, where
# the three processes hand the CPU to each other without cross-core wake-ups.
set -uo pipefail

usage() { sed -n '2,40p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
die() { echo "launch: $*" >&2; exit 2; }

root="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -ge 1 ] || usage
case "$1" in -h|--help) usage ;; esac
scenario="$1"; shift
[ -f "$scenario" ] || die "no scenario file $scenario"
mode=realtime pilot="" gust="" out="" run_id="" cpus="" pace=() report=() keep_going=0 sets=() rt=()
while [ $# -gt 0 ]; do
  case "$1" in
    --mode) mode="${2:-}"; shift 2 ;;
    --pilot) pilot="${2:-}"; shift 2 ;;
    --gust) gust="${2:-}"; shift 2 ;;
    --duration-s) sets+=(--set "duration_s=${2:-}"); shift 2 ;;
    --out) out="${2:-}"; shift 2 ;;
    --set) sets+=(--set "${2:-}"); shift 2 ;;
    --run-id) run_id="${2:-}"; shift 2 ;;
    --cpus) cpus="${2:-}"; shift 2 ;;
    --pace) pace=(--pace); shift ;;
    --keep-going) keep_going=1; shift ;;
    --report-every-s) report=(--report-every-s "${2:-}"); shift 2 ;;
    --rt) rt=(--rt try); shift ;;
    --rt=*) rt=(--rt "${1#--rt=}"); shift ;;
    --pilot-restart|--pilot-restart-max|--pilot-restart-backoff-s|--gust-restart|--gust-restart-max|--gust-restart-backoff-s)
      key="${1#--}"; key="${key//-/_}"
      sets+=(--set "processes.$key=${2:-}"); shift 2 ;;
    -h|--help) usage ;;
    *) die "unknown option $1" ;;
  esac
done
case "$mode" in realtime|lockstep) ;; *) die "--mode must be realtime or lockstep" ;; esac
[ "${#rt[@]}" -eq 0 ] || case "${rt[1]}" in off|try|require) ;; *) die "--rt must be --rt, --rt=try, --rt=require or --rt=off" ;; esac
[ -n "$run_id" ] || run_id="run$$"
[ -n "$out" ] || out="out/$(basename "$scenario" .toml)-$mode"
[ -n "$cpus" ] || { [ "$mode" = lockstep ] && cpus=0; }
mkdir -p "$out" || die "cannot create $out"
rm -f "$out"/timing*.json "$out"/summary.json "$out"/timeseries.csv "$out"/timeseries.svg "$out"/timeseries.png \
  "$out"/restarts.jsonl
rm -rf "$out/pids"
mkdir -p "$out/pids" || die "cannot create $out/pids"

bin="$root/target/release"
scenario_dir="$(cd "$(dirname "$scenario")" && pwd)"

# Names of the workspace's binaries: src/bin/*.rs of every crate and every [[bin]] name.
workspace_bins() {
  local f
  for f in "$root"/*/src/bin/*.rs; do [ -e "$f" ] && basename "$f" .rs; done
  sed -n '/^\[\[bin\]\]/,/^name/s/^name *= *"\(.*\)"/\1/p' "$root"/*/Cargo.toml
}
ws_bins="$(workspace_bins)"
is_workspace_bin() { grep -qx -- "$1" <<<"$ws_bins"; }

# Builds the workspace binaries: always when cargo exists (unless ROLLOUT_NO_BUILD=1), so a
# stale binary never runs; without cargo (or with ROLLOUT_NO_BUILD=1) what is there is used.
if [ -z "${ROLLOUT_NO_BUILD:-}" ] && command -v cargo >/dev/null 2>&1; then
  (cd "$root" && cargo build --release --quiet --bins) || die "build failed"
fi
for b in rollout rollout-plant; do
  [ -x "$bin/$b" ] || die "no Rust binary $bin/$b (build with: cargo build --release --bins${ROLLOUT_NO_BUILD:+; ROLLOUT_NO_BUILD is set})"
done
"$bin/rollout" cleanup >/dev/null || die "could not clean stale iceoryx2 resources"

table="$("$bin/rollout" processes "$scenario" "${sets[@]}")" || exit 2
[ -n "$pilot" ] || pilot="$(sed -n 's/^pilot=//p' <<<"$table")"
[ -n "$gust" ] || gust="$(sed -n 's/^gust=//p' <<<"$table")"
declare -A restart_policy=() restart_max=() restart_backoff=() restarts=()
for r in pilot gust; do
  restart_policy[$r]="$(sed -n "s/^${r}_restart=//p" <<<"$table")"
  restart_max[$r]="$(sed -n "s/^${r}_restart_max=//p" <<<"$table")"
  restart_backoff[$r]="$(sed -n "s/^${r}_restart_backoff_s=//p" <<<"$table")"
  restarts[$r]=0
done

# resolve ROLE SPEC: prints the program to run for SPEC (see the lookup order above).
resolve() {
  local role="$1" spec="$2" found
  [ -n "$spec" ] || die "no $role program: the scenario's [processes] $role is empty and --$role was not given"
  if [[ "$spec" != */* ]]; then
    if is_workspace_bin "$spec"; then
      [ -x "$bin/$spec" ] || die "$role: workspace binary $spec is not built: no executable $bin/$spec${ROLLOUT_NO_BUILD:+ (ROLLOUT_NO_BUILD is set)}"
      echo "$bin/$spec"; return
    fi
    found="$(type -P -- "$spec")" || die "$role: $spec is neither a workspace binary (looked for $bin/$spec) nor an executable on PATH"
    echo "$found"; return
  fi
  local candidates=()
  if [[ "$spec" = /* ]]; then candidates=("$spec"); else candidates=("$scenario_dir/$spec" "$PWD/$spec"); fi
  local c
  for c in "${candidates[@]}"; do
    if [ -f "$c" ]; then
      [ -x "$c" ] || die "$role: $c exists but is not executable (chmod +x it; a script also needs a #! line)"
      echo "$c"; return
    fi
  done
  die "$role: no program $spec (looked for: ${candidates[*]})"
}
pilot_prog="$(resolve pilot "$pilot")" || exit 2
gust_prog="$(resolve gust "$gust")" || exit 2

pin=()
[ -n "$cpus" ] && pin=(taskset -c "$cpus")
common=(--scenario "$scenario" --run-id "$run_id" --mode "$mode" --out "$out" "${sets[@]}" "${rt[@]}")

declare -A name_of=() role_of=() prog_of=() restarted=()
pids=()
# start ROLE NAME PROG ARGS...: starts a process and records its pid in OUT/pids/ROLE.
start() {
  local role="$1" name="$2"; shift 2
  "${pin[@]}" "$@" &
  local pid=$!
  pids+=("$pid")
  name_of[$pid]="$name"
  role_of[$pid]="$role"
  echo "$pid" >"$out/pids/$role.tmp" && mv "$out/pids/$role.tmp" "$out/pids/$role"
  started_pid="$pid"
}

# should_restart ROLE RC: whether ROLE's policy restarts a process that exited with RC now.
should_restart() {
  local role="$1" rc="$2"
  [ "$role" = pilot ] || [ "$role" = gust ] || return 1
  case "${restart_policy[$role]}" in
    on-failure) [ "$rc" -ne 0 ] || return 1 ;;
    always) ;;
    *) return 1 ;;
  esac
  [ "${restarts[$role]}" -lt "${restart_max[$role]}" ]
}

# The run is still going: the plant is alive and has not written its summary.
plant_running() { kill -0 "${pids[0]}" 2>/dev/null && [ ! -e "$out/summary.json" ]; }

# restart ROLE OLD_PID RC: waits the back-off, starts ROLE again and logs the restart.
restart() {
  local role="$1" old="$2" rc="$3" sig=null
  [ "$rc" -gt 128 ] && sig=$((rc - 128))
  restarts[$role]=$((restarts[$role] + 1))
  sleep "${restart_backoff[$role]}"
  plant_running || return 1
  start "$role" "${name_of[$old]}" "${prog_of[$role]}" "${common[@]}"
  restarted[$started_pid]=1
  echo "launch: ${name_of[$old]} (pid $old) exited with code $rc; restarted as pid $started_pid (restart ${restarts[$role]} of ${restart_max[$role]}, ${restart_policy[$role]})" >&2
  printf '{"peer":"%s","attempt":%d,"exit_code":%d,"signal":%s,"old_pid":%d,"new_pid":%d,"backoff_s":%s,"restarted_unix_s":%s}\n' \
    "$role" "${restarts[$role]}" "$rc" "$sig" "$old" "$started_pid" "${restart_backoff[$role]}" "$EPOCHREALTIME" \
    >>"$out/restarts.jsonl"
}

stopping=0
stop_all() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  "$bin/rollout" cleanup >/dev/null 2>&1
}
on_signal() {
  stopping=1
  echo "launch: stopping run $run_id" >&2
  stop_all
  exit 130
}
trap on_signal INT TERM

prog_of[pilot]="$pilot_prog" prog_of[gust]="$gust_prog"
start plant rollout-plant "$bin/rollout-plant" "${common[@]}" "${pace[@]}" "${report[@]}"
start pilot "$pilot" "$pilot_prog" "${common[@]}"
start gust "$gust" "$gust_prog" "${common[@]}"

status=0
remaining=("${pids[@]}")
while [ "${#remaining[@]}" -gt 0 ]; do
  done_pid=""
  wait -n -p done_pid "${remaining[@]}"
  rc=$?
  [ "$stopping" = 1 ] && break
  keep=()
  for p in "${remaining[@]}"; do [ "$p" = "$done_pid" ] || keep+=("$p"); done
  remaining=("${keep[@]}")
  role="${role_of[$done_pid]:-}"
  if [ "$done_pid" = "${pids[0]}" ] && [ "$rc" -eq 0 ]; then
    # The run is over: a peer restarted too late to see its last state is stopped.
    for p in "${remaining[@]}"; do [ -n "${restarted[$p]:-}" ] && kill -TERM "$p" 2>/dev/null; done
  fi
  if [ "$done_pid" != "${pids[0]}" ] && plant_running && should_restart "$role" "$rc"; then
    if restart "$role" "$done_pid" "$rc"; then
      remaining+=("$started_pid")
    else
      echo "launch: ${name_of[$done_pid]} (pid $done_pid) exited with code $rc as the run ended; not restarted" >&2
    fi
    continue
  elif [ "$rc" -ne 0 ] && [ "$done_pid" != "${pids[0]}" ] && [ "${restart_policy[$role]:-never}" != never ] \
    && [ "${restarts[$role]}" -ge "${restart_max[$role]}" ]; then
    echo "launch: ${name_of[$done_pid]} restart limit reached (${restarts[$role]} of ${restart_max[$role]} restarts)" >&2
  fi
  if [ "$rc" -ne 0 ] && [ -n "${restarted[$done_pid]:-}" ] && ! kill -0 "${pids[0]}" 2>/dev/null && [ -e "$out/summary.json" ]; then
    continue
  fi
  if [ "$rc" -ne 0 ] && [ "$keep_going" = 1 ] && [ "$done_pid" != "${pids[0]}" ]; then
    echo "launch: process ${name_of[$done_pid]:-?} (pid $done_pid) exited with code $rc; the run goes on (--keep-going)" >&2
    continue
  fi
  if [ "$rc" -ne 0 ]; then
    echo "launch: process ${name_of[$done_pid]:-?} (pid $done_pid) failed with exit code $rc; stopping the run" >&2
    status=1
    stop_all
    break
  fi
done
trap - INT TERM
if [ "$status" -ne 0 ]; then
  exit "$status"
fi
"$bin/rollout" timing --out "$out" || exit 1
"$bin/rollout" plot-run "$scenario" "${sets[@]}" --out "$out" || exit 1
echo "launch: run $run_id finished; results in $out"
