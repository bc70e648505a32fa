"""SciPy's curve_fit on the peers' synthetic profiles (series model, 574
points), timed in the same run as `kiln fit --method series`. Writes the data
as tidy CSV for kiln (argument 2) and prints one JSON object.

Uses the peer scripts of ../shared/peers/python (a writable copy whose
folder is the first argument).
"""
import json
import sys
import time
import warnings

sys.path.insert(0, sys.argv[1])
import numpy as np  # noqa: E402
from scipy.optimize import curve_fit  # noqa: E402

import fit_baseline as fb  # noqa: E402

warnings.simplefilter("ignore")
ctrue, cobs = fb.make_data()
with open(sys.argv[2], "w") as f:
    f.write("t_s,z_cm,c\n")
    for i, t in enumerate(fb.TIMES):
        for j, z in enumerate(fb.ZS):
            f.write(f"{float(t)!r},{float(z)!r},{float(cobs[i, j])!r}\n")
Z, T = np.meshgrid(fb.ZS, fb.TIMES)
z_all, t_all, y_all = Z.ravel(), T.ravel(), cobs.ravel()


def cf():
    return curve_fit(fb.series_zt, np.vstack([z_all, t_all]), y_all, p0=[0.01], bounds=(1e-6, 1.0))


times = []
for _ in range(7):
    t0 = time.perf_counter()
    p, cov = cf()
    times.append(time.perf_counter() - t0)
import lmfit  # noqa: E402


def lm():
    mod = lmfit.Model(lambda z, t, D: fb.series_zt((z, t), D), independent_vars=["z", "t"])
    pars = mod.make_params(D=dict(value=0.01, min=1e-6, max=1.0))
    return mod.fit(y_all, pars, z=z_all, t=t_all)


lt = []
for _ in range(7):
    t0 = time.perf_counter()
    r = lm()
    lt.append(time.perf_counter() - t0)
print(json.dumps(dict(d_cm2_s=float(p[0]), d_stderr_cm2_s=float(np.sqrt(cov[0, 0])),
                      wall_s_median=float(np.median(times)), wall_s_min=float(min(times)),
                      lmfit_d_cm2_s=float(r.params["D"].value), lmfit_d_stderr_cm2_s=float(r.params["D"].stderr),
                      lmfit_wall_s_median=float(np.median(lt)))))
