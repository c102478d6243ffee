import numpy as np, sys
from shearzone.compare import shear_rate_zone, erf_profile
R = np.arange(0.25, 100.0, 0.5)
rng = np.random.default_rng(int(sys.argv[1])); N=int(sys.argv[2])
rows=[]
for frac in (0.3, 0.4, 0.5, 0.6):
    for i in range(N):
        rs = rng.uniform(40, 70); d = rng.uniform(4, 12)
        w = erf_profile(R, rs, d, 1) + rng.normal(0, 0.003, R.size)
        valid = (rng.random(R.size) >= frac).astype(int)
        z = shear_rate_zone(R, w, valid=valid, omega_norm_err=np.full(R.size, 0.003))
        if not np.isfinite(z.R_s_mm): continue
        sig = z.delta_mm/np.sqrt(2)
        ru = R[valid==1]
        inwin = ru[(ru > z.R_s_mm - 2*sig) & (ru < z.R_s_mm + 2*sig)]
        # largest gap between consecutive used rings overlapping the window
        allr = ru
        gaps = np.diff(allr); mids = 0.5*(allr[1:]+allr[:-1])
        near = np.abs(mids - z.R_s_mm) < 2*sig
        g = gaps[near].max() if near.any() else np.inf
        cover = inwin.size / (4*sig/0.5)
        rows.append((frac, g/sig, g, cover, (z.R_s_mm-rs)/z.R_s_err_mm, z.R_s_err_mm, (z.delta_mm-d)/z.delta_err_mm))
a=np.array(rows)
for lo,hi in ((0,0.3),(0.3,0.5),(0.5,0.75),(0.75,1.0),(1.0,9)):
    m=(a[:,1]>=lo)&(a[:,1]<hi)
    if m.sum(): print(f"max gap {lo}-{hi} sigma: n {m.sum()} R_s RMS z {np.sqrt(np.mean(a[m,4]**2)):.2f} beyond3 {np.mean(abs(a[m,4])>3):.3f} delta RMS z {np.sqrt(np.mean(a[m,6]**2)):.2f} b3 {np.mean(abs(a[m,6])>3):.3f}")
for lo,hi in ((1.5,2.5),(2.5,3.5),(3.5,9)):
    m=(a[:,2]/0.5>=lo)&(a[:,2]/0.5<hi)
    if m.sum(): print(f"max gap {lo}-{hi} spacings: n {m.sum()} R_s RMS z {np.sqrt(np.mean(a[m,4]**2)):.2f} beyond3 {np.mean(abs(a[m,4])>3):.3f}")
