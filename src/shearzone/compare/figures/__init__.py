"""The paper's figures from piv.nc / model.nc datasets, and speed-versus-accuracy charts.

- :mod:`._basic`: one-panel-per-profile and trend charts (``profiles.png`` and friends) and
  :func:`save_figure`.
- :mod:`.paper`: the paper's figure set, one figure per file in PNG and PDF
  (:func:`write_paper_figures`), drawn by :mod:`.profiles` (Figs. 1b, 2), :mod:`.trends`
  (Figs. 3, 4) and :mod:`.model` (Figs. 5, 6, model_field) on the runs of :mod:`._runs`.

Figures are built with matplotlib's object API, never pyplot, so no display, backend switch or
global figure state is involved.
"""

from ._basic import (
    plot_omega0,
    plot_profiles,
    plot_speed_accuracy,
    plot_zone_trends,
    plot_zone_vs,
    save_figure,
)

__all__ = [
    "plot_omega0",
    "plot_profiles",
    "plot_speed_accuracy",
    "plot_zone_trends",
    "plot_zone_vs",
    "save_figure",
]
