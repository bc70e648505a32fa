#!/usr/bin/env bash
# kiln-dem against LAMMPS on the paper scene's own bed (issue 4), measured
# side by side in one run: kiln settles scenes/paper.toml (12,505 spheres);
# the settled bed goes to LAMMPS as a data file
# (dem/examples/checkpoint_to_lammps.rs), and both turn the same bed in the
# same drum. LAMMPS (bench/in.paper_lammps, one core) with the drum
# benchmark's model (gran/hooke) and with rolling resistance as the scene
# has it (pair granular, rolling sds): three runs of NRUN steps, best of
# three. kiln: `kiln dem` from the same settled bed for 3 x NRUN steps on 1
# and 2 threads (the scene's outputs, energy book and rolling resistance
# included). It prints particle-steps/s, the ratios, and what the paper's
# 50 s would take at each rate.
# usage: bash bench/compare_lammps_paper.sh   (apt-get install -y lammps;
#        about 8 minutes; NRUN=10000 by default)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
command -v lmp >/dev/null || { echo "lmp not on the PATH: apt-get install -y lammps" >&2; exit 2; }
nrun=${NRUN:-10000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$root" && cargo build --release -q && cargo build --release -q -p kiln-dem --example checkpoint_to_lammps)
kiln="$root/target/release/kiln"
scene="$root/scenes/paper.toml"
"$kiln" dem "$scene" --out "$work/settle" --duration-s 0.004 --quiet >/dev/null
"$root/target/release/examples/checkpoint_to_lammps" "$work/settle/settled.ckpt" "$work/paper.data"
cp "$root/bench/in.paper_lammps" "$work/"
dt=$(python3 -c "import json; print(json.load(open('$work/settle/run.json'))['dt_s'])")
for style in none sds; do
  (cd "$work" && OMP_NUM_THREADS=1 lmp -in in.paper_lammps -var nrun "$nrun" -var rollstyle "$style" \
      -var dt "$dt" -log "log.$style" -screen none)
done
dur=$(python3 -c "print(3 * $nrun * $dt)")
for th in 1 2; do
  "$kiln" dem "$scene" --out "$work/kiln$th" --settled "$work/settle/settled.ckpt" \
      --duration-s "$dur" --threads "$th" --quiet >/dev/null
done
python3 - "$work" "$nrun" <<'PY'
import json, re, sys
w, nrun = sys.argv[1], int(sys.argv[2])
def lammps(name):
    text = open(f"{w}/log.{name}").read()
    loops = [float(x) for x in re.findall(r"Loop time of ([0-9.eE+-]+)", text)]
    natoms = int(re.findall(r"with (\d+) atoms", text)[-1])
    cn = [float(x) for x in re.findall(r"^\s*\d+\s+\d+\s+[0-9.eE+-]+\s+([0-9.eE+-]+)\s+[0-9.eE+-]+\s*$", text, re.M)]
    return natoms * nrun / min(loops[-3:]), natoms, cn[-1]
hooke, n, cn = lammps("none")
sds, _, cn_sds = lammps("sds")
k = {th: json.load(open(f"{w}/kiln{th}/run.json")) for th in (1, 2)}
steps_50s = 50.0 / k[1]["dt_s"]
print(f"paper scene's settled bed, {n} particles (LAMMPS: {cn:.2f} contacts per particle at the end)")
print(f"{'code':<44}{'threads':>8}{'particle-steps/s':>18}{'vs LAMMPS hooke':>17}{'vs LAMMPS rolling':>19}{'50 s take':>11}")
def row(name, th, rate):
    print(f"{name:<44}{th:>8}{rate:>18.3e}{rate / hooke:>17.2f}{rate / sds:>19.2f}{steps_50s * n / rate / 3600:>9.1f} h")
row("LAMMPS gran/hooke (no rolling resistance)", 1, hooke)
row("LAMMPS granular, rolling sds mu_r 0.01", 1, sds)
for th in (1, 2):
    row("kiln dem (the scene: rolling, outputs)", th, k[th]["particle_steps_per_s"])
PY
