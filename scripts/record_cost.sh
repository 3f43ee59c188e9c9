#!/usr/bin/env bash
# The run log's cost in real time: the tick's record phase with the log on against the log off,
# measured as interleaved pairs (usage: --help).
#
# The p99 of a sub-microsecond phase is set by the machine more than by the phase (the same
# configuration gives p99 values a factor two apart from one 20 s run to the next), so one run
# of each says little. This runs N pairs of the same real-time launch, `--set run_log=false`
# and `--set run_log=true`, one right after the other, alternating which of the two goes first
# (so that a disturbance, a compile on the other core, falls on both sides alike), reads
# `plant.phases_us.record` from each run's timing.json and prints each pair's p50 / p99 / p99.9
# off and on, their ratios (on / off) and the median ratio over the pairs: the figure of
# docs/replay.md ("real-time record phase"). Each pair's line also shows the 1-minute load
# average before it and whether a compiler (rustc) was running, so a disturbed pair can be
# told apart.
set -euo pipefail
me=record_cost
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=scripts/lib.sh
. "$root/scripts/lib.sh"

usage() {
  cat <<'EOF'
Usage: scripts/record_cost.sh [--pairs N] [--rt] [--out DIR] [--scenario FILE] [--duration-s S] [--set KEY=VALUE]...

Runs N interleaved pairs of `scripts/launch.sh SCENARIO --mode realtime --duration-s S
--set run_log=false|true [--rt] [--set KEY=VALUE]...` (pair 1 off first, pair 2 on first,
...), and prints for each pair the record phase's p50 / p99 / p99.9 (us) off and on and their
ratios on / off, then the median of each ratio over the pairs. Each run's output is DIR/pair-I-off and DIR/pair-I-on;
the table is also written to DIR/record_cost.txt and DIR/record_cost.json. The binaries are
built first (what the worktree holds) and linked into DIR/bin, so every run uses the same ones.

Options (each value is checked: a missing or malformed one is an error, exit 2):
  --pairs N          the number of pairs, a whole number >= 1 (default 7)
  --rt               launch every run with --rt (the scenario's [realtime] table: FIFO
                     priorities, mlockall, cores; needs root or the matching limits)
  --out DIR          output directory (default out/record-cost, out/record-cost-rt with --rt)
  --scenario FILE    the scenario (default configs/scenarios/cessna_182_crosswind.toml)
  --duration-s S     simulated seconds per run (default 20)
  --set KEY=VALUE    a scenario override for both sides, repeatable (as for launch.sh), e.g.
                     output_every_steps=1000: a row a second, so that the p99 is no longer
                     that of the row ticks (a tenth of the ticks at the default 100 Hz)
  -h, --help         this text

A pair takes about twice the duration plus a second or two. Exit 1 if a run fails.
ROLLOUT_NO_BUILD=1 skips the build of the workspace binaries; CARGO_TARGET_DIR is respected.
EOF
}

pairs=7 rt=() sets=() out="" scenario="$root/configs/scenarios/cessna_182_crosswind.toml" duration=20
while [ $# -gt 0 ]; do
  case "$1" in
    --pairs) whole "$@"; pairs="$2"; shift 2 ;;
    --rt) rt=(--rt); shift ;;
    --out) arg "$@"; out="$2"; shift 2 ;;
    --scenario) arg "$@"; scenario="$2"; shift 2 ;;
    --duration-s) number "$@"; duration="$2"; shift 2 ;;
    --set) arg "$@"; [[ "$2" != run_log=* ]] || die "--set run_log is what the pairs vary"
      sets+=(--set "$2"); shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
[ "$pairs" -ge 1 ] || die "--pairs must be at least 1"
[ -f "$scenario" ] || die "no scenario file '$scenario'"
command -v python3 >/dev/null 2>&1 || die "needs python3 (to read timing.json)"
if [ -z "$out" ]; then
  out="$root/out/record-cost"
  [ ${#rt[@]} -eq 0 ] || out="$root/out/record-cost-rt"
fi
mkdir -p "$out"

build_bins
export ROLLOUT_NO_BUILD=1
# The binaries of every run are those built now: hard links to them (a copy on another
# filesystem) in DIR/bin, so that a build during the pairs (a compile in the same worktree
# replaces target/release's files) cannot give the two sides of a pair different binaries.
rm -rf "${out:?}/bin"
mkdir -p "$out/bin"
for f in "$bin"/*; do
  case "${f##*/}" in *.*) continue ;; esac # the executables have no dot (lib_rollout.so, *.d)
  if [ ! -f "$f" ] || [ ! -x "$f" ]; then continue; fi
  ln -f "$f" "$out/bin/" 2>/dev/null || cp -p "$f" "$out/bin/" || fail "could not copy $f to $out/bin"
done
export ROLLOUT_BIN_DIR="$out/bin"

# run_one I LOG(false|true): one launch into DIR/pair-I-off or -on, its output in its launch.log.
run_one() {
  local side=off
  [ "$2" = true ] && side=on
  local dir="$out/pair-$1-$side"
  rm -rf "$dir"
  mkdir -p "$dir"
  if ! "$root/scripts/launch.sh" "$scenario" --mode realtime --duration-s "$duration" \
    --set "run_log=$2" "${sets[@]}" "${rt[@]}" --out "$dir" >"$dir/launch.log" 2>&1; then
    fail "pair $1, run_log=$2 failed (see $dir/launch.log)"
  fi
  [ -f "$dir/timing.json" ] || fail "pair $1, run_log=$2 wrote no timing.json (see $dir/launch.log)"
}

: >"$out/conditions.txt"
for ((i = 1; i <= pairs; i++)); do
  load="$(cut -d' ' -f1 /proc/loadavg)"
  compiling=no
  pgrep -x rustc >/dev/null 2>&1 && compiling=yes
  echo "$i $load $compiling" >>"$out/conditions.txt"
  if ((i % 2 == 1)); then order=(false true); else order=(true false); fi
  echo "$me: pair $i/$pairs: run_log=${order[0]}, then run_log=${order[1]} (load $load, rustc $compiling)" >&2
  for log in "${order[@]}"; do run_one "$i" "$log"; done
done

python3 - "$out" "$pairs" "${rt[*]:-}" <<'PY'
import json
import statistics
import sys

out, pairs, rt = sys.argv[1], int(sys.argv[2]), sys.argv[3]
conditions = {}
with open(f"{out}/conditions.txt") as f:
    for line in f:
        i, load, compiling = line.split()
        conditions[int(i)] = (load, compiling)


def record(i, side):
    with open(f"{out}/pair-{i}-{side}/timing.json") as f:
        r = json.load(f)["plant"]["phases_us"]["record"]
    return r["p50_us"], r["p99_us"], r["p999_us"]


rows = []
lines = [
    f"record phase (us), log off / on, {pairs} interleaved pairs{' with --rt' if rt else ''}",
    "pair first  p50 off   on  ratio | p99 off    on  ratio | p99.9 off     on  ratio | load rustc",
]
for i in range(1, pairs + 1):
    off, on = record(i, "off"), record(i, "on")
    ratio = [b / a if a > 0 else float("inf") for a, b in zip(off, on)]
    load, compiling = conditions.get(i, ("?", "?"))
    rows.append({"pair": i, "first": "off" if i % 2 else "on", "off": off, "on": on,
                 "ratio": ratio, "load": load, "rustc": compiling})
    lines.append(
        f"{i:>4} {rows[-1]['first']:>5}  {off[0]:7.2f} {on[0]:5.2f} {ratio[0]:6.2f} |"
        f" {off[1]:7.2f} {on[1]:5.2f} {ratio[1]:6.2f} |"
        f" {off[2]:9.2f} {on[2]:6.2f} {ratio[2]:6.2f} | {load:>4} {compiling}"
    )
med = [statistics.median(r["ratio"][k] for r in rows) for k in range(3)]
lines.append(f"median ratio on / off: p50 {med[0]:.2f}, p99 {med[1]:.2f}, p99.9 {med[2]:.2f}")
lines.append("p99 ratio per pair, sorted: " + ", ".join(f"{r:.2f}" for r in sorted(r["ratio"][1] for r in rows)))
text = "\n".join(lines)
print(text)
with open(f"{out}/record_cost.txt", "w") as f:
    f.write(text + "\n")
names = ["p50_us", "p99_us", "p999_us"]
with open(f"{out}/record_cost.json", "w") as f:
    json.dump({
        "pairs": [{"pair": r["pair"], "first": r["first"], "load": r["load"], "rustc": r["rustc"],
                   "off": dict(zip(names, r["off"])), "on": dict(zip(names, r["on"])),
                   "ratio": dict(zip(names, r["ratio"]))} for r in rows],
        "rt": bool(rt),
        "median_ratio": dict(zip(names, med)),
    }, f, indent=1)
PY
