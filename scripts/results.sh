#!/usr/bin/env bash
# Regenerates everything under docs/results (the figures of docs/RESULTS.md), one run after
# the other so that no two runs share the 2 cores. Runs a copy of the release binary so that
# rebuilding target/ meanwhile cannot change it. About 35 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=$(mktemp -d)/probsynth
cp target/release/probsynth "$bin"
out=docs/results
rm -rf "$out"
mkdir -p "$out"
run() { # name, args...
  local name=$1; shift
  echo "== $name: probsynth $*" >&2
  /usr/bin/time -f "$name: %e s wall, %M KB peak of the largest process" "$bin" "$@" --quiet > "$out/$name.log" 2>> "$out/wall.log"
}
run table1 repro --timeout 60 --reactive 1,2,3 -o "$out/table1"
for f in arches pyramid tower; do
  run "scale-$f" scale "$f" --from 3 --to 12 --timeout 60 --mem-limit 8G -o "$out/scale-$f"
done
for f in arches pyramid tower; do
  run "scale-$f-integer" scale "$f" --from 3 --to 12 --encodings integer --engines symbolic --timeout 60 --mem-limit 8G -o "$out/scale-$f-integer"
done
run scale-arches-occupancy scale arches --from 10 --to 40 --encodings occupancy --engines symbolic --timeout 60 --mem-limit 8G -o "$out/scale-arches-occupancy"
run sweep-temporal3 sweep specs/temporal3.toml --orderings 16 --seed 7 --encoding object --timeout 60 -o "$out/sweep-temporal3"
run sweep-blocks6 sweep specs/blocks6.toml --orderings 12 --strategy heuristic --encoding location --timeout 60 -o "$out/sweep-blocks6"
echo "done: $out" >&2
