#!/usr/bin/env bash
# Leave-one-out judgement of "borrow the arrest from reference runs" on the
# paper scene's seven realisations run to 50 s (issue on arrested mixing):
# for each seed, the other six's building counter-flux fitted on 0-50 s
# (their model.json candidate constant+building-exchange: tau_s and
# u_inf_cm_s) become a --hold-from file; D and t0 are fitted on the seed's
# own 0-20 s (kiln fit --out), and the candidate's prediction of 20.5-50 s
# is judged against its DEM (kiln predict --against). Evaluation after the
# fact: the rule was formed after seeing these seven runs.
#
#   scripts/arrest_loo.sh KILN OUT [KEEP]
#
# writes OUT/seedN/{refs.csv,fit/,judged/} and OUT/summary.csv; with KEEP
# (a folder in the project) copies the small files there. FORM=per_d
# borrows u_inf in proportion to D instead (the references' u_inf/D, column
# u_inf_per_d_per_cm: the arrested width D/|u_inf| borrowed, D fitted).
# SEEDS (default "1 2 3 4 5 6 7") lists the realisations; each is judged
# with all the others as references.
set -euo pipefail
seeds=${SEEDS:-1 2 3 4 5 6 7}
form=${FORM:-at}
case "$form" in
  at) column=u_inf_cm_s ;;
  per_d) column=u_inf_per_d_per_cm ;;
  *) echo "FORM=$form: allowed at or per_d" >&2; exit 2 ;;
esac
kiln=${1:?usage: scripts/arrest_loo.sh KILN OUT [KEEP]}
out=${2:?usage: scripts/arrest_loo.sh KILN OUT [KEEP]}
keep=${3:-}
repo=$(git rev-parse --show-toplevel)
run_dir() { if [ "$1" = 1 ]; then echo "$repo/figures/paper_run"; else echo "$repo/results/paper_trends/seeds_50s/seed$1"; fi; }
mkdir -p "$out"
echo "seed,tau_s_held,u_inf_cm_s,u_inf_per_d_per_cm,d_cm2_s,t0_s,worst_slice_rms,worst_at_s,mixing_50s,dem_mixing_50s,miss,interval_lo,interval_hi" > "$out/summary.csv"
for s in $seeds; do
  d="$out/seed$s"
  rm -rf "$d"; mkdir -p "$d"
  {
    echo "# the building counter-flux of the paper scene's seeds other than $s, fitted on 0-50 s (model.json)"
    echo "tau_s,$column"
    for k in $seeds; do
      [ "$k" = "$s" ] && continue
      python3 - "$(run_dir "$k")/model.json" "$form" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
c = [c for c in m["candidates"] if c["name"] == "constant+building-exchange"][0]
p = {q["name"]: q["value"] for q in c["parameters"]}
u = p["u_inf_cm_s"] if sys.argv[2] == "at" else p["u_inf_cm_s"] / p["d_cm2_s"]
print(f"{p['tau_s']:.4f},{u:.6f}  # {sys.argv[1].split('/')[-2]}")
PY
    done
  } > "$d/refs.csv"
  prof="$(run_dir "$s")/profiles.csv"
  "$kiln" fit "$prof" --method series --window-s 0,20 --hold-from "$d/refs.csv" --out "$d/fit" > "$d/fit.txt" 2>&1
  "$kiln" predict "$d/fit/model.json" --candidate constant+building-exchange --against "$prof" --out "$d/judged" > "$d/judged.txt" 2>&1
  python3 - "$d" "$s" >> "$out/summary.csv" <<'PY'
import json, sys
d, s = sys.argv[1], sys.argv[2]
m = json.load(open(f"{d}/fit/model.json"))
c = [c for c in m["candidates"] if c["name"] == "constant+building-exchange"][0]
p = {q["name"]: q["value"] for q in c["parameters"]}
j = json.load(open(f"{d}/judged/predict.json"))
a = j["against"]
last = open(f"{d}/judged/against.csv").read().split()[-1].split(",")
mix, dem = float(last[4]), float(last[5])
i = j.get("bootstrap_interval") or {}
lo, hi = (i.get("mixing_index_end") or [float("nan")] * 2)
print(f"{s},{p['tau_s']:.3f},{p['u_inf_cm_s']:.5f},{p['u_inf_cm_s'] / p['d_cm2_s']:.4f},{p['d_cm2_s']:.5f},{p['t0_s']:.3f},{a['worst_heldout_rms']:.4f},{a['worst_heldout_rms_t_s']},{mix:.4f},{dem:.4f},{abs(mix - dem):.4f},{lo:.4f},{hi:.4f}")
PY
  echo "seed $s done"
done
if [ -n "$keep" ]; then
  mkdir -p "$keep"
  cp "$out/summary.csv" "$keep/"
  for s in $seeds; do
    mkdir -p "$keep/seed$s"
    cp "$out/seed$s/refs.csv" "$out/seed$s/fit.txt" "$keep/seed$s/"
    cp "$out/seed$s/fit/model.json" "$keep/seed$s/model.json"
    cp "$out/seed$s/judged/predict.json" "$out/seed$s/judged/against.csv" "$out/seed$s/judged/mixing.svg" "$keep/seed$s/"
  done
fi
