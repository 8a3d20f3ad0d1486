#!/usr/bin/env bash
# The project's test command (README): prepares what the tests need on a fresh machine,
# then runs the whole suite in release mode. Safe to run again: set-up is done once.
#
# Needs: Rust (cargo) and Python 3 with venv. Installs Storm's Python bindings (stormpy,
# from PyPI) into .venv for the test that checks the PRISM export with Storm, and GNU
# parallel (apt) for the test that runs a harness job list.
set -euo pipefail
cd "$(dirname "$0")/.."
STORMPY_VERSION=2.0.0
if ! .venv/bin/python -c "import stormpy" 2>/dev/null; then
  echo "setting up .venv with stormpy $STORMPY_VERSION (once)" >&2
  python3 -m venv .venv
  .venv/bin/pip install --quiet --upgrade pip
  .venv/bin/pip install --quiet "stormpy==$STORMPY_VERSION"
fi
# GNU parallel runs a harness job list in the test that collects one (Debian package).
if ! command -v parallel >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing GNU parallel (once)" >&2
    apt-get install -y -qq parallel >/dev/null || echo "note: could not install GNU parallel" >&2
  elif command -v sudo >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1; then
    sudo apt-get install -y -qq parallel >/dev/null || echo "note: could not install GNU parallel" >&2
  else
    echo "note: GNU parallel not installed; the job-list test runs the lines with bash" >&2
  fi
fi
# The Python package's build tool and test runner, in the same venv.
if ! .venv/bin/python -c "import maturin, pytest" 2>/dev/null; then
  echo "installing maturin and pytest into .venv (once)" >&2
  .venv/bin/pip install --quiet "maturin>=1.5,<2" "pytest>=7"
fi
export PROBSYNTH_PYTHON="$PWD/.venv/bin/python"
# House habits, on the whole suite: the tree is rustfmt-clean and clippy-clean (every lint
# a warning is an error; clippy.toml says why `dd::Bdd` is a sound map key).
if [ "$#" -eq 0 ]; then
  if cargo fmt --version >/dev/null 2>&1; then
    cargo fmt --all --check
  else
    echo "note: rustfmt not installed, formatting not checked" >&2
  fi
  if cargo clippy --version >/dev/null 2>&1; then
    cargo clippy --workspace --release --all-targets --quiet -- -D warnings
  else
    echo "note: clippy not installed, lints not checked" >&2
  fi
fi
cargo test --release "$@"
# The Python package (python/): built into .venv by maturin, then its pytest suite (every
# function, errors, Ctrl-C, the README's example). Only on a whole-suite run.
if [ "$#" -eq 0 ]; then
  VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop --release --quiet -m python/Cargo.toml
  .venv/bin/python -m pytest -q python/tests
fi
