"""Figures of an ensemble dataset: exceedance-probability maps over the terrain."""

from pathlib import Path

import numpy as np
import xarray as xr

from .statistics import exceedance_probability


def plot_exceedance(ds, variable="max_depth", threshold=None, ax=None, *, cmap="YlOrRd"):
    """Draw ``P(variable > threshold)`` over the hillshade of the terrain.

    Parameters
    ----------
    ds : xarray.Dataset
        An ensemble dataset (with ``elevation``).
    variable : str, optional
        The map, ``"max_depth"`` or ``"max_pressure"`` say.
    threshold : float, optional
        In the variable's units. Default: the first of the dataset's
        ``<variable>_exceedance`` (see :func:`add_statistics`).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (default a new figure).
    cmap : str, optional
        Colour map; nodes of probability 0 are transparent.

    Returns
    -------
    fig, ax
    """
    from ..plot import plot_hazard_map

    stored = f"{variable}_exceedance"
    if threshold is None:
        if stored not in ds:
            raise ValueError(f"give a threshold: the dataset has no {stored} (add_statistics)")
        threshold = float(ds[f"{variable}_threshold"].values[0])
    probability = exceedance_probability(ds, variable, float(threshold))
    units = ds[variable].attrs.get("units", "")
    probability.attrs["long_name"] = "Exceedance probability"
    view = xr.Dataset(
        {"elevation": ds["elevation"], "probability": probability.drop_vars("threshold")}
    )
    fig, ax = plot_hazard_map(view, "probability", ax, threshold=0.0, cmap=cmap, vmin=0.0, vmax=1.0)
    members = int(probability.attrs["members_used"])
    level = f"{_plain(threshold)} {units}".strip()
    ax.set_title(f"P({variable} > {level}), {members} members")
    return fig, ax


def save_exceedance_maps(ds, folder):
    """Save a PNG of every exceedance map that :func:`add_statistics` stored.

    Files ``exceedance_max_depth_<h*>m.png`` and
    ``exceedance_max_pressure_<p*>Pa.png`` (``exceedance_max_depth_0.5m.png``,
    ``exceedance_max_pressure_100000Pa.png``) in ``folder`` (existing).

    Returns
    -------
    list of pathlib.Path
    """
    import matplotlib.pyplot as plt

    written = []
    for variable, units in (("max_depth", "m"), ("max_pressure", "Pa")):
        if f"{variable}_exceedance" not in ds:
            continue
        for threshold in ds[f"{variable}_threshold"].values:
            fig, _ = plot_exceedance(ds, variable, float(threshold))
            path = Path(folder) / f"exceedance_{variable}_{_plain(threshold)}{units}.png"
            fig.savefig(path, dpi=150, bbox_inches="tight")
            plt.close(fig)
            written.append(path)
    return written


def _plain(number):
    """A number for a file name: ``0.5``, ``1000000`` (no exponent)."""
    return np.format_float_positional(float(number), trim="-")
