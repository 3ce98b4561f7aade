"""Figures (the only part of baseplace that imports matplotlib).

Every function takes plain data (arrays, labels) and returns a :class:`matplotlib.figure.Figure`
drawn on the Agg canvas, without pyplot and without touching global state; :func:`save` writes it
as PNG and SVG, atomically.
"""

from ._common import save
from .arm import plot_arm_3d
from .front import plot_front
from .search import plot_convergence, plot_search_progress
from .surface import plot_cost_map
from .torques import plot_torque_profiles

__all__ = [
    "plot_arm_3d",
    "plot_convergence",
    "plot_front",
    "plot_cost_map",
    "plot_search_progress",
    "plot_torque_profiles",
    "save",
]
