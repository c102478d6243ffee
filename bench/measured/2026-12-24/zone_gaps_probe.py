import numpy as np, sys
from shearzone.compare import shear_rate_zone, erf_profile
R = np.arange(0.25, 100.0, 0.5)
rng = np.random.default_rng(int(sys.argv[1]))
N = int(sys.argv[2])
for frac in (0.0, 0.2, 0.3, 0.4, 0.5, 0.6):
    zr=[]; zd=[]; fin=0
    for i in range(N):
        rs = rng.uniform(40, 70); d = rng.uniform(4, 12)
        w = erf_profile(R, rs, d, 1) + rng.normal(0, 0.003, R.size)
        valid = (rng.random(R.size) >= frac).astype(int)
        z = shear_rate_zone(R, w, valid=valid, omega_norm_err=np.full(R.size, 0.003))
        if np.isfinite(z.R_s_mm):
            fin += 1; zr.append((z.R_s_mm-rs)/z.R_s_err_mm); zd.append((z.delta_mm-d)/z.delta_err_mm)
    zr=np.array(zr); zd=np.array(zd)
    print(f"{frac:.1f}: finite {fin}/{N}; R_s RMS z {np.sqrt(np.mean(zr**2)):.2f} beyond3 {np.mean(abs(zr)>3):.3f}; delta RMS z {np.sqrt(np.mean(zd**2)):.2f} beyond3 {np.mean(abs(zd)>3):.3f}", flush=True)
