# shellcheck shell=bash
# Shared by scripts/launch.sh, soak.sh and bench.sh (sourced, not run): option values, the
# Cargo target directory, the build, and ending the processes a script started.
# The sourcing script sets `me` (its name in messages) and `root` (the workspace) first.

# require_bash MAJOR MINOR: exits 2 naming the version found and the one needed unless
# MAJOR.MINOR (the running bash's, below) is 5.1 or newer: the scripts use `wait -n -p` and
# $EPOCHREALTIME, and an older bash would fail every run at its first wait. Written for any
# bash (and run before anything newer is used).
require_bash() {
  if [ "$1" -lt 5 ] || { [ "$1" -eq 5 ] && [ "$2" -lt 1 ]; }; then
    echo "${me:-rollout}: needs bash 5.1 or newer (for wait -n -p and \$EPOCHREALTIME); found bash $1.$2 (${BASH:-bash})" >&2
    exit 2
  fi
}
require_bash "${BASH_VERSINFO[0]}" "${BASH_VERSINFO[1]}"

# die MESSAGE: bad input (an option, a value, a file): exit 2.
die() { echo "$me: $*" >&2; exit 2; }
# fail MESSAGE: something that ran failed (a build, a check): exit 1.
fail() { echo "$me: $*" >&2; exit 1; }

# arg "$@" (at an option): dies unless the option has a value: present, not empty, not the next
# option (a missing value would otherwise take the next option as one).
arg() {
  [ $# -ge 2 ] || die "$1 needs a value (see --help)"
  [ -n "$2" ] || die "$1 needs a value, got an empty one (see --help)"
  [[ "$2" != --* ]] || die "$1 needs a value, got the option $2 (see --help)"
}
# number "$@": arg, and the value is a decimal number (1, 0.5, 2e3).
number() {
  arg "$@"
  [[ "$2" =~ ^[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?$ ]] ||
    die "$1 takes a number, got '$2'"
}
# whole "$@": arg, and the value is a whole number (0, 1, 2, ...).
whole() {
  arg "$@"
  [[ "$2" =~ ^[0-9]+$ ]] || die "$1 takes a whole number, got '$2'"
}

# The Cargo target directory: CARGO_TARGET_DIR (a relative one is relative to the working
# directory, as cargo takes it), else the workspace's target/. It is exported as an absolute
# path, so cargo run from the workspace and the scripts this one starts use the same one.
target="${CARGO_TARGET_DIR:-$root/target}"
[[ "$target" = /* ]] || target="$PWD/$target"
export CARGO_TARGET_DIR="$target"
# The binaries: ROLLOUT_BIN_DIR (the tests point it at the ones cargo built for them), else
# the release build in the target directory.
# shellcheck disable=SC2034 # used by the scripts that source this one
bin="${ROLLOUT_BIN_DIR:-$target/release}"

# build_bins: builds the workspace binaries (cargo shows its progress; quick when up to date),
# unless ROLLOUT_NO_BUILD is set or there is no cargo.
build_bins() {
  [ -z "${ROLLOUT_NO_BUILD:-}" ] && command -v cargo >/dev/null 2>&1 || return 0
  echo "$me: building the workspace binaries (cargo build --release --bins; ROLLOUT_NO_BUILD=1 skips it)" >&2
  (cd "$root" && cargo build --release --bins) || fail "build failed"
}

# Processes this script started, by pid, with their start time (/proc/PID/stat field 22):
# a pid whose start time differs is another process that reused the number, never signalled.
declare -A started_at=()

# _stat PID: the fields of /proc/PID/stat after the command name into the array `_f`
# (_f[0] the state, _f[19] the start time); fails when there is no such process.
_stat() {
  local line
  { read -r line <"/proc/$1/stat"; } 2>/dev/null || return 1
  # The command name is in parentheses and may itself hold spaces and parentheses.
  read -ra _f <<<"${line##*) }"
}

# track PID: remembers PID as a process this script started (nothing if it is already gone).
track() {
  local _f
  _stat "$1" && [ "${_f[0]}" != Z ] && started_at[$1]="${_f[19]}"
  return 0
}

# is_live PID: PID is a process this script started and it has not exited.
is_live() {
  local _f
  [ -n "${started_at[$1]:-}" ] && _stat "$1" && [ "${_f[0]}" != Z ] && [ "${_f[19]}" = "${started_at[$1]}" ]
}

# live_of PID...: prints those of the PIDs that are live, one a line.
live_of() {
  local p
  for p in "$@"; do is_live "$p" && echo "$p"; done
  return 0
}

# wait_gone TIMEOUT_S PID...: waits until none of the PIDs is live, at most TIMEOUT_S (whole
# seconds); fails if some still are.
wait_gone() {
  local polls=$(($1 * 20)) p any; shift
  while :; do
    any=0
    for p in "$@"; do is_live "$p" && { any=1; break; }; done
    [ "$any" = 0 ] && return 0
    [ "$polls" -gt 0 ] || return 1
    polls=$((polls - 1))
    sleep 0.05
  done
}

# stop_on_signals STOP [ON_EXIT]: on SIGHUP, SIGINT or SIGTERM, says so (`ME: SIGx: stopping`,
# then `$signal_what` if set), runs STOP (it ends what the script started, and may write what it
# got to), then exits 128 + the signal; every other exit runs ON_EXIT (STOP if not given).
stop_on_signals() {
  _stop_on_signal_fn="$1"
  trap '_stop_on_signal HUP 1' HUP
  trap '_stop_on_signal INT 2' INT
  trap '_stop_on_signal TERM 15' TERM
  # shellcheck disable=SC2064 # the function named now, run at the exit
  trap "${2:-$1}" EXIT
}
_stop_on_signal() {
  trap '' HUP INT TERM
  echo "$me: SIG$1: stopping${signal_what:+ $signal_what}" >&2
  "$_stop_on_signal_fn"
  exit $((128 + $2))
}

# stop_pids TIMEOUT_S SIGNAL PID...: ends those of the PIDs that are live: SIGCONT first to
# those stopped (a stopped process cannot act on anything else; a running one is not sent it,
# since a signal after SIGNAL can hide SIGNAL from a handler that keeps only the last one, as
# iceoryx2's does), then SIGNAL, then SIGKILL to any still there after TIMEOUT_S; waits at most
# 2 s more, and collects the exit statuses. Never waits without a limit, never signals a
# process this script did not start.
stop_pids() {
  local timeout="$1" sig="$2" p _f; shift 2
  local live=()
  for p in "$@"; do is_live "$p" && live+=("$p"); done
  [ "${#live[@]}" -gt 0 ] || return 0
  for p in "${live[@]}"; do
    _stat "$p" && case "${_f[0]}" in T|t) kill -CONT "$p" 2>/dev/null ;; esac
  done
  for p in "${live[@]}"; do kill "-$sig" "$p" 2>/dev/null; done
  if ! wait_gone "$timeout" "${live[@]}"; then
    for p in "${live[@]}"; do
      if is_live "$p"; then
        echo "$me: pid $p did not end within $timeout s of SIG$sig; sending SIGKILL" >&2
        kill -KILL "$p" 2>/dev/null
      fi
    done
    wait_gone 2 "${live[@]}" || echo "$me: still there after SIGKILL: $(live_of "${live[@]}" | tr '\n' ' ')" >&2
  fi
  # Collect the statuses of those gone (a wait on a live one could block).
  for p in "${live[@]}"; do is_live "$p" || wait "$p" 2>/dev/null; done
  return 0
}
