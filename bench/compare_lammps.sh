#!/usr/bin/env bash
# kiln-dem against LAMMPS and LIGGGHTS on the drum benchmark of issue 4,
# measured side by side in one run: the same case (LAMMPS:
# shared/peers/lammps/in.drum_lammps; LIGGGHTS: bench/in.drum_liggghts, the
# same model in its syntax), 50,000 settling steps, then three runs of 10,000
# steps, best of three.
# usage: bash bench/compare_lammps.sh    (needs ../shared/peers/lammps and
#        Debian's lammps package: apt-get install -y lammps; LIGGGHTS runs
#        when `liggghts` is on the PATH: apt-get install -y liggghts)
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
lig=""
if command -v liggghts >/dev/null; then
  cp "$root/bench/in.drum_liggghts" "$work/"
  python3 "$root/bench/drum_mesh.py" "$work/drum.stl"
  # (-screen none makes LIGGGHTS 3.8 crash while it reads a mesh)
  (cd "$work" && OMP_NUM_THREADS=1 liggghts -in in.drum_liggghts -var mesh drum.stl \
      -var nsettle "$nsettle" -var nrun "$nrun" -log log.lig -screen /dev/null)
  lig="$work/log.lig"
else
  echo "liggghts not on the PATH (apt-get install -y liggghts): its row is left out" >&2
fi
k1=$("$root/target/release/kiln" bench dem --threads 1 --settle-steps "$nsettle" --steps "$nrun" --json)
k2=$("$root/target/release/kiln" bench dem --threads 2 --settle-steps "$nsettle" --steps "$nrun" --json)
python3 - "$work/log.drum" "$nrun" "$k1" "$k2" "$lig" <<'PY'
import json, re, sys
log, nrun = open(sys.argv[1]).read(), int(sys.argv[2])
k1, k2 = json.loads(sys.argv[3]), json.loads(sys.argv[4])
liglog = open(sys.argv[5]).read() if sys.argv[5] else None
def measured(text):
    """(particle-steps/s of the best of the last three loops, loop times, thermo lines)."""
    loops = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+)", text)]
    natoms = int(re.findall(r"Loop time of [0-9.eE+-]+ on \d+ procs for \d+ steps with (\d+) atoms", text)[-1])
    # thermo lines: step, atoms, ke, rke, cnav, cpu
    thermo = re.findall(r"^\s*(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s+[0-9.eE+-]+\s*$", text, re.M)
    return natoms * nrun / min(loops[-3:]), loops[-3:], thermo
lmp, loops, thermo = measured(log)
cpu = re.findall(r"([0-9.]+)% CPU use", log)
lig = None
if liglog:
    lig, lig_loops, lig_thermo = measured(liglog)
def row(name, threads, rate):
    to_lig = f"{rate / lig:>20.2f}" if lig else ""
    print(f"{name:<26}{threads:>8}{rate:>20.3e}{rate / lmp:>18.2f}{to_lig}")
print(f"{'code':<26}{'threads':>8}{'particle-steps/s':>20}{'ratio to LAMMPS':>18}" + (f"{'ratio to LIGGGHTS':>20}" if lig else ""))
row("LAMMPS (Debian lammps)", 1, lmp)
if lig:
    row("LIGGGHTS (Debian liggghts)", 1, lig)
for k in (k1, k2):
    row("kiln bench dem", k["threads"], k["particle_steps_per_s"])
print(f"LAMMPS loop times {loops} s, CPU use {cpu[-3:]} %")
print("LAMMPS thermo (step atoms ke rke cnav):")
for t in thermo[-6:]:
    print("  ", " ".join(t))
if liglog:
    print(f"LIGGGHTS loop times {lig_loops} s")
    print("LIGGGHTS thermo (step atoms ke rke cnav):")
    for t in lig_thermo[-6:]:
        print("  ", " ".join(t))
print(f"kiln after settling: kinetic {k1['kinetic_energy_j']:.3e} J, rotational {k1['rotational_energy_j']:.3e} J, "
      f"{k1['contacts_per_particle']:.2f} contacts per particle")
PY
