#!/usr/bin/env bash
# The project's tests: the Rust workspace, then the Python package's tests.
#
#   scripts/test.sh
#
# Creates (once) the virtual environment target/venv, runs `cargo test --release --workspace`,
# then installs ./python[test] into the venv (the distribution `rollout`: the extension module
# rollout._rollout, built by maturin in the workspace's target/ so it reuses what cargo just
# built, the package rollout_pilot, and numpy, pandas, dask, distributed, pytest; pip skips what
# is already there), then `pytest python/tests` with the venv's python3 first on PATH, so the
# example Python pilot's `#!/usr/bin/env python3` finds rollout_pilot.
# ROLLOUT_VENV=DIR puts the environment elsewhere; PYTHON=python3.X picks the interpreter
# that creates it (3.11 or newer).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
venv="${ROLLOUT_VENV:-$root/target/venv}"
python="${PYTHON:-python3}"

if [ ! -x "$venv/bin/python3" ]; then
  echo "test: creating the virtual environment $venv" >&2
  "$python" -m venv "$venv"
fi

cargo test --release --workspace

# Reinstall the package only when it or the Rust it is built from changed since the last install.
stamp="$venv/.rollout.stamp"
if [ ! -f "$stamp" ] || [ -n "$(find python bridge plant pilot_model runtime cli Cargo.toml Cargo.lock \
    -newer "$stamp" -not -path '*/__pycache__*' -not -path '*.egg-info*' -not -path 'python/build*' -print -quit)" ]; then
  # The package was the distribution rollout_pilot before it held the extension: remove that
  # one first, or its record would later delete the files the new one installs.
  if "$venv/bin/python3" -m pip show -q rollout_pilot >/dev/null 2>&1; then
    "$venv/bin/python3" -m pip uninstall -y -q --disable-pip-version-check rollout_pilot
  fi
  "$venv/bin/python3" -m pip install --quiet --disable-pip-version-check './python[test]'
  touch "$stamp"
fi

export PATH="$venv/bin:$PATH"
set +e
"$venv/bin/python3" -m pytest -q python/tests
rc=$?
set -e
# pytest exits 5 when it collects no tests: nothing failed.
[ "$rc" -eq 5 ] && { echo "test: no Python tests collected" >&2; rc=0; }
exit "$rc"
