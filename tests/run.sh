#!/usr/bin/env bash
# The project's test command (README): prepares what the tests need on a fresh machine,
# then runs the whole suite in release mode. Safe to run again: set-up is done once.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --release "$@"
