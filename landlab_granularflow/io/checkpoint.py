"""Checkpoints of a :class:`~landlab_granularflow.ShallowGranularFlow`: a run's exact state on disk.

:func:`write_checkpoint` puts a component's
:meth:`~landlab_granularflow.ShallowGranularFlow.snapshot` (the solver's
state, not the rounded fields, with the hazard maps, the clock and the
counters) into a NetCDF file; :func:`read_checkpoint` checks that a file is
a checkpoint of the component's grid and DEM and brings the component back
to it, after which the run goes on exactly as if it had never stopped.

With entrainment, the bed changes during the run: the checkpoint then also
holds the bed of its time (``topographic__elevation``, ``soil__depth`` and
``granular_flow__eroded_depth``, as variables ``bed_<field>``) and the
entrained volume (an attribute), and its ``topographic__elevation`` is the
DEM before any erosion (:attr:`ShallowGranularFlow.initial_elevation`), the
one a component made to continue the run is made on.
"""

import os
from pathlib import Path

import numpy as np
import xarray as xr

from ..fields import PEAK_FIELDS
from ..solver.peaks import TOTALS

#: The ``checkpoint_of`` attribute that marks a checkpoint file.
CHECKPOINT_OF = "ShallowGranularFlow"
#: The solver arrays of a snapshot, one variable each.
STATE = ("thickness", "qx", "qy", "u", "v", "kx", "ky")
#: The clock of a snapshot, one attribute each.
CLOCK = ("elapsed_time", "volume_outflow", "last_substep", "substeps", "film_thickness",
         "came_to_rest", *TOTALS)  # fmt: skip
#: Clock entries that may be None, stored as -1 (an attribute cannot be None).
OPTIONAL_CLOCK = ("film_thickness", "came_to_rest")
#: Prefix of the variables that hold the eroded bed of a run with entrainment.
BED_PREFIX = "bed_"
#: The attribute of the entrained volume (m3) of a run with entrainment.
ENTRAINED = "entrained_volume"


def write_checkpoint(flow, path):
    """Write everything a restart of ``flow`` needs to a NetCDF file.

    The file is written under a temporary name and renamed, so an
    interrupted write never leaves a broken checkpoint behind.

    Parameters
    ----------
    flow : ShallowGranularFlow
        The component.
    path : str or os.PathLike
        The checkpoint file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from landlab import RasterModelGrid
    >>> from landlab_granularflow import ShallowGranularFlow
    >>> grid = RasterModelGrid((5, 8), xy_spacing=1.0)
    >>> _ = grid.add_field("topographic__elevation", -0.6 * grid.x_of_node, at="node")
    >>> h = grid.add_zeros("granular_flow__depth", at="node")
    >>> h[grid.core_nodes[:4]] = 0.5
    >>> flow = ShallowGranularFlow(grid)
    >>> flow.run_one_step(0.5)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     path = pathlib.Path(folder) / "checkpoint.nc"
    ...     write_checkpoint(flow, path)
    ...     again = ShallowGranularFlow(grid)
    ...     read_checkpoint(again, path)
    >>> again.elapsed_time, again.substeps == flow.substeps
    (0.5, True)
    """
    snapshot = flow.snapshot()
    grid = flow.grid
    clock = dict(snapshot["clock"])
    for name in OPTIONAL_CLOCK:
        if clock[name] is None:
            clock[name] = -1.0
    arrays = {**snapshot["state"], **snapshot["maps"]}
    bed = snapshot["bed"]
    if bed is not None:
        arrays.update({BED_PREFIX + name: values for name, values in bed["fields"].items()})
        clock[ENTRAINED] = bed["volume"]
    arrays["topographic__elevation"] = _dem(flow)
    dataset = xr.Dataset(
        {name: ("node", values) for name, values in arrays.items()},
        attrs={"checkpoint_of": CHECKPOINT_OF, "shape": list(grid.shape), **clock},
    )
    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    dataset.to_netcdf(partial)
    os.replace(partial, path)


def read_checkpoint(flow, path):
    """Bring ``flow`` back to a checkpoint of :func:`write_checkpoint`.

    The component must have been made with the same parameters on a grid
    of the same shape and DEM (with entrainment, the DEM before erosion);
    its fields are overwritten with the checkpoint's state and maps, and
    with entrainment its bed with the checkpoint's.

    Parameters
    ----------
    flow : ShallowGranularFlow
        The component.
    path : str or os.PathLike
        The checkpoint file.

    Raises
    ------
    ValueError
        If the file is not a checkpoint of this component's grid and DEM,
        or it is of a run with entrainment and the component has none (or
        the other way round).
    """
    with xr.open_dataset(path) as opened:
        checkpoint = opened.load()
    grid = flow.grid
    if checkpoint.attrs.get("checkpoint_of") != CHECKPOINT_OF:
        raise ValueError(f"{str(path)!r} is not a ShallowGranularFlow checkpoint")
    if tuple(np.atleast_1d(checkpoint.attrs["shape"])) != grid.shape:
        raise ValueError(
            f"checkpoint {str(path)!r} is of a {tuple(checkpoint.attrs['shape'])} grid, "
            f"this one is {grid.shape}"
        )
    with_bed = ENTRAINED in checkpoint.attrs
    if with_bed != (flow.entrainment is not None):
        raise ValueError(
            f"checkpoint {str(path)!r} is of a run {'with' if with_bed else 'without'} "
            f"entrainment, the component is {'without' if with_bed else 'with'} it"
        )
    if not np.array_equal(checkpoint["topographic__elevation"].values, _dem(flow), equal_nan=True):
        raise ValueError(f"checkpoint {str(path)!r} was written on another DEM")
    bed = None
    if with_bed:
        names = [name[len(BED_PREFIX) :] for name in checkpoint.data_vars
                 if name.startswith(BED_PREFIX)]  # fmt: skip
        fields = {name: checkpoint[BED_PREFIX + name].values for name in names}
        bed = {"fields": fields, "volume": float(checkpoint.attrs[ENTRAINED])}
    # A checkpoint written before the totals were kept has none: 0 J is a
    # peak the run's next step replaces.
    clock = {name: checkpoint.attrs.get(name, 0.0 if name in TOTALS else -1.0) for name in CLOCK}
    for name in OPTIONAL_CLOCK:
        if clock[name] < 0.0:
            clock[name] = None
    flow.restore(
        {
            "state": {name: checkpoint[name].values for name in STATE},
            "maps": {name: checkpoint[name].values for name in PEAK_FIELDS},
            "clock": clock,
            "bed": bed,
        }
    )


def _dem(flow):
    """The DEM of ``flow``'s run: its elevation before any erosion (a copy)."""
    dem = flow.initial_elevation
    return flow.grid.at_node["topographic__elevation"].copy() if dem is None else dem
