#!/usr/bin/env bash
# kiln-pde against SciPy's solve_ivp, measured side by side in one run.
# usage: bash bench/compare_scipy.sh      (needs ../shared/peers/python, PyPI;
#        REPEATS=n alternating runs of each side, default 3)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
peers=${PEERS:-$root/../shared/peers/python}
[ -d "$peers" ] || { echo "peer scripts not found at $peers (set PEERS=...)" >&2; exit 2; }
work=$(mktemp -d)
[ -n "${KEEP:-}" ] && echo "work folder: $work" >&2
trap '[ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT   # KEEP=1: keep the JSON files
cp -r "$peers"/. "$work"/           # shared/ is read-only: run from a copy
python3 -m venv "$work/.venv"
"$work/.venv/bin/pip" install -q numpy==2.4.6 scipy==1.17.1 lmfit==1.3.4
(cd "$root" && cargo build --release -q)
# Both sides REPEATS times (default 3), alternating, each timing its best
# of several solves; every entry keeps its fastest time over the repeats,
# so that a slow spell of this shared machine during one side's turn does
# not decide a ratio (two single runs on 2026-12-17 differed by up to 2x).
reps=${REPEATS:-3}
for i in $(seq "$reps"); do
  "$work/.venv/bin/python" "$root/bench/scipy_baseline.py" "$work" > "$work/scipy_$i.json"
  "$root/target/release/kiln" bench pde --json > "$work/kiln_$i.json"
done
"$work/.venv/bin/python" - "$work" "$reps" <<'PY'
import json, sys
w, reps = sys.argv[1], int(sys.argv[2])
S = [json.load(open(f"{w}/scipy_{i}.json")) for i in range(1, reps + 1)]
K = [json.load(open(f"{w}/kiln_{i}.json")) for i in range(1, reps + 1)]
def fastest_by(rows_of, key):
    best = {}
    for rows in rows_of:
        for r in rows:
            k = key(r)
            if k not in best or r["wall_s"] < best[k]["wall_s"]:
                best[k] = r
    return best
s = S[0]
const = fastest_by([x["const"] for x in S], lambda r: (r["method"], r["jac"], r["N"], r["tol"]))
s["const"] = list(const.values())
s["fastest"] = min(s["const"], key=lambda r: r["wall_s"])
nl = fastest_by([x["nonlinear"] for x in S], lambda r: (r["case"], r["tol"]))
s["nonlinear"] = [nl[(r["case"], r["tol"])] for r in S[0]["nonlinear"]]
k = K[0]
for g in ["same_grid", "any_grid"]:
    k[g] = min((x[g] for x in K), key=lambda r: r["wall_s"])
for c in ["cell_steps_per_s_linear", "cell_steps_per_s_nonlinear_a100"]:
    k[c] = max(x[c] for x in K)
for j, case in enumerate(k["nonlinear"]):
    runs = fastest_by([x["nonlinear"][j]["runs"] for x in K], lambda r: (r["scheme"], r["tol"]))
    case["runs"] = [runs[(r["scheme"], r["tol"])] for r in case["runs"]]
json.dump(s, open(f"{w}/scipy.json", "w"))
json.dump(k, open(f"{w}/kiln.json", "w"))
print(f"(each entry: its fastest time over {reps} alternating runs of each side)")
PY
# fits: SciPy curve_fit and kiln fit on the peers' synthetic profiles
"$work/.venv/bin/python" "$root/bench/scipy_fit.py" "$work" "$work/synthetic.csv" > "$work/scipy_fit.json"
for i in 1 2 3 4 5 6 7; do
  "$root/target/release/kiln" fit "$work/synthetic.csv" --method series --sampling point-values --json
done > "$work/kiln_fit.jsonl"
echo "kiln fit on the same data (point values), every method:"
for m in "norm" "erf" "erf --t-cut-s 10" "fv" "fv --t0"; do
  printf '  --method %-18s ' "$m"
  "$root/target/release/kiln" fit "$work/synthetic.csv" --method $m --sampling point-values --json
done
"$work/.venv/bin/python" - "$work/scipy.json" "$work/kiln.json" "$work/scipy_fit.json" "$work/kiln_fit.jsonl" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); k = json.load(open(sys.argv[2]))
sf = json.load(open(sys.argv[3])); kf = [json.loads(l) for l in open(sys.argv[4]) if l.strip()]
kw = sorted(x["wall_s"] for x in kf)[len(kf) // 2]
print("Series fit of the peers' synthetic data (574 points, point values):")
print(f"  SciPy curve_fit: D = {sf['d_cm2_s']:.9f} +- {sf['d_stderr_cm2_s']:.6f} cm^2/s, {sf['wall_s_median']*1e3:.2f} ms (median of 7)")
print(f"  lmfit Model.fit: D = {sf['lmfit_d_cm2_s']:.9f} +- {sf['lmfit_d_stderr_cm2_s']:.6f} cm^2/s, {sf['lmfit_wall_s_median']*1e3:.2f} ms (median of 7)")
print(f"  kiln fit:        D = {kf[0]['d_cm2_s']:.9f} +- {kf[0]['d_stderr_cm2_s']:.6f} cm^2/s, {kw*1e3:.2f} ms (median of 7)")
print(f"  relative difference in D (kiln vs curve_fit): {abs(kf[0]['d_cm2_s'] / sf['d_cm2_s'] - 1):.1e}; curve_fit/kiln = {sf['wall_s_median'] / kw:.0f}, lmfit/kiln = {sf['lmfit_wall_s_median'] / kw:.0f}")
f = s["fastest"]
print(f"Constant D, L2 error at the cell centres at t = 50 s < {s['target_l2_t50']:g} (one run, this machine):")
print(f"  SciPy {f['method']} jac={f['jac']} N={f['N']} rtol=atol={f['tol']:g}: {f['wall_s']*1e3:.3f} ms (L2 {f['l2_t50']:.2e})")
for what, key in [("same grid", "same_grid"), ("any grid", "any_grid")]:
    g = k[key]
    print(f"  kiln ({what}) N={g['cells']} {g['config']}: {g['wall_s']*1e3:.4f} ms (L2 {g['l2_t50']:.2e}, {g['steps']} steps): SciPy/kiln = {f['wall_s']/g['wall_s']:.0f}")
def cancelled(r, runs):
    """For an adaptive run: the run of the same settings at a tenth of its
    tolerance when that one deviates more than twice as much (the run's own
    small deviation is then a cancellation of errors), else None."""
    if "graded" in r["scheme"]:
        return None
    tighter = [x for x in runs if x["scheme"] == r["scheme"] and abs(x["tol"] / r["tol"] - 0.1) < 1e-6]
    if tighter and r["max_dev_t50"] < 0.5 * tighter[0]["max_dev_t50"]:
        return tighter[0]
    return None
print("Nonlinear cases, N = 400, to t = 50 s, at equal accuracy (max deviation at t = 50 s from kiln's SDIRK4 rtol=atol=1e-11 solution on the same grid):")
for case in ["driftsat", "a100", "a100sat"]:
    kc = next(x for x in k["nonlinear"] if x["case"] == case)
    ref = kc["reference_t50"]
    for a in [x for x in s["nonlinear"] if x["case"] == case]:
        dev = max(abs(p - q) for p, q in zip(a["c_t50"], ref))
        print(f"  {case}: SciPy LSODA tol {a['tol']:g}: {a['wall_s']*1e3:.2f} ms, {a['nfev']} rhs (deviation {dev:.1e})")
        # kiln's fastest run at least as accurate: adaptive steps only, and
        # any run of the ladder (graded fixed steps included)
        for what, runs in [("adaptive", [r for r in kc["runs"] if "graded" not in r["scheme"]]), ("any", kc["runs"])]:
            ok = [r for r in runs if r["max_dev_t50"] <= dev]
            if not ok:
                print(f"    kiln ({what}): no run of the ladder is as accurate")
                continue
            b = min(ok, key=lambda r: r["wall_s"])
            print(f"    kiln ({what}) {b['scheme']} tol {b['tol']:g}: {b['wall_s']*1e3:.3f} ms, {b['newton_iterations']} Newton iterations (deviation {b['max_dev_t50']:.1e}): SciPy/kiln = {a['wall_s']/b['wall_s']:.1f}")
            c = cancelled(b, runs)
            if c is not None:
                # a deviation below what the same settings reach at a tighter
                # tolerance is a cancellation of errors, not something a user
                # could ask for: the fastest run without one as well
                steady = [r for r in ok if cancelled(r, runs) is None]
                line = f"      (a cancellation of errors: at tol {c['tol']:g} the same settings deviate {c['max_dev_t50']:.1e}"
                if steady:
                    d = min(steady, key=lambda r: r["wall_s"])
                    line += f"; without one: {d['scheme']} tol {d['tol']:g}: {d['wall_s']*1e3:.3f} ms (deviation {d['max_dev_t50']:.1e}): SciPy/kiln = {a['wall_s']/d['wall_s']:.1f})"
                else:
                    line += ")"
                print(line)
PY
