#!/usr/bin/env bash
# kiln-dem against LAMMPS on the drum benchmark of issue 4, measured side by
# side in one run: the same case (shared/peers/lammps/in.drum_lammps), 50,000
# settling steps, then three runs of 10,000 steps, best of three.
# usage: bash bench/compare_lammps.sh    (needs ../shared/peers/lammps and
#        Debian's lammps package: apt-get install -y lammps)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${PEERS:-$root/../shared/peers/lammps}
[ -f "$peers/in.drum_lammps" ] || { echo "LAMMPS input not found at $peers (set PEERS=...)" >&2; exit 2; }
command -v lmp >/dev/null || { echo "lmp not on the PATH: apt-get install -y lammps" >&2; exit 2; }
nsettle=${NSETTLE:-50000}
nrun=${NRUN:-10000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$peers/in.drum_lammps" "$work/"          # shared/ is read-only: run from a copy
(cd "$root" && cargo build --release -q)
(cd "$work" && OMP_NUM_THREADS=1 lmp -in in.drum_lammps -var ppstyle hooke -var yfill 0.008 \
    -var nsettle "$nsettle" -var nrun "$nrun" -log log.drum -screen none)
k1=$("$root/target/release/kiln" bench dem --threads 1 --settle-steps "$nsettle" --steps "$nrun" --json)
k2=$("$root/target/release/kiln" bench dem --threads 2 --settle-steps "$nsettle" --steps "$nrun" --json)
python3 - "$work/log.drum" "$nrun" "$k1" "$k2" <<'PY'
import json, re, sys
log, nrun = open(sys.argv[1]).read(), int(sys.argv[2])
k1, k2 = json.loads(sys.argv[3]), json.loads(sys.argv[4])
loops = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+)", log)]
cpu = re.findall(r"([0-9.]+)% CPU use", log)
natoms = int(re.findall(r"Loop time of [0-9.eE+-]+ on \d+ procs for \d+ steps with (\d+) atoms", log)[-1])
best = min(loops[-3:])
lmp = natoms * nrun / best
# thermo lines: step, atoms, ke, rke, cnav, cpu
thermo = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s+[0-9.eE+-]+\s*$", log, re.M)
print(f"{'code':<26}{'threads':>8}{'particle-steps/s':>20}{'ratio to LAMMPS':>18}")
print(f"{'LAMMPS (Debian lammps)':<26}{1:>8}{lmp:>20.3e}{1.0:>18.2f}")
for k in (k1, k2):
    print(f"{'kiln bench dem':<26}{k['threads']:>8}{k['particle_steps_per_s']:>20.3e}{k['particle_steps_per_s']/lmp:>18.2f}")
print(f"LAMMPS loop times {loops[-3:]} s, CPU use {cpu[-3:]} %")
print("LAMMPS thermo (step atoms ke rke cnav):")
for t in thermo[-6:]:
    print("  ", " ".join(t))
print(f"kiln after settling: kinetic {k1['kinetic_energy_j']:.3e} J, rotational {k1['rotational_energy_j']:.3e} J, "
      f"{k1['contacts_per_particle']:.2f} contacts per particle")
PY
