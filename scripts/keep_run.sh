#!/usr/bin/env bash
# Keeps a finished DEM run's small files in the project and post-processes
# them as a campaign point is kept (docs/campaign.md):
#
#   scripts/keep_run.sh RUN DEST [FIT_WINDOW_S]
#
# copies profiles.csv, run.json, micro.csv, segregation.csv, radial.csv,
# angles_mean.csv, energy.csv and section_*.csv from RUN to DEST (never
# tracks, snapshots or checkpoints), redraws DEST with `kiln figures`
# (model.json refitted), writes `kiln fit --method series` (with the growth
# exponent and the window test) into DEST/diagnostics.txt, and, where the
# run is longer than FIT_WINDOW_S (default: 5 revolutions, 300/omega_rpm s),
# fits the reduced model on [0, FIT_WINDOW_S] and judges its prediction on
# the rest: DEST/heldout/ (model.json, against.csv, predict.json, figures).
set -euo pipefail
run=${1:?usage: scripts/keep_run.sh RUN DEST [FIT_WINDOW_S]}
dest=${2:?usage: scripts/keep_run.sh RUN DEST [FIT_WINDOW_S]}
kiln=${KILN:-kiln}
mkdir -p "$dest"
for f in profiles.csv run.json micro.csv segregation.csv radial.csv angles_mean.csv energy.csv; do
  if [ -f "$run/$f" ]; then cp "$run/$f" "$dest/"; fi
done
for f in "$run"/section_*.csv; do
  if [ -f "$f" ]; then cp "$f" "$dest/"; fi
done
rm -f "$dest/model.json"
"$kiln" figures "$dest"
omega=$(grep -o '"omega_rpm": *[0-9.eE+-]*' "$dest/run.json" | head -n 1 | sed 's/.*: *//' || true)
omega_flag=()
if [ -n "$omega" ]; then omega_flag=(--omega-rpm "$omega"); fi
"$kiln" fit "$dest/profiles.csv" --method series "${omega_flag[@]}" > "$dest/diagnostics.txt"
window=${3:-}
if [ -z "$window" ] && [ -n "$omega" ]; then
  window=$(awk -v o="$omega" 'BEGIN { print 300 / o }')
fi
last=$(tail -n 1 "$dest/profiles.csv" | cut -d, -f1)
if [ -n "$window" ] && awk -v l="$last" -v w="$window" 'BEGIN { exit !(l > w) }'; then
  rm -rf "$dest/heldout"
  "$kiln" fit "$dest/profiles.csv" --method fv --t0 --window-s "0,$window" --out "$dest/heldout/fit"
  "$kiln" predict "$dest/heldout/fit/model.json" --against "$dest/profiles.csv" --out "$dest/heldout/judged"
fi
