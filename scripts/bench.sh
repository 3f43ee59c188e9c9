#!/usr/bin/env bash
# Benchmarks, each beside its floor measured in the same pass (usage: --help).
set -uo pipefail
me=bench
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=scripts/lib.sh
. "$root/scripts/lib.sh"

usage() {
  cat <<'EOF'
Usage: scripts/bench.sh [--out DIR] [--install-cyclictest]      (default out/bench; about ten minutes)

Benchmarks, each printed beside its floor measured in the same pass, with the ratio, the
target and a met/missed verdict (`rollout bench-report`).

Criterion on the plant step runs once (OUT/criterion: the scalar plant and the batched one),
with JSBSim's steps/s on a ground roll beside it (scripts/jsbsim_ground_roll.py in a venv,
OUT/jsbsim.json). The sweeps run in rounds (--sweep-rounds): each round runs `rollout envelope`
on the README's grid (three times) and a 1,000-run Monte Carlo, on one thread and on every core,
each time `--plant scalar` then `--plant batched`, with their peak RSS (OUT/sweep.json); the
report gives the medians over these pairs and the median of the pairs' ratios. Then everything
else runs
twice, in OUT/plain without real-time settings and in OUT/rt with the scenario's [realtime]
table applied (`--rt try`: FIFO priorities, mlockall, /dev/cpu_dma_latency, cores). Each pass:
  - the clock probe unpinned (bare deadline loop, iceoryx2 and Unix ping-pong) with cyclictest
    at 1 kHz beside its sleep loop (if it is installed: Debian's rt-tests; the report shows its
    rows as not measured otherwise),
  - the clock probe on CPU 0 with the lockstep chain (the floor of a lockstep run),
  - a lockstep run (three processes on CPU 0) and a 20 s real-time run of the scenario,
  - the same real-time run again with the viewer attached (`launch.sh --view`: its Foxglove
    server with a client subscribed to every channel, view/examples/foxglove_sink.rs, and
    FlightGear packets at 60 Hz to a UDP sink on the loopback), beside the run without it.
Writes OUT/bench.md; exits 1 if a measurement failed (the report then shows its rows as not
measured). Each step is named on stderr as it starts; the long ones log to OUT/*.log.

On SIGINT (Ctrl-C), SIGTERM or SIGHUP it stops the step running and cyclictest (which would
otherwise go on at FIFO 80 in the rt pass) and exits 128 + the signal.

Options (a missing value is an error, exit 2):
  --out DIR              output directory (default out/bench)
  --scenario FILE        the scenario of the lockstep and real-time runs (default
                         configs/scenarios/sgs_1_34_bank_into_swerve.toml; a landing such as
                         configs/scenarios/boeing_747_ice_reverse.toml times the plant with its
                         engines, spoilers and autobrake)
  --install-cyclictest   install Debian's rt-tests with apt-get (as root) if cyclictest is
                         missing; nothing is installed without it
  --sweep-rounds N       rounds of the sweeps (default 3; a shared host's speed drifts, so
                         each scalar sweep is timed right beside its batched one, as a pair)
  -h, --help             this text

The workspace binaries are built first (ROLLOUT_NO_BUILD=1 skips it); CARGO_TARGET_DIR is
respected (the binaries, Criterion's results and the JSBSim venv are in it).
EOF
}

out="$root/out/bench"
install_cyclictest=0
sweep_rounds=3
scenario="configs/scenarios/sgs_1_34_bank_into_swerve.toml"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) arg "$@"; out="$2"; shift 2 ;;
    --scenario) arg "$@"; scenario="$2"; shift 2 ;;
    --install-cyclictest) install_cyclictest=1; shift ;;
    --sweep-rounds) arg "$@"; sweep_rounds="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option $1 (see --help)" ;;
  esac
done
case "$sweep_rounds" in
  ''|*[!0-9]*|0) echo "bench: --sweep-rounds $sweep_rounds: a whole number from 1" >&2; exit 2 ;;
esac
mkdir -p "$out" || die "cannot create $out"
out="$(cd "$out" && pwd)"
cd "$root" || die "cannot enter $root"
[ -f "$scenario" ] || die "--scenario $scenario: no such file"

probe_s=10        # the unpinned probe's parts, and cyclictest beside its sleep loop
probe_cpu0_s=5    # the probe on CPU 0 (then the lockstep chain)
realtime_s=20     # the real-time run

# What runs in the background (the step, cyclictest), each ended on a signal: a background
# process of a script ignores SIGINT, so a Ctrl-C reaches it only through here.
running="" cyclic=""
stop_running() {
  [ -z "$running" ] || stop_pids 30 TERM "$running"
  [ -z "$cyclic" ] || stop_pids 5 TERM "$cyclic"
}
stop_on_signals stop_running

build_bins
if [ -z "${ROLLOUT_NO_BUILD:-}" ] && command -v cargo >/dev/null 2>&1; then
  echo "$me: building the viewer (cargo build --release -p rollout-view)" >&2
  cargo build --release -p rollout-view --bins --example foxglove_sink || die "build of rollout-view failed"
fi

failed=()
# step NAME [--log FILE] CMD...: names the step on stderr, runs CMD (its stdout and stderr into
# FILE if given) in the background, so that a signal is handled at once, and notes NAME as
# failed if it exits non-zero.
step() {
  local name="$1" log="" rc; shift
  if [ "${1:-}" = --log ]; then log="$2"; shift 2; fi
  echo "bench: $name${log:+ (log in $log)}" >&2
  if [ -n "$log" ]; then "$@" >"$log" 2>&1 & else "$@" & fi
  running=$!
  track "$running"
  wait "$running"
  rc=$?
  running=""
  if [ "$rc" -ne 0 ]; then
    echo "bench: $name failed (exit $rc)" >&2
    failed+=("$name")
  fi
}

echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), kernel $(uname -r)" \
  >"$out/machine.txt"

step "criterion plant step" --log "$out/criterion.log" cargo bench -q -p plant --bench plant_step -- \
  --warm-up-time 2 --measurement-time 5
rm -rf "$out/criterion"
mkdir -p "$out/criterion"
[ -d "$target/criterion/plant_rk4_steps" ] && cp -r "$target/criterion/plant_rk4_steps" "$out/criterion/"

# JSBSim beside the plant, in the same run: a venv (created once, TARGET/jsbsim-venv) with
# jsbsim==1.3.3 from PyPI, then scripts/jsbsim_ground_roll.py into OUT/jsbsim.json. If a part
# fails, OUT/jsbsim.json holds {"not_measured": why}, the report shows its rows as not measured
# and the bench exits 1.
jsbsim_venv="$target/jsbsim-venv"
jsbsim_version="1.3.3"
rm -f "$out/jsbsim.json"
jsbsim_fail() {
  echo "bench: JSBSim: $1" >&2
  python3 -c 'import json, sys; print(json.dumps({"not_measured": sys.argv[1]}))' "$1" \
    >"$out/jsbsim.json" 2>/dev/null
  return 1
}
jsbsim_run() {
  : >"$out/jsbsim.log"
  if [ ! -x "$jsbsim_venv/bin/python" ]; then
    python3 -m venv "$jsbsim_venv" >>"$out/jsbsim.log" 2>&1 ||
      { rm -rf "$jsbsim_venv"; jsbsim_fail "python3 -m venv $jsbsim_venv failed"; return 1; }
  fi
  if ! "$jsbsim_venv/bin/python" -c \
      "import jsbsim, sys; sys.exit(jsbsim.__version__ != '$jsbsim_version')" 2>/dev/null; then
    "$jsbsim_venv/bin/python" -m pip install -q "jsbsim==$jsbsim_version" >>"$out/jsbsim.log" 2>&1 ||
      { jsbsim_fail "pip install jsbsim==$jsbsim_version failed (OUT/jsbsim.log)"; return 1; }
  fi
  if ! "$jsbsim_venv/bin/python" scripts/jsbsim_ground_roll.py --out "$out/jsbsim.json.tmp" \
      >/dev/null 2>>"$out/jsbsim.log"; then
    rm -f "$out/jsbsim.json.tmp"
    jsbsim_fail "scripts/jsbsim_ground_roll.py failed: $(tail -n1 "$out/jsbsim.log")"
    return 1
  fi
  grep '^jsbsim:' "$out/jsbsim.log" >&2
  mv "$out/jsbsim.json.tmp" "$out/jsbsim.json"
}
step "JSBSim ground roll (log in OUT/jsbsim.log)" jsbsim_run

# Sweeps on the scalar and on the batched plant, side by side (OUT/sweep.json, logs in
# OUT/sweep.log): the README's envelope grid and a 1,000-run Monte Carlo, each on one thread and
# on every core, scalar then batched, with each run's peak RSS (/usr/bin/time), in
# $sweep_rounds rounds. The rate is the command's own `runs/s` (the grid's runs, not the plots).
sweep_run() {
  local log="$out/sweep.log" job plant threads round
  local sc=configs/scenarios/sgs_1_34_bank_into_swerve.toml
  local grid=(--vary 'aircraft.gear[0].xn_ft=-0.5:1.5:0.25' --vary wind.crosswind_fps=5:25:2.5)
  local mc=(--set wind.turbulence_model=dryden --set wind.dryden_w20_fps=25.3
    --set wind.dryden_height_ft=4 --vary wind.crosswind_fps=15:15:1 --monte-carlo 1000)
  : >"$log"
  # The grid takes seconds where the Monte Carlo takes a minute: three pairs of it a round.
  local pair pairs
  for round in $(seq 0 $((sweep_rounds - 1))); do
    for job in grid monte_carlo; do
      pairs=1
      [ "$job" = grid ] && pairs=3
      for threads in 1 "$(nproc)"; do
        for pair in $(seq 0 $((pairs - 1))); do
          for plant in scalar batched; do
            local args=("${grid[@]}")
            [ "$job" = monte_carlo ] && args=("${mc[@]}")
            echo "# sweep $job $plant $threads $((round * pairs + pair))" >>"$log"
            /usr/bin/time -f "# peak_rss_kib %M" "$bin/rollout" envelope "$sc" "${args[@]}" \
              --threads "$threads" --plant "$plant" --out "$out/sweep/$job-$plant-$threads" >>"$log" 2>&1 ||
              return 1
          done
        done
      done
    done
  done
  python3 - "$log" "$out/sweep.json" <<'PY'
import json, re, sys
runs, cur = [], None
for line in open(sys.argv[1]):
    m = re.match(r"# sweep (\S+) (\S+) (\d+) (\d+)", line)
    if m:
        cur = {"job": m[1], "plant": m[2], "threads": int(m[3]), "round": int(m[4])}
        runs.append(cur)
        continue
    m = re.search(r"envelope: .*= (\d+) runs in ([0-9.]+) s|envelope: (\d+) cases in ([0-9.]+) s", line)
    if m and cur is not None:
        cur["runs"] = int(m[1] or m[3])
        cur["seconds"] = float(m[2] or m[4])
        m2 = re.search(r"(\d+) lanes", line)
        cur["lanes"] = int(m2[1]) if m2 else 1
    m = re.match(r"# peak_rss_kib (\d+)", line)
    if m and cur is not None:
        cur["peak_rss_kib"] = int(m[1])
bad = [r for r in runs if "seconds" not in r or "peak_rss_kib" not in r]
if bad:
    sys.exit(f"sweep: no rate or RSS in {bad}")
json.dump({"runs": runs}, open(sys.argv[2], "w"), indent=1)
PY
}
rm -f "$out/sweep.json"
step "sweeps: scalar and batched plant (log in OUT/sweep.log)" sweep_run

# cyclictest (Debian's rt-tests), installed only when asked (--install-cyclictest).
cyclic_skip=""
if ! command -v cyclictest >/dev/null 2>&1; then
  if [ "$install_cyclictest" = 1 ]; then
    echo "bench: cyclictest missing: installing Debian's rt-tests (--install-cyclictest)" >&2
    if ! { apt-get update -qq >/dev/null 2>&1 &&
           DEBIAN_FRONTEND=noninteractive apt-get install -y -qq rt-tests >/dev/null 2>&1; } ||
       ! command -v cyclictest >/dev/null 2>&1; then
      cyclic_skip="cyclictest is not installed and apt-get install rt-tests failed"
    fi
  else
    cyclic_skip="cyclictest is not installed (apt-get install rt-tests, or --install-cyclictest)"
  fi
  [ -z "$cyclic_skip" ] || echo "bench: $cyclic_skip; going on without it" >&2
fi
cyclic_help="$( [ -z "$cyclic_skip" ] && cyclictest --help 2>&1)"
cyclic_has() { grep -q -- "$1" <<<"$cyclic_help"; }

# start_cyclictest PASS SECONDS FILE: cyclictest at 1 kHz with a 1 us histogram up to 10 ms in
# the background (its pid in `cyclic`, ended on a signal), its output in FILE after a
# `# command:` line (or a `# not run:` line); finish_cyclictest FILE waits for it.
cyclic_args=()
start_cyclictest() {
  local pass="$1" secs="$2" file="$3"
  if [ -n "$cyclic_skip" ]; then
    echo "# not run: $cyclic_skip" >"$file"
    return 0
  fi
  local args=(-q -i 1000 -D "$secs" -h 10000)
  if [ "$pass" = rt ]; then
    args=(-q -m -p 80 -i 1000 -D "$secs" -h 10000)
  else
    args+=(--policy=other)
    # cyclictest holds /dev/cpu_dma_latency at 0 unless --laptop: the plain pass asks for none.
    cyclic_has --laptop && args+=(--laptop)
  fi
  echo "# command: cyclictest ${args[*]}" >"$file"
  cyclic_args=("${args[@]}")
  cyclictest "${args[@]}" >>"$file" 2>"$file.stderr" &
  cyclic=$!
  track "$cyclic"
}
finish_cyclictest() {
  local file="$1" rc
  [ -n "$cyclic" ] || return 0
  wait "$cyclic"
  rc=$?
  cyclic=""
  if [ "$rc" -ne 0 ]; then
    echo "# not run: cyclictest ${cyclic_args[*]} failed: $(tail -n1 "$file.stderr")" >"$file"
  fi
}

# run_pass NAME: one pass into OUT/NAME.
run_pass() {
  local name="$1" dir="$out/$1"
  rm -rf "$dir"
  mkdir -p "$dir"
  local probe_rt=() launch_rt=(--rt=off)
  if [ "$name" = rt ]; then
    probe_rt=(--rt try --scenario "$scenario")
    launch_rt=(--rt)
  fi
  start_cyclictest "$name" "$probe_s" "$dir/cyclictest.txt"
  step "$name: clock probe (cyclictest beside it)" env RUST_LOG=warn "$bin/rollout" clockprobe --duration-s "$probe_s" \
    --chain-rounds 0 "${probe_rt[@]}" --out "$dir/floor.json" >/dev/null
  finish_cyclictest "$dir/cyclictest.txt"
  step "$name: clock probe on CPU 0 with the lockstep chain" env RUST_LOG=warn taskset -c 0 \
    "$bin/rollout" clockprobe --duration-s "$probe_cpu0_s" "${probe_rt[@]}" \
    --out "$dir/floor_cpu0.json" >/dev/null
  step "$name: lockstep run" env ROLLOUT_NO_BUILD=1 RUST_LOG=warn scripts/launch.sh "$scenario" \
    --mode lockstep --out "$dir/lockstep" --run-id "bench${name}l$$" "${launch_rt[@]}" >/dev/null
  step "$name: ${realtime_s} s real-time run" env ROLLOUT_NO_BUILD=1 RUST_LOG=warn \
    scripts/launch.sh "$scenario" --mode realtime --duration-s "$realtime_s" \
    --out "$dir/realtime" --run-id "bench${name}r$$" "${launch_rt[@]}" >/dev/null
  # The viewer's FlightGear packets go to a sink that reads them, as FlightGear would.
  python3 -c 'import socket, sys
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0))
print(s.getsockname()[1], flush=True); sys.stdout.close()
while True: s.recv(4096)' >"$dir/fg_sink.port" &
  local sink=$!
  track "$sink"
  local t0=$SECONDS
  while [ ! -s "$dir/fg_sink.port" ] && [ $((SECONDS - t0)) -lt 10 ]; do sleep 0.05; done
  # A free port for the viewer's Foxglove server, and a client that subscribes to everything.
  local fox_port
  fox_port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
  mkdir -p "$dir/realtime_view"
  "$target/release/examples/foxglove_sink" "$fox_port" "$dir/realtime_view/foxglove_sink.json" \
    2>"$dir/foxglove_sink.log" &
  local client=$!
  track "$client"
  step "$name: ${realtime_s} s real-time run with the viewer attached" env ROLLOUT_NO_BUILD=1 RUST_LOG=warn \
    scripts/launch.sh "$scenario" --mode realtime --duration-s "$realtime_s" \
    --out "$dir/realtime_view" --run-id "bench${name}v$$" "${launch_rt[@]}" \
    --view --foxglove-port "$fox_port" --flightgear "127.0.0.1:$(cat "$dir/fg_sink.port")" >/dev/null
  stop_pids 10 TERM "$client"
  stop_pids 5 TERM "$sink"
}

run_pass plain
run_pass rt

"$bin/rollout" bench-report --out "$out" --criterion "$target/criterion" || failed+=("report")
if [ "${#failed[@]}" -gt 0 ]; then
  printf 'bench: failed: %s\n' "${failed[@]}" >&2
  exit 1
fi
