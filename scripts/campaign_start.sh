#!/usr/bin/env bash
# Starts (or continues) a sweep of the paper-trend campaign on a machine
# where nothing of it survives: docs/campaign.md.
#
#   scripts/campaign_start.sh SWEEP RUNS [KEPT] [-- SWEEP_FLAGS...]
#
# builds the DEM binary of $DEM_COMMIT (default: the campaign's, be994f0)
# once into $BIN_DIR (default ~/kiln-bin), from a git worktree outside this
# one, so that rebuilding the project never changes a running binary;
# copies sweeps/ and scenes/ beside RUNS, so that editing the project does
# not change a sweep that is running; copies every point kept in KEPT
# (results/paper_trends/NAME, when given) into RUNS, so that the sweep
# skips them (a point with model.json, run.json and index.html is done);
# and starts `kiln sweep SWEEP --out RUNS --jobs 1 SWEEP_FLAGS` in the
# background, its log in RUNS.log. A killed point resumes from its
# checkpoint where RUNS survived; the shared settled bed is recomputed
# (deterministic) where it did not.
#
#   scripts/campaign_start.sh sweeps/paper_rho.toml ~/kiln-runs/rho results/paper_trends/rho
#   scripts/campaign_start.sh sweeps/paper_seeds67_50s.toml ~/kiln-runs/seeds67_50s -- --shard 0/2
set -euo pipefail
sweep=${1:?usage: scripts/campaign_start.sh SWEEP RUNS [KEPT] [-- SWEEP_FLAGS...]}
runs=${2:?usage: scripts/campaign_start.sh SWEEP RUNS [KEPT] [-- SWEEP_FLAGS...]}
shift 2
kept=""
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  kept=$1
  shift
fi
if [ $# -gt 0 ] && [ "$1" = "--" ]; then shift; fi
repo=$(git rev-parse --show-toplevel)
commit=${DEM_COMMIT:-be994f0}
bins=${BIN_DIR:-$HOME/kiln-bin}
bin="$bins/kiln-$commit"
if [ ! -x "$bin" ]; then
  mkdir -p "$bins"
  wt="$bins/src-$commit"
  if [ ! -d "$wt" ]; then
    git -C "$repo" worktree prune
    git -C "$repo" worktree add --detach "$wt" "$commit"
  fi
  (cd "$wt" && CARGO_TARGET_DIR="$bins/target-$commit" cargo build --release --locked)
  cp "$bins/target-$commit/release/kiln" "$bin"
fi
mkdir -p "$runs"
base=$(dirname "$runs")
cp -r "$repo/sweeps" "$repo/scenes" "$base/"
if [ -n "$kept" ]; then
  for p in "$kept"/point_*; do
    [ -d "$p" ] || continue
    n=$(basename "$p")
    if [ ! -e "$runs/$n" ]; then cp -r "$p" "$runs/$n"; fi
  done
fi
cd "$base"
nohup "$bin" sweep "sweeps/$(basename "$sweep")" --out "$runs" --jobs 1 "$@" > "$runs.log" 2>&1 &
echo "kiln sweep (binary $bin) running as pid $!; log $runs.log"
