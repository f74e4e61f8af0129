"""A one-page report of a run: hazard maps over a hillshade, summary numbers, a path profile.

:func:`report_figure` draws the page and :func:`write_report` saves it (PNG
or PDF, from the suffix); :func:`summary_lines` gives the numbers of the
page as text, which ``granularflow report`` also prints.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import MaxNLocator

from ..io.netcdf import run_parameters
from ..io.runfile import open_run
from ..plot import plot_hazard_map
from .geometry import read_path
from .profile import RUNOUT_THRESHOLDS
from .profile import NoRunoutError
from .profile import path_profile
from .profile import runout

#: The maps of the page: their titles and colour maps.
REPORT_MAPS = {
    "max_depth": ("Peak depth", "viridis"),
    "max_speed": ("Peak speed", "plasma"),
    "max_pressure": ("Peak pressure", "inferno"),
    "arrival_time": ("Arrival time", "cividis"),
    "final_depth": ("Deposit", "viridis"),
}
#: File suffixes :func:`write_report` writes.
REPORT_SUFFIXES = (".png", ".pdf")


def summary_lines(run, runout_point=None):
    """The summary numbers of a run, as lines of text with their units.

    Parameters
    ----------
    run : xarray.Dataset, str or os.PathLike
        The run, or the path of its NetCDF file.
    runout_point : Runout or None, optional
        A runout along a path (from :func:`~.profile.runout`) to report too.

    Returns
    -------
    list of str

    Examples
    --------
    >>> from landlab_granularflow.io.runfile import RUN_MAPS
    >>> import xarray as xr
    >>> ds = xr.Dataset({name: (("y", "x"), np.zeros((2, 2))) for name in ("elevation", *RUN_MAPS)},
    ...                 coords={"x": [0.0, 5.0], "y": [0.0, 5.0]},
    ...                 attrs={"grid_dx": 5.0, "grid_dy": 5.0, "grid_x_of_lower_left": 0.0,
    ...                        "grid_y_of_lower_left": 0.0, "released_volume": 100.0,
    ...                        "final_volume": 90.0, "outflow_volume": 10.0,
    ...                        "elapsed_time": 30.0, "parameter_rheology": "hydraulic"})
    >>> ds["max_depth"][0, :] = 2.0
    >>> for line in summary_lines(ds):
    ...     print(line)
    rheology hydraulic, basal friction ?
    30 s simulated
    released 100 m3, on the grid 90 m3, out of the grid 10 m3
    area reached 50 m2 (max_depth > 0.01 m)
    peak depth 2 m, peak speed 0 m/s, peak pressure 0 kPa
    """
    ds = open_run(run)
    parameters = run_parameters(ds)
    attrs = ds.attrs
    arrival = float(parameters.get("arrival_depth", 0.01))
    cell = float(attrs["grid_dx"]) * float(attrs["grid_dy"])
    reached = np.count_nonzero(ds["max_depth"].values > arrival) * cell
    friction = parameters.get("basal_friction", "?")
    # Files written before parameter names stopped repeating a word name it
    # basal_basal_friction_angle.
    angle = parameters.get("basal_friction_angle", parameters.get("basal_basal_friction_angle"))
    lines = [
        f"rheology {parameters.get('rheology', '?')}, basal friction {friction}"
        + ("" if angle is None else f" ({angle:g} deg)"),
        f"{float(attrs.get('elapsed_time', np.nan)):g} s simulated",
        f"released {float(attrs.get('released_volume', np.nan)):.6g} m3, on the grid "
        f"{float(attrs.get('final_volume', np.nan)):.6g} m3, out of the grid "
        f"{float(attrs.get('outflow_volume', np.nan)):.6g} m3",
        f"area reached {reached:.6g} m2 (max_depth > {arrival:g} m)",
        f"peak depth {float(ds['max_depth'].max()):.4g} m, peak speed "
        f"{float(ds['max_speed'].max()):.4g} m/s, peak pressure "
        f"{float(ds['max_pressure'].max()) / 1000.0:.4g} kPa",
    ]
    if runout_point is not None:
        r = runout_point
        lines += [
            f"runout ({r.variable} > {r.threshold:g} {r.units}): s = {r.s:.1f} m "
            f"at ({r.x:.1f}, {r.y:.1f}) m",
            f"drop height {r.drop_height:.1f} m over {r.travel_distance:.1f} m, "
            f"runout angle {r.runout_angle:.1f} deg",
        ]
    return lines


def report_figure(run, path=None, *, variable="max_pressure", threshold=None, width=None):
    """The one-page report of a run, as a figure.

    Five maps over the hillshade of the terrain (peak depth, speed and
    pressure, arrival time, final deposit) and the summary numbers; given a
    path, the path and the runout point on the maps and, below them, the
    profile along the path of the bed and of the peak ``variable``, with
    the runout point and the line of the runout angle.

    Parameters
    ----------
    run : xarray.Dataset, str or os.PathLike
        The run, or the path of its NetCDF file.
    path : optional
        A path (anything :func:`~.geometry.read_path` reads), or None.
    variable, threshold, width :
        As for :func:`~.profile.runout` (``threshold`` None: the default of
        the variable).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    See :func:`write_report`.
    """
    ds = open_run(run)
    # A4: landscape for the maps alone, portrait with the profile below them.
    if path is None:
        rows = [
            ["max_depth", "max_speed", "max_pressure"],
            ["arrival_time", "final_depth", "summary"],
        ]
        size, ratios = (11.69, 8.27), None
    else:
        rows = [["max_depth", "max_speed"], ["max_pressure", "arrival_time"],
                ["final_depth", "summary"], ["profile", "profile"]]  # fmt: skip
        size, ratios = (8.27, 11.69), [1.0, 1.0, 1.0, 1.3]
    fig, axes = plt.subplot_mosaic(rows, figsize=size, layout="constrained", height_ratios=ratios)
    point = None
    if path is not None:
        line = read_path(path)
        if threshold is None:
            threshold = RUNOUT_THRESHOLDS.get(variable)
        profile = path_profile(ds, line, width=width)
        try:
            point = runout(ds, line, variable=variable, threshold=threshold, width=width)
        except NoRunoutError as error:
            axes["profile"].set_title(str(error), fontsize="small")
        _draw_profile(axes["profile"], profile, variable, threshold, point)
    for name, (title, cmap) in REPORT_MAPS.items():
        ax = axes[name]
        plot_hazard_map(ds, name, ax=ax, cmap=cmap)
        # The title names the map; the colour bar keeps only its units.
        ax.images[-1].colorbar.set_label(ds[name].attrs.get("units", ""))
        ax.set_title(f"{title} ({name})", fontsize="medium")
        ax.ticklabel_format(useOffset=False, style="plain")
        ax.xaxis.set_major_locator(MaxNLocator(3))
        ax.yaxis.set_major_locator(MaxNLocator(3))
        ax.tick_params(labelsize="x-small")
        if path is not None:
            ax.plot(*line.vertices.T, color="white", linewidth=1.5)
            ax.plot(*line.vertices.T, color="black", linewidth=0.6, linestyle="--")
            if point is not None:
                ax.plot(point.x, point.y, marker="*", color="red", markersize=11)
    summary = axes["summary"]
    summary.axis("off")
    summary.text(0.0, 1.0, "\n".join(summary_lines(ds, point)), va="top", ha="left",
                 fontsize="small", wrap=True, transform=summary.transAxes)  # fmt: skip
    fig.suptitle(ds.attrs.get("title", "ShallowGranularFlow run"))
    return fig


def write_report(run, output, path=None, *, variable="max_pressure", threshold=None, width=None):
    """Draw :func:`report_figure` and save it as a PNG or PDF file.

    Parameters
    ----------
    run : xarray.Dataset, str or os.PathLike
        The run, or the path of its NetCDF file.
    output : str or os.PathLike
        The file, ``.png`` or ``.pdf``; its folder is created if missing.
    path, variable, threshold, width :
        As for :func:`report_figure`.

    Returns
    -------
    pathlib.Path
        ``output``.

    Examples
    --------
    >>> import os, tempfile
    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow import Recorder, ShallowGranularFlow
    >>> grid = RasterModelGrid((4, 6), xy_spacing=5.0)
    >>> _ = grid.add_field("topographic__elevation", -0.5 * grid.x_of_node, at="node")
    >>> _ = grid.add_ones("granular_flow__depth", at="node")
    >>> ds = Recorder(ShallowGranularFlow(grid)).to_dataset()
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     written = write_report(ds, os.path.join(folder, "run.pdf"))
    ...     written.name, written.read_bytes()[:5]
    ('run.pdf', b'%PDF-')
    """
    output = Path(output)
    if output.suffix.lower() not in REPORT_SUFFIXES:
        raise ValueError(f"the report must be a .png or .pdf file (got {str(output)!r})")
    fig = report_figure(run, path, variable=variable, threshold=threshold, width=width)
    output.parent.mkdir(parents=True, exist_ok=True)
    try:
        fig.savefig(output, dpi=150)
    finally:
        plt.close(fig)
    return output


def _draw_profile(ax, profile, variable, threshold, point):
    """Bed along the path (left axis), peak ``variable`` (right axis) and the runout."""
    s = profile["s"].values
    ax.fill_between(s, profile["elevation"].values, np.nanmin(profile["elevation"].values),
                    color="0.85", label="bed on the path")  # fmt: skip
    ax.plot(s, profile["elevation"].values, color="0.3")
    ax.set_xlabel("distance along the path s (m)")
    ax.set_ylabel("elevation (m)")
    if point is not None:
        ax.plot([point.top_s, point.s], [point.top_elevation, point.elevation], color="red",
                linestyle=":", label=f"runout angle {point.runout_angle:.1f} deg")  # fmt: skip
        ax.plot(point.s, point.elevation, marker="*", color="red", markersize=12, linestyle="")
    ax.legend(loc="upper right", fontsize="small")
    peaks = ax.twinx()
    units = profile[variable].attrs.get("units", "1")
    peaks.plot(s, profile[variable].values, color="tab:blue")
    peaks.set_ylabel(f"{variable}, largest across the path ({units})", color="tab:blue")
    if threshold is not None:
        peaks.axhline(threshold, color="tab:blue", linestyle="--", linewidth=0.8)
