"""flow_axis_criteria.md: end to end, auto-calibrated, on draws with grains over 5 px.

    python flow_axis_end_to_end.py OUT.jsonl FILMS_DIR SEED...

Like ``../2026-12-23/dark_wall_end_to_end.py`` (the hard survey's draw, auto framing, at most
60 frames, rendered into FILMS_DIR/e<seed> and kept so that two versions of the code read the
same film; ``run_piv`` with nothing given), but only for draws whose grains are over 5 px, the
only ones where the flow's threshold for moving a found axis changes. Rows carry
``center_source`` and the stated axis error. The code is whatever PYTHONPATH gives.
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "2026-12-23"))
sys.path.insert(0, str(HERE.parents[1]))  # bench/
from dark_wall_end_to_end import film, film_case, write_row  # noqa: E402

import shearzone  # noqa: E402


def main() -> None:
    out_path, films = Path(sys.argv[1]), Path(sys.argv[2])
    with out_path.open("a") as out:
        for s in map(int, sys.argv[3:]):
            c = film_case(s)
            grain_px = c.grain_diameter_mm / c.mm_per_px
            if grain_px <= 5.0:
                continue
            folder = films / f"e{s}"
            truth = film(c, folder)
            row = dict(
                seed=s,
                code=shearzone.__file__,
                wall=c.wall,
                grain_px=round(grain_px, 2),
                frames=c.n_frames,
                amplitude=c.amplitude,
            )
            write_row(out, row, folder, truth)


if __name__ == "__main__":
    main()
