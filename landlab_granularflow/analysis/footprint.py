"""Two footprints compared, and the maps of two runs subtracted.

A **footprint** is the set of nodes a run affected, those where a map
(``max_depth`` by default) is strictly above a threshold, or the nodes whose
centre lies inside the polygons of an observed event.
:func:`compare_footprints` counts, on the grid of the run(s), the area both
footprints cover (true positive), the area only the assessed one covers
(false positive) and the area only the reference covers (false negative);
each node stands for its cell of ``dx * dy``. :func:`difference` subtracts
the maps of two runs on the same grid.
"""

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr
from landlab import RasterModelGrid

from ..io.runfile import RUN_MAPS
from ..io.runfile import check_same_grid
from ..io.runfile import open_run
from ..io.runfile import run_georeference
from ..io.vector import VECTOR_SUFFIXES
from ..io.vector import in_crs
from ..io.vector import read_vector_file
from ..release import nodes_in_polygon
from .profile import farthest_node
from .profile import path_coordinates

#: Values of :attr:`FootprintComparison.categories` and what they mean.
CATEGORIES = {0: "neither", 1: "true_positive", 2: "false_positive", 3: "false_negative"}


@dataclass(frozen=True, eq=False)
class FootprintComparison:
    """Areas of agreement of two footprints, and their runouts along a path.

    Attributes
    ----------
    true_positive_area : float
        Area in both footprints, m2.
    false_positive_area : float
        Area in the assessed footprint (``b``) only, m2.
    false_negative_area : float
        Area in the reference footprint (``a``) only, m2.
    intersection_over_union : float
        ``TP / (TP + FP + FN)``, from 0 to 1; NaN if both footprints are empty.
    runout_a, runout_b : float
        ``s`` of the farthest node of each footprint along the path, m; NaN
        without a path or for a footprint off the path's domain.
    runout_difference : float
        ``runout_b - runout_a``, m: positive where ``b`` runs out farther.
    categories : xarray.DataArray
        ``(y, x)`` map of :data:`CATEGORIES` (int8).
    """

    true_positive_area: float
    false_positive_area: float
    false_negative_area: float
    intersection_over_union: float
    runout_a: float
    runout_b: float
    runout_difference: float
    categories: xr.DataArray


def compare_footprints(a, b, *, variable="max_depth", threshold=0.1, path=None, width=None):
    """Compare the footprint of a run with that of another run or of an observed event.

    Parameters
    ----------
    a : xarray.Dataset, str, os.PathLike, mapping or sequence of (x, y)
        The reference: a run (a Dataset or the path of its NetCDF file) or
        the polygons of an observed event (vertices, GeoJSON, or a
        ``.geojson``/``.json``/``.shp`` file; see
        :func:`~landlab_granularflow.release.nodes_in_polygon`).
    b : same as ``a``
        The footprint assessed against ``a``. At least one of ``a`` and
        ``b`` must be a run; two runs must be on the same grid.
    variable : str, optional
        The map that makes a run's footprint.
    threshold : float, optional
        A run's footprint is where ``variable`` is strictly above this, in
        the map's units (m for depths).
    path : optional
        A path (anything :func:`~.geometry.read_path` reads) for the runouts.
    width : float or None, optional
        Full width of the path's domain, m (see :func:`~.profile.path_profile`).

    Returns
    -------
    FootprintComparison

    Raises
    ------
    ValueError
        If neither is a run, the runs' grids or the CRSs differ, or a
        polygon or the path is off the grid.

    Examples
    --------
    >>> from landlab_granularflow.io.runfile import RUN_MAPS
    >>> x, y = np.arange(6.0), np.arange(4.0)
    >>> ds = xr.Dataset({name: (("y", "x"), np.zeros((4, 6))) for name in ("elevation", *RUN_MAPS)},
    ...                 coords={"x": x, "y": y}, attrs={"grid_dx": 1.0, "grid_dy": 1.0,
    ...                 "grid_x_of_lower_left": 0.0, "grid_y_of_lower_left": 0.0})
    >>> ds["max_depth"][1:3, 1:4] = 0.5        # 6 nodes
    >>> observed = [(0.5, 0.5), (2.5, 0.5), (2.5, 3.5), (0.5, 3.5)]  # 6 nodes, x = 1, 2
    >>> result = compare_footprints(observed, ds)
    >>> result.true_positive_area, result.false_positive_area, result.false_negative_area
    (4.0, 2.0, 2.0)
    >>> round(result.intersection_over_union, 12)
    0.5
    """
    runs = {name: open_run(item) for name, item in (("a", a), ("b", b)) if not _is_polygon(item)}
    if not runs:
        raise ValueError("compare_footprints needs at least one run (a and b are both polygons)")
    if len(runs) == 2:
        check_same_grid(runs["a"], runs["b"], ("run a", "run b"))
    grid_run = runs.get("a", runs.get("b"))
    masks = {
        name: _run_footprint(runs[name], variable, threshold) if name in runs
        else _polygon_footprint(item, grid_run, name)
        for name, item in (("a", a), ("b", b))
    }  # fmt: skip
    reference, assessed = masks["a"], masks["b"]
    cell = float(grid_run.attrs["grid_dx"]) * float(grid_run.attrs["grid_dy"])
    # In the order of CATEGORIES: true positive, false positive, false negative.
    parts = (reference & assessed, assessed & ~reference, reference & ~assessed)
    counts = [int(np.count_nonzero(part)) for part in parts]
    union = sum(counts)
    categories = np.zeros(reference.shape, dtype=np.int8)
    for value, part in enumerate(parts, start=1):
        categories[part] = value
    runouts = [float("nan"), float("nan")]
    if path is not None:
        coordinates = path_coordinates(grid_run, path)
        for i, mask in enumerate((reference, assessed)):
            node = farthest_node(coordinates, mask, width)
            if node is not None:
                runouts[i] = float(coordinates["s"].values[node])
    return FootprintComparison(
        true_positive_area=counts[0] * cell,
        false_positive_area=counts[1] * cell,
        false_negative_area=counts[2] * cell,
        intersection_over_union=counts[0] / union if union else float("nan"),
        runout_a=runouts[0],
        runout_b=runouts[1],
        runout_difference=runouts[1] - runouts[0],
        categories=xr.DataArray(
            categories, dims=("y", "x"), coords={"x": grid_run["x"], "y": grid_run["y"]},
            attrs={"long_name": "Agreement of the footprints", "units": "1",
                   "flag_values": np.array(list(CATEGORIES), dtype=np.int8),
                   "flag_meanings": " ".join(CATEGORIES.values())},
        ),
    )  # fmt: skip


def difference(a, b):
    """The maps of run ``b`` minus those of run ``a``, on their common grid.

    Parameters
    ----------
    a, b : xarray.Dataset, str or os.PathLike
        Two runs on the same grid (same nodes; the same CRS where both
        have one).

    Returns
    -------
    xarray.Dataset
        ``b - a`` of each map of
        :data:`~landlab_granularflow.io.runfile.RUN_MAPS`, in the maps'
        units (``arrival_time`` is NaN where either run never arrived), with
        the elevation, grid attributes and CRS of ``a``: a dataset that
        :func:`~landlab_granularflow.io.export.export_maps` writes as
        rasters too.

    Raises
    ------
    ValueError
        If the grids or the CRSs differ, or either is not a run.

    Examples
    --------
    >>> from landlab_granularflow.io.runfile import RUN_MAPS
    >>> ds = xr.Dataset({name: (("y", "x"), np.ones((2, 3))) for name in ("elevation", *RUN_MAPS)},
    ...                 coords={"x": [0.0, 1.0, 2.0], "y": [0.0, 1.0]},
    ...                 attrs={"grid_dx": 1.0, "grid_dy": 1.0, "grid_x_of_lower_left": 0.0,
    ...                        "grid_y_of_lower_left": 0.0})
    >>> deeper = ds.copy(deep=True)
    >>> deeper["max_depth"] += 0.25
    >>> difference(ds, deeper)["max_depth"].values.tolist()
    [[0.25, 0.25, 0.25], [0.25, 0.25, 0.25]]
    >>> difference(ds, deeper.isel(x=slice(0, 2)))
    Traceback (most recent call last):
    ...
    ValueError: run a and run b are on different grids: run a has 2 x 3 nodes ...
    """
    first, second = open_run(a), open_run(b)
    check_same_grid(first, second, ("run a", "run b"))
    variables = {}
    for name in RUN_MAPS:
        attrs = dict(first[name].attrs)
        long_name = attrs.get("long_name", name)
        attrs["long_name"] = f"Difference (b - a) in {long_name[:1].lower()}{long_name[1:]}"
        variables[name] = (("y", "x"), second[name].values - first[name].values, attrs)
    variables["elevation"] = first["elevation"]
    if "crs" in first:
        variables["crs"] = first["crs"]
    grid_attrs = {k: v for k, v in first.attrs.items() if k.startswith("grid_")}
    attrs = {**grid_attrs, "title": "Difference of two ShallowGranularFlow runs"}
    return xr.Dataset(variables, coords={"x": first["x"], "y": first["y"]}, attrs=attrs)


def _is_polygon(item):
    """True for polygons (vertices, GeoJSON, a vector file), False for a run."""
    if isinstance(item, xr.Dataset):
        return False
    if isinstance(item, (str, os.PathLike)):
        return Path(item).suffix.lower() in VECTOR_SUFFIXES
    return isinstance(item, Mapping) or hasattr(item, "__geo_interface__") or np.ndim(item) == 2


def _run_footprint(ds, variable, threshold):
    if variable not in ds.data_vars or ds[variable].dims != ("y", "x"):
        raise ValueError(f"the run has no map {variable!r}; maps: {list(RUN_MAPS)}")
    return np.nan_to_num(ds[variable].values, nan=-np.inf) > float(threshold)


def _polygon_footprint(polygon, ds, name):
    """Nodes of the run's grid inside the polygon(s), reprojected to the run's CRS if need be."""
    if isinstance(polygon, (str, os.PathLike)):
        polygon = read_vector_file(polygon)
    reference = run_georeference(ds)
    polygon = in_crs(polygon, reference.crs, extent=reference.extent, where=f"polygon {name}",
                     of="the run")  # fmt: skip
    grid = RasterModelGrid(reference.shape, xy_spacing=reference.xy_spacing,
                           xy_of_lower_left=reference.xy_of_lower_left)  # fmt: skip
    inside = nodes_in_polygon(grid, polygon).reshape(reference.shape)
    if not inside.any():
        raise ValueError(
            f"polygon {name} contains no node of the grid ({reference.shape[0]} x "
            f"{reference.shape[1]} nodes from {reference.xy_of_lower_left} m); "
            "is it in the run's coordinate reference system?"
        )
    return inside
