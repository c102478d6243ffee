"""Grains wider than a ring: the stated errors must cover the texture bias of their chords.

Footage from the independent renderer (``tests/independent_footage.py``) at 500 x 500 px, 30
frames, a rough bottom (rigid core out to ~45 mm) and 1 mm rings, so each ring samples chords of
grains 4-9 times wider than itself. Before ``PivParams.texture_chord_error`` 13-21 % of the valid
rings were beyond 3 stated sigma on such footage (issue 9, item 1).
"""

from __future__ import annotations

import warnings

import independent_footage as F  # the renderer beside this file (tests/)
import numpy as np
import pytest

from shearzone.piv import run_piv
from shearzone.piv.uncertainty import chord_texture_error


def _z(folder, truth, **params):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the axis check may warn; the errors are tested here
        ds = run_piv(
            folder, progress=False, center_px=truth.center_px, mm_per_px=truth.mm_per_px, **params
        )
    r = ds.r.values
    ok = (ds.valid.values == 1) & (r >= 5) & (r <= 95)
    om = abs(float(ds.attrs["omega_drive"]))
    z = (ds.omega_norm.values - truth.omega_norm(r)) / (ds.omega_err.values / om)
    z0 = (float(ds.omega0_norm) - truth.omega0_norm) / (float(ds.omega0_err) / om)
    return z[ok], z0


def _footage(tmp_path, grain_px: float, mm_per_px: float, seed: int):
    case = F.Case(
        size_px=(500, 500),
        mm_per_px=mm_per_px,
        center_offset_px=(9.3, -6.6),
        wall="bright",
        wall_width_mm=6.0,
        n_frames=30,
        fps=25.0,
        omega_drive=0.5 * mm_per_px * 25 / 50,  # 0.5 px a frame at r = 50 mm
        grain_diameter_mm=grain_px * mm_per_px,
        seed=seed,
    )
    return F.render_case(case, tmp_path)


def test_chord_error_scaling():
    # the law of the docstring: (d / r)^1.5 for rings narrower than a grain, whatever the width
    e = chord_texture_error(1.0, np.array([10.0, 40.0]), 6.0, 1.0, 0.07)
    assert e[0] / e[1] == pytest.approx(4.0**1.5)  # falls as r^-1.5
    assert chord_texture_error(1.0, 10.0, 6.0, 0.5, 0.07) == pytest.approx(e[0])  # w < d
    assert chord_texture_error(-2.0, 10.0, 6.0, 1.0, 0.07) == pytest.approx(2 * e[0])  # |omega|
    # a ring wider than its grains sees only the grains its two edges cut: sqrt(2) d / w
    wide = chord_texture_error(1.0, 10.0, 1.0, 4.0, 0.07)
    assert wide == pytest.approx(0.07 * 0.1 * np.sqrt(1 / (20 * np.pi)) * np.sqrt(2) / 4)


@pytest.mark.slow
def test_grains_wider_than_a_ring_are_honest_and_were_not(tmp_path):
    # 14 px grains at 0.44 mm/px (d = 6.2 mm, six rings wide), the footage (seed 11) on which
    # 18 % of valid rings were beyond 3 sigma with the highlight term alone
    truth = _footage(tmp_path, 14.0, 0.44, 11)
    z, z0 = _z(tmp_path, truth)
    # the item-1 rule: at most 5 % of valid rings beyond 3 stated sigma
    assert np.mean(np.abs(z) > 3) <= 0.05, np.sort(np.abs(z))[-5:]
    # omega0 within 3 of its stated sigma (measured -0.62 here; -4.48 without the chord term)
    assert abs(z0) < 3, z0
    # honest, not inflated into uselessness: the RMS z measured 1.00 here (0.62-1.09 over both
    # renderers at 10-20 px); below 0.4 the errors would be more than twice too large
    assert np.sqrt(np.mean(z**2)) > 0.4
    # the footage is a hard case: with none of the chord term, the grain average and the
    # measured sampling scatter the rule fails on it (measured 17.8 %); 10 % is well clear of
    # the 5 % rule and of that figure. (The grain average alone, with no chord term, passed it:
    # 0 % beyond, 2026-12-18; the sampling scatter alone, whose even and odd rows see different
    # chords, gave 5.6 %, 2026-12-23; the chord term is kept at its one-ring size, which makes
    # the errors conservative there.)
    z_old, _ = _z(
        tmp_path, truth, texture_chord_error=0.0, grain_average=False, sampling_scatter=False
    )
    assert np.mean(np.abs(z_old) > 3) > 0.10


@pytest.mark.slow
def test_large_grains_other_scale_held_out(tmp_path):
    # footage not used to set texture_chord_error: 18 px grains at 0.4 mm/px (d = 7.2 mm),
    # seed 23; measured 0 % beyond 3 sigma, RMS z 0.83, omega0 z -0.68 (without the chord term
    # 6 % beyond and omega0 z -3.72)
    truth = _footage(tmp_path, 18.0, 0.4, 23)
    z, z0 = _z(tmp_path, truth)
    assert np.mean(np.abs(z) > 3) <= 0.05, np.sort(np.abs(z))[-5:]  # the item-1 rule
    assert abs(z0) < 3, z0  # omega0 by the same rule
    assert np.sqrt(np.mean(z**2)) > 0.4  # not more than ~2.5x too large (as above)
