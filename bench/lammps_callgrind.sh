#!/usr/bin/env bash
# LAMMPS's instructions per particle-step on the drum benchmark, under
# callgrind (a count this machine's load does not move), the counterpart of
# kiln's figure in the README (issue 4), and its rate on this machine.
# usage: bash bench/lammps_callgrind.sh
#   needs lmp (apt-get install -y lammps), valgrind, ../shared/peers/lammps
#   (PEERS=... elsewhere); about 2 minutes.
# LAMMPS settles the bed natively (in.drum_lammps, 50,000 steps) and writes a
# restart; from it, bench/in.drum_lammps_cg runs 200 and 400 steps under
# callgrind, and the difference of the two counts over 200 x N particle-steps
# leaves out reading the restart and building the first neighbour list.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${PEERS:-$root/../shared/peers/lammps}
[ -f "$peers/in.drum_lammps" ] || { echo "in.drum_lammps not found in $peers (set PEERS=...)" >&2; exit 2; }
command -v lmp >/dev/null || { echo "lmp not on the PATH: apt-get install -y lammps" >&2; exit 2; }
command -v valgrind >/dev/null || { echo "valgrind not on the PATH: apt-get install -y valgrind" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$peers/in.drum_lammps" "$work/"   # shared/ is read-only: run from a copy
cd "$work"
lmp -in in.drum_lammps -var ppstyle hooke -var yfill 0.008 -var nsettle 50000 -var nrun 0 \
    -var wrst 1 -var restart_out "$work/drum.restart" -log log.settle -screen none
atoms=$(awk '/^Loop time/ {n = $(NF - 1)} END {print n}' log.settle)
lmp -in "$root/bench/in.drum_lammps_cg" -var restart "$work/drum.restart" -var nsteps 2000 \
    -log log.native -screen none
loop=$(awk '/^Loop time/ {print $4}' log.native)
for n in 200 400; do
  valgrind --tool=callgrind --callgrind-out-file="$work/cg.$n" \
    lmp -in "$root/bench/in.drum_lammps_cg" -var restart "$work/drum.restart" -var nsteps "$n" \
    -log "log.$n" -screen none 2> "vg.$n"
done
refs() { awk '/I +refs:/ {gsub(",", "", $NF); print $NF}' "vg.$1"; }
python3 - "$atoms" "$loop" "$(refs 200)" "$(refs 400)" <<'PY'
import sys
atoms, loop, r200, r400 = int(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
per = (r400 - r200) / (200 * atoms)
rate = atoms * 2000 / loop
print(f"LAMMPS gran/hooke, drum benchmark, {atoms} particles, settled bed:")
print(f"  callgrind: {r200:,} instructions for 200 steps, {r400:,} for 400: {per:.0f} per particle-step")
print(f"  native, 2,000 steps: {loop:.3f} s, {rate:.3g} particle-steps/s, {per * rate:.3g} instructions/s")
PY
