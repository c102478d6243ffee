"""Criterion F2 of dark_wall_criteria.md: end to end, auto-calibrated.

    python dark_wall_end_to_end.py OUT.jsonl FILMS_DIR SEED...

Renders the hard survey's draw for each seed with the auto framing and its drawn frame count
(at most 60) into FILMS_DIR/e<seed> (kept, with the truth pickled beside it, so that two
versions of the code read the same film), runs ``run_piv`` with nothing given and appends
``survey_independent.read``'s row. The code is whatever ``shearzone`` PYTHONPATH gives.
"""

import dataclasses
import json
import pickle
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1]))  # bench/
from survey_independent import F, auto_frame_px, hard_case, read  # noqa: E402

import shearzone  # noqa: E402


def film_case(seed: int):
    """The hard survey's draw for `seed` as filmed here: auto framing, at most 60 frames."""
    c, _auto, _drawn = hard_case(seed)
    return dataclasses.replace(
        c,
        n_frames=min(c.n_frames, 60),
        size_px=auto_frame_px(c.mm_per_px, 1.15),
    )


def film(case, folder: Path):
    """The truth of `case` rendered into `folder`, read back when rendered before."""
    tf = folder / "truth.pkl"
    if tf.exists():
        return pickle.loads(tf.read_bytes())
    truth = F.render_case(case, folder)
    tf.write_bytes(pickle.dumps(truth))
    return truth


def write_row(out, row: dict, folder: Path, truth) -> None:
    """Run ``run_piv`` auto-calibrated on `folder`, add its judged numbers (or the refusal) to
    `row` and append it to `out` as one JSON line."""
    try:
        row.update(read(folder, truth, auto=True))
    except Exception as e:  # refusals are outcomes
        row["error"] = f"{type(e).__name__}: {str(e)[:200]}"
    out.write(json.dumps(row, default=float) + "\n")
    out.flush()


def main() -> None:
    out_path, films = Path(sys.argv[1]), Path(sys.argv[2])
    with out_path.open("a") as out:
        for s in map(int, sys.argv[3:]):
            c = film_case(s)
            folder = films / f"e{s}"
            truth = film(c, folder)
            row = dict(seed=s, code=shearzone.__file__, wall=c.wall, frames=c.n_frames)
            write_row(out, row, folder, truth)


if __name__ == "__main__":
    main()
