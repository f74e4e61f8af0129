"""Releases given node by node: a mask of the released nodes, or a thickness raster."""

import os
import warnings

import numpy as np

from ..io.dem import Raster
from ..io.dem import read_raster
from ..io.georeference import georeference_of
from .placement import at_nodes
from .placement import place_release
from .placement import release_where


def release_from_mask(
    grid, mask, thickness, *, thickness_is="bed_normal", add=False, reference_slope=None
):
    """Release a thickness where a mask is true.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    mask : str or array_like
        Nodes to release: a boolean (or 0/1) array of shape ``(n_nodes,)``
        or ``grid.shape``, or the name of such an at-node field.
    thickness : float, str or array_like of float
        Thickness, m, as for :func:`place_release`; read only where ``mask``
        is true.
    thickness_is, add, reference_slope
        See :func:`place_release` (``thickness_is`` defaults to ``"bed_normal"``).

    Returns
    -------
    float
        Volume released under the mask, m^3.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((4, 4))
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> release_from_mask(grid, grid.y_of_node > 1.5, 3.0)  # 2 core nodes
    6.0
    """
    selected = at_nodes(grid, mask, "mask")
    if not np.all(np.isfinite(selected)):
        raise ValueError("mask must hold only true/false (or 0/1) values, found NaN or inf")
    return release_where(grid, selected != 0, thickness, thickness_is, add, reference_slope)


def release_from_raster(
    grid,
    raster,
    *,
    thickness_is="bed_normal",
    add=False,
    reference_slope=None,
    fmt=None,
    variable=None,
    band=1,
    nodata_value=None,
):
    """Release the thickness of a raster file, a ``Raster`` or an array.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m).
    raster : str, os.PathLike, Raster or array_like of float
        Thickness, m: a raster file in any DEM format of
        :func:`~landlab_granularflow.io.read_raster`, a ``Raster``, or an
        array in Landlab order (shape ``grid.shape`` with row 0 south, or
        ``(n_nodes,)``). A file or ``Raster`` must have the grid's shape,
        spacing and lower-left node. NoData and NaN cells release nothing.
    fmt, variable, band, nodata_value
        As for :func:`~landlab_granularflow.io.read_raster` (files only).
    thickness_is, add, reference_slope
        See :func:`place_release` (``thickness_is`` defaults to ``"bed_normal"``).

    Returns
    -------
    float
        Volume of the thickness map on the core nodes, m^3.

    Raises
    ------
    ValueError
        If the raster's geometry differs from the grid's.

    Warns
    -----
    UserWarning
        If the raster and the grid both have a CRS and the two strings differ.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=5.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> thickness = np.full(grid.shape, np.nan)
    >>> thickness[1, 1] = 2.0
    >>> release_from_raster(grid, thickness)
    50.0
    """
    if isinstance(raster, (str, os.PathLike)):
        where = f"thickness raster {str(raster)!r}"
        raster = read_raster(
            raster, fmt=fmt, variable=variable, band=band, nodata_value=nodata_value
        )
    else:
        where = "thickness raster"
    if isinstance(raster, Raster):
        grid_crs = georeference_of(grid).crs
        if raster.crs and grid_crs and raster.crs != grid_crs:
            warnings.warn(
                f"{where} has the CRS {raster.crs!r}, the grid {grid_crs!r}; "
                "the raster is used as it is, without reprojection",
                UserWarning,
                stacklevel=2,
            )
        values = raster.at_nodes_of(grid, what=where)
    else:
        values = at_nodes(grid, raster, "thickness raster")
    return place_release(
        grid,
        np.nan_to_num(values, nan=0.0),
        thickness_is=thickness_is,
        add=add,
        reference_slope=reference_slope,
    )
