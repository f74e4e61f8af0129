"""The bundled demonstration: a release on a synthetic slope.

The terrain is a 32 degree slope in a shallow valley that curves into a
flat runout zone; it ships as ``data/demo_slope.asc`` (ESRI ASCII, 2 m
cells), the release as ``data/demo_release.asc`` (a 2 m thick lens of 30 m
diameter, bed-normal thickness) and the run as ``data/demo.toml``;
:func:`demo_dem_text` and :func:`demo_release_text` regenerate the data
exactly.
"""

from importlib import resources

import numpy as np

from . import runner

#: The demo's run configuration (DEM, release, model, output).
DEMO_CONFIG = resources.files("landlab_granularflow") / "data" / "demo.toml"

#: Shape (rows, columns) and spacing (m) of the demo DEM.
DEMO_SHAPE = (61, 176)
DEMO_SPACING = 2.0
SLOPE_DEGREES = 32.0
#: Radius of the circular bend from slope to flat, m.
BEND_RADIUS = 80.0
#: Horizontal position where the flat runout zone starts, m.
FLAT_START = 230.0


def slope_to_flat(x, slope, bend_radius, flat_start):
    """Profile of a plane slope that bends along a circular arc into flat ground.

    Parameters
    ----------
    x : array_like of float
        Horizontal coordinate, m; the ground falls towards +x.
    slope : float
        Inclination of the slope, degrees.
    bend_radius : float
        Radius of the arc, m (the arc is tangent to both planes).
    flat_start : float
        Horizontal position where the flat ground (elevation 0) starts, m.

    Returns
    -------
    ndarray of float
        Elevation, m.

    Examples
    --------
    >>> z = slope_to_flat([0.0, 10.0, 20.0], 45.0, 0.0, 10.0)
    >>> np.round(z, 9).tolist()
    [10.0, 0.0, 0.0]
    """
    x = np.asarray(x, dtype=float)
    theta = np.radians(slope)
    bend_start = flat_start - bend_radius * np.sin(theta)
    bend = bend_radius - np.sqrt(np.maximum(bend_radius**2 - (flat_start - x) ** 2, 0.0))
    top_of_bend = bend_radius * (1.0 - np.cos(theta))
    incline = top_of_bend + np.tan(theta) * (bend_start - x)
    return np.where(x < bend_start, incline, np.where(x < flat_start, bend, 0.0))


def demo_elevation(x, y):
    """Elevation (m) of the demo terrain at horizontal coordinates ``x, y`` (m).

    Examples
    --------
    >>> float(demo_elevation(300.0, 60.0))
    0.0
    >>> round(float(demo_elevation(0.0, 60.0)), 2)
    129.39
    """
    valley = 0.002 * (y - 60.0) ** 2  # a shallow valley that keeps the flow centred
    return slope_to_flat(x, SLOPE_DEGREES, BEND_RADIUS, FLAT_START) + valley


def _esri_ascii(values):
    """ESRI ASCII text of node values on the demo grid (pixel centres at nodes)."""
    n_rows, n_cols = DEMO_SHAPE
    header = (
        f"NCOLS {n_cols}\nNROWS {n_rows}\nXLLCENTER 0.0\nYLLCENTER 0.0\n"
        f"CELLSIZE {DEMO_SPACING}\nNODATA_VALUE -9999\n"
    )
    # ESRI ASCII lists the top row first.
    rows = "\n".join(" ".join(f"{value:.4f}" for value in row) for row in values[::-1])
    return header + rows + "\n"


def _demo_coordinates():
    n_rows, n_cols = DEMO_SHAPE
    return np.meshgrid(np.arange(n_cols) * DEMO_SPACING, np.arange(n_rows) * DEMO_SPACING)


def demo_dem_text():
    """The demo DEM as ESRI ASCII text."""
    return _esri_ascii(demo_elevation(*_demo_coordinates()))


def demo_release_text():
    """The demo release as ESRI ASCII text: bed-normal thickness, m.

    A lens ``2 (1 - r^2 / 15^2)`` m thick centred 50 m down the slope, on the
    valley axis; zero on the edges of the grid.
    """
    x, y = _demo_coordinates()
    r2 = ((x - 50.0) ** 2 + (y - 60.0) ** 2) / 15.0**2
    return _esri_ascii(np.where(r2 < 1.0, 2.0 * (1.0 - r2), 0.0))


def run_demo(duration=None, output_dir=None, output=print):
    """Run the demo configuration; print and return its summary.

    Parameters
    ----------
    duration : float, optional
        Simulated time, s (default that of ``data/demo.toml``).
    output_dir : str or os.PathLike, optional
        Folder for the NetCDF file and the PNG maps; None writes nothing.
    output : callable, optional
        Where the report lines go.

    Returns
    -------
    dict
        The summary of :func:`landlab_granularflow.runner.run`.
    """
    overrides = {} if duration is None else {"duration": duration}
    config = runner.load_config(DEMO_CONFIG, **overrides)
    output(f"demo: {config.duration:g} s of a release on a {SLOPE_DEGREES:g} deg slope")
    summary = runner.run(config, output_dir)
    for line in runner.format_summary(summary):
        output(f"  {line}")
    return summary
