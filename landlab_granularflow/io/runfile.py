"""A run given as a file or a Dataset: open it, check that it is one, tell where it lies.

Post-processing takes a run as the path of its NetCDF file or as the
:class:`xarray.Dataset` that :func:`~landlab_granularflow.io.read_run` and
:meth:`~landlab_granularflow.io.Recorder.to_dataset` give. :func:`open_run`
accepts both and says in one line what is wrong with anything else;
:func:`run_georeference` gives the grid's origin, spacing and CRS, and
:func:`check_same_grid` refuses two runs whose nodes differ.
"""

import os
from pathlib import Path

import numpy as np
import xarray as xr

from .files import read_run
from .georeference import Georeference
from .georeference import same_crs
from .georeference import short_crs
from .schema import HAZARD_VARIABLES

#: The maps of a run (y, x) that post-processing reads: the hazard maps and the deposit.
RUN_MAPS = (*HAZARD_VARIABLES, "final_depth")
#: Global attributes that place the grid.
GRID_ATTRIBUTES = ("grid_dx", "grid_dy", "grid_x_of_lower_left", "grid_y_of_lower_left")


def open_run(run, *, what=None):
    """The Dataset of a run, from a Dataset or the path of a run's NetCDF file.

    Parameters
    ----------
    run : xarray.Dataset, str or os.PathLike
        The run.
    what : str, optional
        Name of the run in error messages (default: the file name, or
        "the dataset").

    Returns
    -------
    xarray.Dataset
        ``run`` itself when it is a Dataset, else the file read into memory.

    Raises
    ------
    ValueError
        With one line: the file is missing or not NetCDF, or the dataset
        lacks the coordinates, the elevation, a map of :data:`RUN_MAPS` or
        an attribute of :data:`GRID_ATTRIBUTES` that every run has.

    Examples
    --------
    >>> open_run(xr.Dataset({"depth": ("x", [1.0])}))
    Traceback (most recent call last):
    ...
    ValueError: the dataset is not a ShallowGranularFlow run: it has no x, y, elevation, ...
    """
    if isinstance(run, xr.Dataset):
        ds, name = run, what or "the dataset"
    elif isinstance(run, (str, os.PathLike)):
        path = Path(run)
        name = what or repr(str(path))
        if not path.is_file():
            raise ValueError(f"run file not found: {str(path)!r}")
        try:
            ds = read_run(path)
        except (OSError, ValueError) as error:
            reason = str(error).splitlines()[0] if str(error) else type(error).__name__
            raise ValueError(f"{name} is not the NetCDF file of a run ({reason})") from error
    else:
        raise ValueError(
            "a run must be an xarray.Dataset or the path of its NetCDF file "
            f"(got {type(run).__name__})"
        )
    missing = [n for n in ("x", "y") if n not in ds.coords]
    missing += [n for n in ("elevation", *RUN_MAPS) if n not in ds.data_vars]
    missing += [n for n in GRID_ATTRIBUTES if n not in ds.attrs]
    if missing:
        raise ValueError(f"{name} is not a ShallowGranularFlow run: it has no {', '.join(missing)}")
    return ds


def run_crs(ds):
    """The CRS string of a run (``"EPSG:<code>"`` or WKT), None if it has none.

    Examples
    --------
    >>> run_crs(xr.Dataset({"crs": ((), 0, {"landlab_crs": "EPSG:2056"})}))
    'EPSG:2056'
    """
    return ds["crs"].attrs.get("landlab_crs") if "crs" in ds else None


def run_georeference(ds):
    """The :class:`~landlab_granularflow.io.Georeference` of a run's grid.

    Parameters
    ----------
    ds : xarray.Dataset
        A run (see :func:`open_run`).

    Returns
    -------
    Georeference
        CRS, lower-left node (m), spacing (m) and shape ``(n_rows, n_cols)``.
    """
    return Georeference(
        crs=run_crs(ds),
        xy_of_lower_left=(float(ds.attrs["grid_x_of_lower_left"]),
                          float(ds.attrs["grid_y_of_lower_left"])),
        xy_spacing=(float(ds.attrs["grid_dx"]), float(ds.attrs["grid_dy"])),
        shape=(ds.sizes["y"], ds.sizes["x"]),
    )  # fmt: skip


def describe_grid(ds):
    """The grid of a run in words, for error messages.

    Examples
    --------
    >>> ds = xr.Dataset(coords={"x": [10.0, 12.0, 14.0], "y": [0.0, 2.0]})
    >>> describe_grid(ds)
    '2 x 3 nodes from (10, 0) m, spacing (2, 2) m'
    """
    x, y = ds["x"].values, ds["y"].values
    spacing = tuple(float(c[1] - c[0]) if c.size > 1 else float("nan") for c in (x, y))
    return (
        f"{y.size} x {x.size} nodes from ({x[0]:.12g}, {y[0]:.12g}) m, "
        f"spacing ({spacing[0]:g}, {spacing[1]:g}) m"
    )


def check_same_grid(first, second, names=("a", "b")):
    """Raise a one-line ValueError unless two runs share their nodes and CRS.

    The nodes must be the same exactly (their x and y coordinates); the CRS
    must be the same where both runs have one (see
    :func:`~landlab_granularflow.io.georeference.same_crs`).

    Parameters
    ----------
    first, second : xarray.Dataset
        The runs (see :func:`open_run`).
    names : tuple of str, optional
        Names of the runs in the message.

    Examples
    --------
    >>> a = xr.Dataset(coords={"x": [0.0, 1.0], "y": [0.0, 1.0]})
    >>> b = xr.Dataset(coords={"x": [0.0, 2.0], "y": [0.0, 2.0]})
    >>> check_same_grid(a, a)
    >>> check_same_grid(a, b)
    Traceback (most recent call last):
    ...
    ValueError: a and b are on different grids: a has 2 x 2 nodes ... b has ... spacing (2, 2) m
    """
    same = all(np.array_equal(first[axis].values, second[axis].values) for axis in ("x", "y"))
    if not same:
        raise ValueError(
            f"{names[0]} and {names[1]} are on different grids: {names[0]} has "
            f"{describe_grid(first)}; {names[1]} has {describe_grid(second)}"
        )
    check_crs(run_crs(first), run_crs(second), names)


def check_crs(found, expected, names):
    """Raise a one-line ValueError if two known CRSs differ; None matches anything.

    Parameters
    ----------
    found, expected : str or None
        The CRS strings.
    names : tuple of str
        What has each CRS, for the message.

    Examples
    --------
    >>> check_crs("EPSG:2056", None, ("the path", "the run"))
    >>> check_crs("EPSG:2056", "EPSG:21781", ("the path", "the run"))
    Traceback (most recent call last):
    ...
    ValueError: CRS mismatch: the path is in EPSG:2056, the run in EPSG:21781; reproject one of them
    """
    if found is None or expected is None or same_crs(found, expected):
        return
    raise ValueError(
        f"CRS mismatch: {names[0]} is in {short_crs(found)}, {names[1]} in {short_crs(expected)}; "
        "reproject one of them"
    )
