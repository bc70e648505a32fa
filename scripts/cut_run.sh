#!/usr/bin/env bash
# The first WINDOW_S seconds of a finished DEM run as a run folder of its
# own, so that a realisation run long for one purpose counts in a sweep on
# a shorter window without being run twice (results/paper_trends/seeds/
# README.md, "Seed 6"):
#
#   scripts/cut_run.sh RUN OUT [WINDOW_S]   (default 20)
#
# cuts profiles, segregation, radial, energy and angles at t <= WINDOW_S,
# keeps angles_mean.csv (its averaging window must end before WINDOW_S) and
# the sections taken by then, computes micro.csv from the snapshots of
# RUN/tracks.dump up to WINDOW_S with `kiln dump --micro-method line` (the
# estimator of the campaign's binary; RUN/micro.csv's slice centres kept),
# and writes run.json with duration_s = WINDOW_S and a `truncated_from`
# note. Then `scripts/keep_run.sh OUT DEST` keeps it as a point.
set -euo pipefail
run=${1:?usage: scripts/cut_run.sh RUN OUT [WINDOW_S]}
out=${2:?usage: scripts/cut_run.sh RUN OUT [WINDOW_S]}
window=${3:-20}
kiln=${KILN:-kiln}
rm -rf "$out"
mkdir -p "$out"
for f in profiles.csv segregation.csv radial.csv energy.csv angles.csv; do
  if [ -f "$run/$f" ]; then
    awk -F, -v w="$window" 'NR==1 || $1 <= w + 1e-9' "$run/$f" > "$out/$f"
  fi
done
if [ -f "$run/angles_mean.csv" ]; then cp "$run/angles_mean.csv" "$out/"; fi
for f in "$run"/section_*.csv; do
  [ -f "$f" ] || continue
  t=$(sed -n 2p "$f" | cut -d, -f1)
  if awk -v t="$t" -v w="$window" 'BEGIN { exit !(t <= w + 1e-9) }'; then cp "$f" "$out/"; fi
done
read -r dt settle length slices < <(python3 -c "
import json, sys
r = json.load(open(sys.argv[1]))
print(r['dt_s'], r['settle_steps'], r['length_cm'] * 1e-2, r['slices'])" "$run/run.json")
last=$(awk -v s="$settle" -v w="$window" -v d="$dt" 'BEGIN { printf "%d", s + w / d + 0.5 }')
awk -v last="$last" '/^ITEM: TIMESTEP/ { getline ts; keep = (ts <= last); if (keep) { print "ITEM: TIMESTEP"; print ts }; next } keep { print }' \
  "$run/tracks.dump" > "$out/tracks.dump"
"$kiln" dump "$out/tracks.dump" --dt-s "$dt" --z-min 0 --length "$length" --slices "$slices" \
  --small-type 1 --micro-method line --out-profiles "$out/dump_profiles.csv" --out-micro "$out/micro.raw.csv"
paste -d, <(cut -d, -f1,2 "$run/micro.csv" | tail -n +2) <(cut -d, -f3-7 "$out/micro.raw.csv" | tail -n +2) > "$out/micro.body"
{ head -n 1 "$run/micro.csv"; cat "$out/micro.body"; } > "$out/micro.csv"
rm "$out/micro.body" "$out/micro.raw.csv" "$out/dump_profiles.csv" "$out/tracks.dump"
python3 - "$run" "$out" "$window" <<'PY'
import json, os, sys
run, out, window = sys.argv[1], sys.argv[2], float(sys.argv[3])
r = json.load(open(os.path.join(run, "run.json")))
r["duration_s"] = window
r["files"] = [f for f in r["files"] if os.path.exists(os.path.join(out, f)) or f == "run.json"]
r["truncated_from"] = (
    f"the first {window:g} s of a {r.get('steps_total', 0) * r['dt_s'] - r['settle_steps'] * r['dt_s']:.0f} s run "
    f"(scripts/cut_run.sh): every time series cut at t <= {window:g} s, the sections taken by then, micro.csv "
    "from the snapshots of tracks.dump up to then by `kiln dump --micro-method line`; steps, wall times and "
    "the end-of-run energies are the whole run's")
json.dump(r, open(os.path.join(out, "run.json"), "w"), indent=2)
PY
echo "scripts/cut_run.sh: the first $window s of $run in $out"
