#!/usr/bin/env bash
# The project's test command (README): prepares what the tests need on a fresh machine,
# then runs the whole suite in release mode. Safe to run again: set-up is done once.
#
# Needs: Rust (cargo) and Python 3 with venv. Installs Storm's Python bindings (stormpy,
# from PyPI) into .venv for the test that checks the PRISM export with Storm.
set -euo pipefail
cd "$(dirname "$0")/.."
STORMPY_VERSION=2.0.0
if ! .venv/bin/python -c "import stormpy" 2>/dev/null; then
  echo "setting up .venv with stormpy $STORMPY_VERSION (once)" >&2
  python3 -m venv .venv
  .venv/bin/pip install --quiet --upgrade pip
  .venv/bin/pip install --quiet "stormpy==$STORMPY_VERSION"
fi
export PROBSYNTH_PYTHON="$PWD/.venv/bin/python"
# House habits, on the whole suite: the tree is rustfmt-clean and clippy-clean (every lint
# a warning is an error; clippy.toml says why `dd::Bdd` is a sound map key).
if [ "$#" -eq 0 ]; then
  if cargo fmt --version >/dev/null 2>&1; then
    cargo fmt --check
  else
    echo "note: rustfmt not installed, formatting not checked" >&2
  fi
  if cargo clippy --version >/dev/null 2>&1; then
    cargo clippy --release --all-targets --quiet -- -D warnings
  else
    echo "note: clippy not installed, lints not checked" >&2
  fi
fi
cargo test --release "$@"
