#!/usr/bin/env bash
# The project's tests: the Rust workspace, then the Python package's tests (usage: --help).
set -euo pipefail
me=test
root="$(cd "$(dirname "$0")/.." && pwd)"
# shellcheck source=scripts/lib.sh
. "$root/scripts/lib.sh"

usage() {
  cat <<'EOT'
Usage: scripts/test.sh [--fast]

The full suite (what .ci/run calls), or with --fast its quick tier: the tests marked slow
(#[ignore = "slow: ..."]: the one-minute soaks, the minute in real time, the fault tests that
wait out a pilot's silence) are left out and the fuzzers run ROLLOUT_FUZZ_CASES=300 cases
instead of their 20,000 (an explicit ROLLOUT_FUZZ_CASES wins in both tiers).

Creates (once) the virtual environment TARGET/venv (TARGET: CARGO_TARGET_DIR, else target/),
runs `cargo test --release --workspace` (with `-- --include-ignored` unless --fast), then installs ./python[test,jsbsim] into the venv (the
distribution `rollout`: the extension module rollout._rollout, built by maturin in the Cargo
target directory so it reuses what cargo just built, the package rollout_pilot, and numpy,
pandas, dask, distributed, pytest; pip skips what is already there, and the install is redone
only when the package or the Rust it is built from changed), then `pytest python/tests` with
the venv's python3 first on PATH, so the example Python pilot's `#!/usr/bin/env python3` finds
rollout_pilot, and the type checker (mypy, pinned in the test extra) over python/rollout_pilot,
python/rollout and examples/python. Exits non-zero if mypy reports an error or pytest fails or
collects no tests (pytest's exit 5 is an error: a suite that runs nothing proves nothing).

Environment: ROLLOUT_VENV=DIR puts the environment elsewhere; PYTHON=python3.X picks the
interpreter that creates it (3.11 or newer).

Options:
  --fast       the quick tier (under 2 minutes once built)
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

if [ ! -x "$venv/bin/python3" ]; then
  echo "test: creating the virtual environment $venv" >&2
  "$python" -m venv "$venv"
fi

# The two-host tests (tests/tests/remote.rs: network and mount namespaces, TLS certificates)
# need ip (iproute2), unshare (util-linux), openssl, and root.
need=()
command -v ip >/dev/null 2>&1 || need+=(iproute2)
command -v unshare >/dev/null 2>&1 || need+=(util-linux)
command -v openssl >/dev/null 2>&1 || need+=(openssl)
if [ "${#need[@]}" -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "test: installing ${need[*]} for the two-host tests" >&2
    apt-get install -y --no-install-recommends "${need[@]}" ||
      { apt-get update && apt-get install -y --no-install-recommends "${need[@]}"; } ||
      die "could not install ${need[*]}"
  else
    die "the two-host tests need ${need[*]} (apt-get install ${need[*]}) and root"
  fi
fi

if [ "$fast" = 1 ]; then
  export ROLLOUT_FUZZ_CASES="${ROLLOUT_FUZZ_CASES:-300}"
  cargo test --release --workspace
else
  cargo test --release --workspace -- --include-ignored
fi

# Reinstall the package only when it or the Rust it is built from changed since the last install.
stamp="$venv/.rollout.stamp"
if [ ! -f "$stamp" ] || [ -n "$(find python bridge plant pilot_model runtime analysis Cargo.toml Cargo.lock \
    -newer "$stamp" -not -path '*/__pycache__*' -not -path '*.egg-info*' -not -path 'python/build*' -print -quit)" ]; then
  "$venv/bin/python3" -m pip install --quiet --disable-pip-version-check './python[test,jsbsim]'
  touch "$stamp"
fi

export PATH="$venv/bin:$PATH"
# cargo test built every binary; a `cargo build --bins` in the Python tests would rebuild the
# chain with other features (see python/tests/conftest.py).
export ROLLOUT_NO_BUILD=1
echo "test: mypy python/rollout_pilot python/rollout examples/python" >&2
"$venv/bin/python3" -m mypy --config-file python/pyproject.toml python/rollout_pilot python/rollout examples/python \
  || die "mypy found type errors"
set +e
"$venv/bin/python3" -m pytest -q python/tests
rc=$?
set -e
[ "$rc" -ne 5 ] || die "pytest collected no tests (exit 5)"
exit "$rc"
