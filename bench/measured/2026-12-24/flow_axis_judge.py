"""Judge flow_axis_end_to_end.py rows against flow_axis_criteria.md (A-C).

python flow_axis_judge.py BRANCH.jsonl[,MORE] MAIN.jsonl[,MORE]
"""

import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "2026-12-23"))
from dark_wall_judge import load

KEYS = ("rms", "omega0_z", "centre_err_px", "scale_err_pct", "z_rms", "beyond3")


def differ(x: dict, y: dict) -> bool:
    """Whether two rows of one film differ: the refusal, the axis's source, or a number by
    more than 1e-4 of itself (two passes of one code over one film were seen to differ at
    1e-6, when the film was rendered in the same process just before)."""
    if ("error" in x) != ("error" in y) or x.get("center_source") != y.get("center_source"):
        return True
    if "error" in x:
        return x["error"] != y["error"]
    for k in KEYS:
        a, b = x.get(k), y.get(k)
        if (a is None) != (b is None):
            return True
        if a is not None and abs(a - b) > 1e-4 * max(abs(a), abs(b), 1e-6):
            return True
    return False


def main() -> None:
    b, m = load(sys.argv[1]), load(sys.argv[2])
    seeds = sorted(set(b) & set(m))
    print(f"films {len(seeds)} (grains over 5 px)")
    honest = True
    for s in seeds:
        r = b[s]
        if "error" not in r and r["beyond3"] is not None and r["beyond3"] > 0.05:
            honest = False
            print(f"  {s}: {100 * r['beyond3']:.1f} % beyond 3 sigma  <- A FAILS")
    changed = [s for s in seeds if differ(b[s], m[s])]
    moved_main = [s for s in seeds if m[s].get("center_source") == "wall+flow"]
    print(f"main moved the wall's axis on {len(moved_main)}: {moved_main}")
    print(f"changed {len(changed)}:")
    better = 0
    for s in changed:
        rb, rm = b[s], m[s]
        if "error" in rb or "error" in rm:
            print(
                f"  {s}: branch {rb.get('error', 'measured')} | main {rm.get('error', 'measured')}"
            )
            continue
        ok = rb["centre_err_px"] <= 3 * rb["axis_err_stated_px"]
        honest &= ok
        better += rb["centre_err_px"] < rm["centre_err_px"]
        print(
            f"  {s} {rb['wall']} grain {rb['grain_px']} px: axis off {rb['centre_err_px']:.2f} px "
            f"(stated {rb['axis_err_stated_px']:.2f}, {rb['center_source']}) | main "
            f"{rm['centre_err_px']:.2f} ({rm['axis_err_stated_px']:.2f}, {rm['center_source']}); "
            f"beyond3 {100 * rb['beyond3']:.1f} / {100 * rm['beyond3']:.1f} %, z_rms "
            f"{rb['z_rms']:.2f} / {rm['z_rms']:.2f}, omega0 z {rb['omega0_z']:+.2f} / "
            f"{rm['omega0_z']:+.2f}{'' if ok else '  <- A FAILS'}"
        )
    print(f"A (honest): {'met' if honest else 'FAILED'}")
    meas = [s for s in changed if "error" not in b[s] and "error" not in m[s]]
    if meas:
        mb = statistics.median(b[s]["centre_err_px"] for s in meas)
        mm = statistics.median(m[s]["centre_err_px"] for s in meas)
        verdict = "met" if better > len(meas) / 2 and mb < mm else "FAILED"
        print(
            f"B: branch closer on {better} of {len(meas)}, median axis error {mb:.2f} against "
            f"{mm:.2f} px: {verdict}"
        )
    same = [s for s in seeds if s not in moved_main]
    print(
        f"C: of {len(same)} films main did not move, "
        f"{sum(s not in changed for s in same)} identical: "
        f"{'met' if all(s not in changed for s in same) else 'FAILED'}"
    )
    acc = [s for s in seeds if "error" not in b[s]]
    print(
        f"all measured on the branch {len(acc)}: beyond 3 sigma at most "
        f"{100 * max(b[s]['beyond3'] or 0 for s in acc):.1f} %, z_rms "
        f"{min(b[s]['z_rms'] for s in acc):.2f}-{max(b[s]['z_rms'] for s in acc):.2f}; refused "
        f"{[s for s in seeds if 'error' in b[s]]}"
    )


if __name__ == "__main__":
    main()
