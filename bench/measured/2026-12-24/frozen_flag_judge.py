"""Judge `frozen_flag_decide.py`'s rows against `frozen_flag_criteria.md`.

python frozen_flag_judge.py M_ROWS.jsonl Z_ROWS.jsonl
"""

from __future__ import annotations

import json
import sys

import numpy as np


def rms(z: list[float]) -> float:
    return float(np.sqrt(np.mean(np.square(z)))) if z else float("nan")


def main() -> None:
    m = [json.loads(line) for line in open(sys.argv[1])]
    z = [json.loads(line) for line in open(sys.argv[2])]
    flagged = [r for r in m if r["frozen"]]
    clear = [r for r in m if not r["frozen"]]
    late = [r for r in flagged if r["disk_move_px"] >= 0.15]
    print(f"M: {len(m)} films, {len(flagged)} flagged")
    print(f"  1. flagged with a true motion of 0.15 px or more: {len(late)}")
    n_z = sum(r["frozen"] for r in z)
    print(f"  2. Z: flagged {n_z} of {len(z)} (RMS z {rms([r['z'] for r in z]):.2f})")
    zc = [r["z"] for r in clear]
    print(
        f"  3. not flagged: {len(clear)} films, RMS z {rms(zc):.2f}, "
        f"beyond 3 sigma {sum(abs(v) > 3 for v in zc)}"
    )
    zf = [r["z"] for r in flagged]
    print(
        f"  4. flagged: RMS z {rms(zf):.2f}, beyond 3 sigma {sum(abs(v) > 3 for v in zf)}, "
        f"true motion {min(r['disk_move_px'] for r in flagged):.3f}-"
        f"{max(r['disk_move_px'] for r in flagged):.3f} px"
    )
    unflagged_low = [r for r in clear if r["disk_move_px"] < 0.1]
    print(f"  not flagged under 0.1 px of true motion: {len(unflagged_low)}")
    for r in m:
        if abs(r["z"]) > 3:
            print(
                f"  beyond 3 sigma: {r['seed']} moved {r['disk_move_px']:.3f} px, z {r['z']:+.2f}, "
                f"flagged {r['frozen']}"
            )


if __name__ == "__main__":
    main()
