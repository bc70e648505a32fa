#!/usr/bin/env bash
# kiln-pde against SciPy's solve_ivp, measured side by side in one run.
# usage: bash bench/compare_scipy.sh      (needs ../shared/peers/python, PyPI)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${PEERS:-$root/../shared/peers/python}
[ -d "$peers" ] || { echo "peer scripts not found at $peers (set PEERS=...)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$peers"/. "$work"/           # shared/ is read-only: run from a copy
python3 -m venv "$work/.venv"
"$work/.venv/bin/pip" install -q numpy==2.4.6 scipy==1.17.1
(cd "$root" && cargo build --release -q)
"$work/.venv/bin/python" "$root/bench/scipy_baseline.py" "$work" > "$work/scipy.json"
"$root/target/release/kiln" bench pde --json > "$work/kiln.json"
"$work/.venv/bin/python" - "$work/scipy.json" "$work/kiln.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); k = json.load(open(sys.argv[2]))
f = s["fastest"]
print(f"constant D, L2 error at the cell centres at t = 50 s < {s['target_l2_t50']:g} (same machine, same run):")
print(f"  SciPy {f['method']} jac={f['jac']} N={f['N']} rtol=atol={f['tol']:g}: {f['wall_s']*1e3:.3f} ms (L2 {f['l2_t50']:.2e})")
print(f"  kiln  TR-BDF2 N={k['cells']} rtol=atol={k['tol']:g}: {k['time_to_target_s']*1e3:.3f} ms (L2 {k['l2_t50']:.2e})")
print(f"  ratio SciPy / kiln: {f['wall_s']/k['time_to_target_s']:.1f}")
for a in s["nonlinear"]:
    b = next(x for x in k["nonlinear"] if x["case"] == a["case"])
    print(f"  {a['case']}: SciPy {a['method']} N=400 tol 1e-6 {a['wall_s']*1e3:.2f} ms, kiln N=400 tol 1e-6 {b['wall_s']*1e3:.2f} ms: ratio {a['wall_s']/b['wall_s']:.1f}")
PY
