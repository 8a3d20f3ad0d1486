#!/usr/bin/env bash
# The partitioned transition relation against the monolithic one (issue 12): `scale` per
# family, encoding and relation, 60 s and 8 GB per combination, two lanes side by side
# on a 2-core machine (each child process is single-threaded). Tables and plots go to
# docs/results/relations-*; the logs beside them. Run from the repository root after
# `cargo build --release`.
set -u
bin=./target/release/probsynth
out=docs/results
common=(--engines symbolic --relations partitioned,monolithic --timeout 60 --mem-limit 8G -q)
lane_a() {
  $bin scale tower --from 6 --to 15 --encodings object,location "${common[@]}" -o $out/relations-tower
  $bin scale pyramid --from 6 --to 12 --encodings object,location "${common[@]}" -o $out/relations-pyramid
}
lane_b() {
  $bin scale arches --from 5 --to 10 --encodings object,location "${common[@]}" -o $out/relations-arches
  $bin scale named-tower --from 26 --to 40 --encodings class "${common[@]}" -o $out/relations-named-tower
  $bin scale guarded-tower --from 6 --to 11 --encodings object,class "${common[@]}" -o $out/relations-guarded-tower
  $bin scale temporal --from 3 --to 5 --encodings location "${common[@]}" -o $out/relations-temporal
}
lane_a > $out/relations-lane-a.log 2>&1 &
lane_b > $out/relations-lane-b.log 2>&1 &
wait
