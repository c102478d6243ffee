"""Fitting model parameters to measured surface profiles: the names of the fit in one place.

- :mod:`.mu_rel`: :func:`fit_mu_rel` (the bottom friction ratio mu_rel of one profile, over a
  grid of model profiles; its plateau rule and the model grid's noise in its error),
  :func:`profile_chi2` and :class:`MuRelFit`.
- :mod:`.shape`: :func:`fit_shape`, the gamma shape of P(mu) shared by a set of experiments.
- :mod:`._interpolate`: :func:`interpolate_models`, the model profile between grid points
  (by displacement of the zone).
"""

from ._interpolate import interpolate_models
from .mu_rel import POOR_FIT_REDUCED_CHI2, MuRelFit, fit_mu_rel, profile_chi2
from .shape import ShapeFit, fit_shape

__all__ = [
    "POOR_FIT_REDUCED_CHI2",
    "MuRelFit",
    "ShapeFit",
    "fit_mu_rel",
    "fit_shape",
    "interpolate_models",
    "profile_chi2",
]
