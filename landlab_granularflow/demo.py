"""The bundled demonstration: a release on a synthetic slope.

The terrain is a 32 degree slope in a shallow valley that curves into a
flat runout zone; it ships as ``data/demo_slope.asc`` (ESRI ASCII, 2 m
cells) and :func:`demo_elevation` regenerates it exactly.
"""

import time
from importlib import resources

import numpy as np
from landlab.io import esri_ascii

from .component import ShallowGranularFlow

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


def demo_dem_text():
    """The demo DEM as ESRI ASCII text (pixel centres at the grid's nodes)."""
    n_rows, n_cols = DEMO_SHAPE
    x = np.arange(n_cols) * DEMO_SPACING
    y = np.arange(n_rows) * DEMO_SPACING
    z = demo_elevation(*np.meshgrid(x, y))[::-1]  # ESRI ASCII lists the top row first
    header = (
        f"NCOLS {n_cols}\nNROWS {n_rows}\nXLLCENTER 0.0\nYLLCENTER 0.0\n"
        f"CELLSIZE {DEMO_SPACING}\nNODATA_VALUE -9999\n"
    )
    rows = "\n".join(" ".join(f"{value:.4f}" for value in row) for row in z)
    return header + rows + "\n"


def load_demo_grid():
    """Read the bundled DEM into a RasterModelGrid with a release on the slope.

    The release is a 2 m thick (bed-normal) lens of 30 m diameter centred
    50 m down the slope; all edges are open.
    """
    with resources.files("landlab_granularflow").joinpath("data/demo_slope.asc").open() as dem:
        grid = esri_ascii.load(dem, name="topographic__elevation")
    depth = grid.add_zeros("granular_flow__depth", at="node", units="m")
    core = grid.core_nodes
    r2 = ((grid.x_of_node[core] - 50.0) ** 2 + (grid.y_of_node[core] - 60.0) ** 2) / 15.0**2
    depth[core] = np.where(r2 < 1.0, 2.0 * (1.0 - r2), 0.0)
    return grid


def run_demo(duration=60.0, output=print):
    """Run the demo release and report runout, peak speed and the volume balance.

    Parameters
    ----------
    duration : float, optional
        Simulated time, s.
    output : callable, optional
        Where the report lines go.

    Returns
    -------
    dict
        ``runout_length`` (m, horizontal, from the top of the release to the
        toe of the deposit, depth > 0.05 m), ``max_speed`` (m/s), the
        ``released``, ``final`` and ``outflow`` volumes (m^3) and
        ``volume_error`` (relative).
    """
    grid = load_demo_grid()
    flow = ShallowGranularFlow(
        grid, rheology="savage_hutter", basal_friction_angle=22.0, internal_friction_angle=32.0
    )
    depth = grid.at_node["granular_flow__depth"]
    release_top = grid.x_of_node[depth > 0.0].min()
    released = flow.total_volume
    start = time.perf_counter()
    while flow.elapsed_time < duration:
        flow.run_one_step(min(5.0, duration - flow.elapsed_time))
    wall = time.perf_counter() - start
    deposit = depth > 0.05
    toe = grid.x_of_node[deposit].max() if deposit.any() else release_top
    summary = {
        "runout_length": float(toe - release_top),
        "max_speed": float(grid.at_node["granular_flow__max_speed"].max()),
        "released": released,
        "final": flow.total_volume,
        "outflow": flow.volume_outflow,
    }
    summary["volume_error"] = abs(summary["final"] + summary["outflow"] - released) / released
    output(f"demo: {duration:g} s of a {released:.1f} m3 release on a {SLOPE_DEGREES:g} deg slope")
    output(f"  runout length (release top to deposit toe): {summary['runout_length']:.1f} m")
    output(f"  maximum speed: {summary['max_speed']:.2f} m/s")
    output(
        f"  volume: released {released:.3f} m3, on the grid {summary['final']:.3f} m3, "
        f"left through open edges {summary['outflow']:.3f} m3, "
        f"balance error {summary['volume_error']:.1e}"
    )
    output(f"  {flow.substeps} steps in {wall:.1f} s of wall time")
    return summary
