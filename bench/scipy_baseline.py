"""SciPy solve_ivp baselines on kiln-pde's benchmark cases, timed in the same
run as `kiln bench pde`. Uses the peer scripts of ../shared/peers/python (a
writable copy whose folder is the first argument); prints one JSON object.

Definitions are the peers': N cells, centres z_i = -L/2 + (i+1/2) h, step IC
as cell averages, L2 = sqrt(h sum e_i^2) at the cell centres against the
series, wall time = one solve to t = 50 s with a stop at t = 1 s.
"""
import json
import sys

sys.path.insert(0, sys.argv[1])
from common import best_of, errors, grid  # noqa: E402
from solvers import run_mol, spec_const  # noqa: E402

TARGET = float(sys.argv[2]) if len(sys.argv) > 2 else 1e-5
out = {"target_l2_t50": TARGET, "const": [], "nonlinear": []}
best = None
for method, jm in [("LSODA", "banded"), ("BDF", "exact"), ("Radau", "exact")]:
    for n in [200, 300, 400, 600, 800]:
        for tol in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8]:
            wall, r, _ = best_of(lambda: run_mol(n, spec_const(), method, tol, tol, jm, [1.0, 50.0]),
                                 min_total=0.5, max_rep=7)
            z, h = grid(n)
            _, l2 = errors(r["out"][50.0], z, h, 50.0)
            if l2 < TARGET:
                row = dict(method=method, jac=jm, N=n, tol=tol, wall_s=wall, l2_t50=l2)
                out["const"].append(row)
                if best is None or wall < best["wall_s"]:
                    best = row
                break
out["fastest"] = best
v0 = 1000 * 0.022 / 7.0
for name, spec in [("driftsat", dict(D0=0.022, a=0.0, drift="sat", v0=v0)),
                   ("a100", dict(D0=0.022, a=100.0, drift=None, v0=0.0)),
                   ("a100sat", dict(D0=0.022, a=100.0, drift="sat", v0=v0))]:
    for tol in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8]:
        wall, r, _ = best_of(lambda: run_mol(400, spec, "LSODA", tol, tol, "banded", [0.1, 1.0, 10.0, 50.0]),
                             min_total=0.5, max_rep=5)
        out["nonlinear"].append(dict(case=name, method="LSODA banded", N=400, tol=tol, wall_s=wall, nfev=int(r["steps"]),
                                     c_t50=[float(x) for x in r["out"][50.0]]))
print(json.dumps(out))
