#!/usr/bin/env bash
# The project's tests: the Rust workspace, then the Python package's tests (usage: --help).
set -euo pipefail
me="test"
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=scripts/lib.sh
. "$root/scripts/lib.sh"

usage() {
  cat <<'EOT'
Usage: scripts/test.sh [--fast]

The full suite (what .ci/run calls), or with --fast its quick tier. Either one first checks the
formatting (cargo fmt --all --check) and the lints (cargo clippy --release --workspace
--all-targets -- -D warnings), then runs the Rust tests, then the Python ones.

The full tier runs `cargo test --release --workspace -- --include-ignored`: every test, the
slow ones (#[ignore = "slow: ..."]: the one-minute soaks, the minute in real time, the fault
tests that wait out a pilot's silence) too, the three one-minute real-time runs
(tests/tests/soaks.rs, module side_by_side) after the rest and side by side (--test-threads
3). --fast leaves out the slow tests and the package rollout-zenoh (no Zenoh is compiled, no
two-host test runs: `cargo test --release --workspace --exclude rollout-zenoh`), and the
fuzzers run ROLLOUT_FUZZ_CASES=300 cases instead of their 20,000 (an explicit
ROLLOUT_FUZZ_CASES wins in both tiers).

Tests that need root (#[ignore = "needs root: ..."], in modules named needs_root: the two-host
tests of rollout-zenoh, in network and mount namespaces, and the real-time settings applied as
root) run only when this script runs as root; otherwise it skips them (--skip needs_root::) and
prints one line saying so. Nothing needs sudo.

Installs nothing unasked, with one exception: run as root, in the full tier, with the two-host
tests about to run and apt-get present, it installs what they need and is missing (iproute2
for ip, util-linux for unshare, openssl), so that CI on a fresh machine needs nothing done by
hand; it says so first. As root without apt-get, a missing tool is an error naming it.

Creates (once) the virtual environment TARGET/venv (TARGET: CARGO_TARGET_DIR, else target/),
then installs ./python[test,jsbsim] into it (the distribution `rollout`: the extension module
rollout._rollout, built by maturin in the Cargo target directory so it reuses what cargo just
built, the package rollout_pilot, and numpy, pandas, dask, distributed, pytest; pip skips what
is already there, and the install is redone only when the package or the Rust it is built from
changed; its third-party requirements are downloaded and installed in the background while
cargo builds and tests, logged to TARGET/venv/pip-requirements.log), then `pytest
python/tests` with the venv's python3 first on PATH, so the example Python pilot's
`#!/usr/bin/env python3` finds rollout_pilot, and the type checker (mypy, pinned in the test
extra) over python/rollout_pilot, python/rollout and examples/python. Exits 1 if
fmt, clippy, a Rust test or mypy fails, if pytest fails or collects no tests (pytest's exit 5
is an error: a suite that runs nothing proves nothing); 2 on a bad argument.

Needs: Linux, bash 5.1 or newer, the Rust toolchain of rust-toolchain.toml (with rustfmt and
clippy), Python 3.11 or newer with its shared library (libpython3.X.so, for the extension).

Environment: ROLLOUT_VENV=DIR puts the environment elsewhere; PYTHON=python3.X picks the
interpreter that creates it (3.11 or newer).

Options:
  --fast       the quick tier (a few minutes once built)
  -h, --help   this text
EOT
}
fast=0
case "${1:-}" in
  "") ;;
  --fast) fast=1 ;;
  -h|--help) usage; exit 0 ;;
  *) die "unknown argument $1 (see --help)" ;;
esac
[ "$#" -le 1 ] || die "takes at most one argument, got $# (see --help)"
cd "$root"
venv="${ROLLOUT_VENV:-$target/venv}"
python="${PYTHON:-python3}"
uid="$(id -u)"

if [ ! -x "$venv/bin/python3" ]; then
  echo "test: creating the virtual environment $venv" >&2
  "$python" -m venv "$venv" || fail "could not create the virtual environment $venv with $python"
fi

# The package is installed again only when it or the Rust it is built from changed since the
# last install. Then its third-party requirements (the pyproject's own, its test and jsbsim
# extras, its build backend maturin) are installed in the background while cargo works: they
# are downloads and disk, cargo's two busy cores are not. The package itself is installed
# after cargo's tests, without build isolation (maturin is already in the venv).
stamp="$venv/.rollout.stamp"
reinstall=0
if [ ! -f "$stamp" ] || [ -n "$(find python bridge plant pilot_model runtime analysis Cargo.toml Cargo.lock \
    -newer "$stamp" -not -path '*/__pycache__*' -not -path '*.egg-info*' -not -path 'python/build*' -print -quit)" ]; then
  reinstall=1
  pip_log="$venv/pip-requirements.log"
  "$venv/bin/python3" - python/pyproject.toml >"$venv/requirements.txt" <<'EOT' || fail "could not read python/pyproject.toml's requirements"
import sys, tomllib
p = tomllib.load(open(sys.argv[1], "rb"))
extras = p["project"]["optional-dependencies"]
for r in p["build-system"]["requires"] + p["project"]["dependencies"] + extras["test"] + extras["jsbsim"]:
    print(r)
EOT
  "$venv/bin/python3" -m pip install --quiet --disable-pip-version-check -r "$venv/requirements.txt" >"$pip_log" 2>&1 &
  pip_pid=$!
  trap 'kill "$pip_pid" 2>/dev/null || true' EXIT
fi

# What --fast leaves out of the workspace: rollout-zenoh (Zenoh, the two-host tests).
scope=(--workspace)
[ "$fast" = 0 ] || scope=(--workspace --exclude rollout-zenoh)

echo "test: cargo fmt --all --check" >&2
cargo fmt --all --check || fail "cargo fmt --check found unformatted code (cargo fmt formats it)"
echo "test: cargo clippy --release ${scope[*]} --all-targets -- -D warnings" >&2
cargo clippy --release "${scope[@]}" --all-targets -- -D warnings || fail "clippy found warnings"

# The two-host tests (tests/tests/remote.rs: network and mount namespaces, TLS certificates)
# need root, and ip (iproute2), unshare (util-linux) and openssl: installed here only when they
# are about to run (root, full tier) and missing.
if [ "$fast" = 0 ] && [ "$uid" = 0 ]; then
  need=()
  command -v ip >/dev/null 2>&1 || need+=(iproute2)
  command -v unshare >/dev/null 2>&1 || need+=(util-linux)
  command -v openssl >/dev/null 2>&1 || need+=(openssl)
  if [ "${#need[@]}" -gt 0 ]; then
    command -v apt-get >/dev/null 2>&1 ||
      fail "the two-host tests need ${need[*]}, and there is no apt-get to install them: install them, or run the suite as another user than root (it then skips those tests)"
    echo "test: installing ${need[*]} for the two-host tests (root, full tier)" >&2
    apt-get install -y --no-install-recommends "${need[@]}" ||
      { apt-get update && apt-get install -y --no-install-recommends "${need[@]}"; } ||
      fail "could not install ${need[*]}"
  fi
fi

if [ "$fast" = 1 ]; then
  export ROLLOUT_FUZZ_CASES="${ROLLOUT_FUZZ_CASES:-300}"
  cargo test --release "${scope[@]}" || fail "cargo test failed"
  if [ "$uid" = 0 ]; then
    # The root-only tests this tier has (the real-time settings as root): built by the pass
    # above, so this compiles nothing.
    cargo test --release "${scope[@]}" --tests -- --ignored needs_root:: || fail "cargo test (needs root) failed"
  else
    echo "test: skipped the tests that need root (the real-time settings applied as root, needs_root::): running as uid $uid; --fast also leaves out rollout-zenoh's two-host tests and the slow tests" >&2
  fi
else
  # The three one-minute real-time runs (tests/tests/soaks.rs, side_by_side::) are left out of
  # the main pass and run after it, side by side: a fifth of a core each.
  if [ "$uid" = 0 ]; then
    cargo test --release "${scope[@]}" -- --include-ignored --skip side_by_side:: || fail "cargo test failed"
  else
    echo "test: skipping the tests that need root (rollout-zenoh's two-host tests in network namespaces, the real-time settings applied as root: needs_root::): running as uid $uid" >&2
    cargo test --release "${scope[@]}" -- --include-ignored --skip needs_root:: --skip side_by_side:: || fail "cargo test failed"
  fi
  # Built by the pass above (the workspace's features are unified), so this compiles nothing.
  cargo test --release "${scope[@]}" --test soaks -- --include-ignored --test-threads 3 side_by_side:: \
    || fail "cargo test (the one-minute runs side by side) failed"
fi

# One build serves every command: the launcher's build of what the tests just built compiles
# nothing (the workspace's features are unified by the workspace-hack crate, docs/architecture.md).
echo "test: cargo build --release --bins (the launcher's build) compiles nothing" >&2
compiled="$(cargo build --release --bins 2>&1 | grep -E '^ +Compiling ' || true)"
[ -z "$compiled" ] || fail "the launcher's build compiled again what the tests built:
$compiled
the workspace's features are no longer unified: run cargo hakari generate && cargo hakari manage-deps (docs/architecture.md)"

if [ "$reinstall" = 1 ]; then
  wait "$pip_pid" || fail "pip could not install the Python package's requirements ($venv/requirements.txt):
$(tail -20 "$pip_log")"
  trap - EXIT
  # maturin's Python front calls the maturin program, which is in the venv's bin.
  PATH="$venv/bin:$PATH" "$venv/bin/python3" -m pip install --quiet --disable-pip-version-check \
    --no-build-isolation './python[test,jsbsim]' || fail "pip could not install ./python[test,jsbsim]"
  touch "$stamp"
fi

export PATH="$venv/bin:$PATH"
# cargo test built every binary the Python tests start (see python/tests/conftest.py).
export ROLLOUT_NO_BUILD=1
echo "test: mypy python/rollout_pilot python/rollout examples/python" >&2
"$venv/bin/python3" -m mypy --config-file python/pyproject.toml python/rollout_pilot python/rollout examples/python \
  || fail "mypy found type errors"
set +e
"$venv/bin/python3" -m pytest -q python/tests
rc=$?
set -e
[ "$rc" -ne 5 ] || fail "pytest collected no tests (exit 5)"
exit "$rc"
