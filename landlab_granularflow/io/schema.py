"""The layout of a run's dataset: variable names, attributes, coordinates, parameters, CRS.

Everything here builds the pieces of the :class:`xarray.Dataset` that
:meth:`~landlab_granularflow.io.recorder.Recorder.to_dataset` gathers, or
reads them back (:func:`run_parameters`); nothing steps a component or
touches a file.

Layout of a dataset
-------------------
Dimensions ``time`` (unlimited on disk), ``y`` and ``x``; ``x`` and ``y``
are the node coordinates of the grid (ascending, m), ``time`` the simulated
time (s) of each frame.

=====================  =============  =======================================
variable               dimensions     content
=====================  =============  =======================================
``depth`` ...          (time, y, x)   recorded fields, named without their
                                      ``granular_flow__`` prefix
``volume``             (time,)        volume of material on the grid, m3
``outflow_volume``     (time,)        volume that has left the grid, m3
``entrained_volume``   (time,)        with entrainment: volume of flow the
                                      bed has added, m3
``kinetic_energy``     (time,)        kinetic energy of the material, J
``momentum``           (time,)        its momentum ``rho sum H |U| dA``,
                                      kg m s-1 (magnitudes summed)
``elevation``          (y, x)         ``topographic__elevation`` at the
                                      start of the recording, m
``node_status``        (y, x)         Landlab's node status (CF flags)
``max_depth`` ...      (y, x)         the hazard maps of the component
                                      (``max_depth``, ``max_speed``,
                                      ``max_pressure``,
                                      ``max_momentum_flux``,
                                      ``arrival_time``); ``arrival_time`` is
                                      NaN (the ``_FillValue``) where the
                                      flow never arrived
``final_depth``        (y, x)         depth when the dataset was made, m
``final_erosion``      (y, x)         with entrainment: the eroded depth
                                      then, m, vertical
``parameter_<name>``   (y, x)         run parameters that are maps
``crs``                ()             grid mapping, where a CRS is known
=====================  =============  =======================================

The volume series hold, at each frame, the component's
:attr:`~ShallowGranularFlow.total_volume`,
:attr:`~ShallowGranularFlow.volume_outflow` and
:attr:`~ShallowGranularFlow.entrained_volume` (totals since the component
was made): a recording that starts with the component has, at every frame,
``volume = released_volume + entrained_volume - outflow_volume`` to
round-off. Without entrainment there is no ``entrained_volume`` series.
With entrainment the bed is lowered during the run: ``elevation`` is the
bed at the start of the recording (``recording_start_time``), the one the
flow was released on when the recording starts with the component, and
``final_erosion`` is how much lower it is at the end (the eroded depth
since the component was made); record ``granular_flow__eroded_depth``
with ``fields=`` for the erosion at every frame.

Every field and map has ``units`` and ``long_name`` (a parameter map has
the units its law declares, :attr:`ShallowGranularFlow.parameter_units`);
variables that stand for a Landlab field name it in ``landlab_field``. Global attributes hold
``Conventions = "CF-1.8"``, the package version, every scalar parameter as
``parameter_<name>`` (None and booleans as the strings ``"None"``,
``"True"``, ``"False"``), the grid's origin and spacing, and the volume
budget (``released_volume`` at the start of the recording,
``final_volume``, ``outflow_volume`` and, with entrainment,
``entrained_volume`` when the dataset was made), the peaks of the two
motion series over every internal step (``peak_kinetic_energy``,
``peak_momentum``: a frame need not fall on them), and, once the run has
ended, how it ended: ``end_reason`` (the stop criterion that held, or
``"duration"``), ``end_time``, ``stop_criteria`` (in words) and the
material still moving then (``moving_volume``, ``moving_max_speed``).
Global attributes carry
no units of their own: times are s, volumes m3, lengths m, and the
``attribute_units`` attribute lists the units of each one that is a
quantity, the scalar parameters included.
"""

import warnings
from datetime import UTC
from datetime import datetime

import numpy as np

from ..bed_erosion import ERODED_FIELD
from ..component import ShallowGranularFlow
from ..version import __version__
from .georeference import names_geographic_crs

#: Dataset variable of each hazard map and the Landlab field it copies.
HAZARD_VARIABLES = {
    name: f"granular_flow__{name}"
    for name in ("max_depth", "max_speed", "max_pressure", "max_momentum_flux", "arrival_time")
}
#: Prefix of the component's field names, left out of the variable names.
FIELD_PREFIX = "granular_flow__"
#: Prefix of the global attributes and variables that hold run parameters.
PARAMETER_PREFIX = "parameter_"
#: Units of the global attributes that are physical quantities.
ATTRIBUTE_UNITS = {
    "recording_start_time": "s",
    "elapsed_time": "s",
    "output_interval": "s",
    "released_volume": "m3",
    "final_volume": "m3",
    "outflow_volume": "m3",
    "entrained_volume": "m3",
    "peak_kinetic_energy": "J",
    "peak_momentum": "kg m s-1",
    "end_time": "s",
    "moving_volume": "m3",
    "moving_max_speed": "m s-1",
    "grid_dx": "m",
    "grid_dy": "m",
    "grid_x_of_lower_left": "m",
    "grid_y_of_lower_left": "m",
}
#: The topography field, written once as the ``elevation`` map.
ELEVATION_FIELD = "topographic__elevation"
#: The volume series, one value a frame: variable and long name (all m3).
VOLUME_SERIES = {
    "volume": "Volume of material on the grid",
    "outflow_volume": "Volume that has left the grid through open boundaries",
    "entrained_volume": "Volume of flow that bed entrainment has added",
}
#: The series of the flow's movement, (time,): long names and units.
MOTION_SERIES = {
    "kinetic_energy": ("Kinetic energy of the material, sum rho H dA |U|^2 / 2", "J"),
    "momentum": ("Quantity of movement of the material, sum rho H dA |U|", "kg m s-1"),
}
_DEPTH = "granular_flow__depth"
_STATUS_FLAGS = (0, 1, 2, 3, 4)
_STATUS_MEANINGS = "core fixed_value fixed_gradient looped closed"


def variable_name(field):
    """Name of the dataset variable that records a Landlab field.

    Examples
    --------
    >>> variable_name("granular_flow__x_velocity")
    'x_velocity'
    >>> variable_name("soil__thickness")
    'soil__thickness'
    """
    return field[len(FIELD_PREFIX) :] if field.startswith(FIELD_PREFIX) else field


# -- variables ----------------------------------------------------------------


def field_attributes(grid, field):
    """``units``, ``long_name`` and ``landlab_field`` of a field on the grid."""
    info = ShallowGranularFlow._info.get(field)
    units = grid.at_node.units.get(field) if field in grid.at_node else None
    if units in (None, "?"):
        units = info["units"] if info else "1"
    return {
        "units": units,
        "long_name": info["doc"] if info else field.replace("__", " ").replace("_", " "),
        "landlab_field": field,
    }


def run_series(flow):
    """The values of every series of ``flow`` now, by variable name.

    The volumes of :func:`volume_budget` (m3), then :data:`MOTION_SERIES`.
    """
    # Each motion series is the component's property of the same name.
    return {**volume_budget(flow), **{name: getattr(flow, name) for name in MOTION_SERIES}}


def volume_budget(flow):
    """The volumes of :data:`VOLUME_SERIES` of ``flow`` now, m3, by variable name.

    ``entrained_volume`` only with entrainment.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 3), xy_spacing=2.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> grid.add_zeros("granular_flow__depth", at="node")[4] = 0.5
    >>> volume_budget(ShallowGranularFlow(grid))
    {'volume': 2.0, 'outflow_volume': 0.0}
    """
    volumes = {"volume": flow.total_volume, "outflow_volume": flow.volume_outflow}
    if flow.entrainment is not None:
        volumes["entrained_volume"] = flow.entrained_volume
    return volumes


def series_variables(series):
    """The series, (time,), from the values of each frame by variable name."""
    described = {name: (long_name, "m3") for name, long_name in VOLUME_SERIES.items()}
    described.update(MOTION_SERIES)
    return {
        name: (("time",), np.array(values, dtype=float),
               {"units": described[name][1], "long_name": described[name][0]})
        for name, values in series.items()
    }  # fmt: skip


def map_variables(grid, mapping, elevation):
    """The topography, node statuses, hazard maps and final deposit, (y, x).

    ``elevation`` is the ``elevation`` map: ``topographic__elevation`` at
    the start of the recording, m, shaped as the grid.
    """

    def as_map(field):
        return grid.at_node[field].reshape(grid.shape).copy()

    dims = ("y", "x")
    elevation_attrs = {
        **field_attributes(grid, ELEVATION_FIELD),
        "standard_name": "surface_altitude",
        "comment": "at the start of the recording (recording_start_time)",
    }
    status_attrs = {
        "long_name": "Landlab node status",
        "units": "1",
        "flag_values": np.array(_STATUS_FLAGS, dtype=np.int8),
        "flag_meanings": _STATUS_MEANINGS,
    }
    variables = {
        "elevation": (dims, np.array(elevation, dtype=float), {**elevation_attrs, **mapping}),
        "node_status": (dims, np.asarray(grid.status_at_node, np.int8).reshape(grid.shape),
                        {**status_attrs, **mapping}),
    }  # fmt: skip
    for name, field in HAZARD_VARIABLES.items():
        variables[name] = (dims, as_map(field), {**field_attributes(grid, field), **mapping})
    variables["arrival_time"][2]["comment"] = "NaN where the flow never arrived"
    variables["final_depth"] = (
        dims,
        as_map(_DEPTH),
        {"units": "m", "long_name": "Bed-normal thickness of the deposit at the end of the run",
         **mapping},
    )  # fmt: skip
    if ERODED_FIELD in grid.at_node:
        variables["final_erosion"] = (
            dims, as_map(ERODED_FIELD), {**field_attributes(grid, ERODED_FIELD), **mapping}
        )  # fmt: skip
    return variables


def coordinates(grid, times, geographic=False):
    """The ``time``, ``x`` and ``y`` coordinates of a run on ``grid`` with frames at ``times``."""
    axis_names = ("longitude", "latitude") if geographic else (None, None)
    coords = {
        "time": ("time", times, {"units": "s", "long_name": "Simulated time", "axis": "T"}),
    }
    values = (grid.x_of_node.reshape(grid.shape)[0], grid.y_of_node.reshape(grid.shape)[:, 0])
    for name, value, standard in zip(("x", "y"), values, axis_names, strict=True):
        attrs = {"units": "m", "long_name": f"{name} coordinate of the nodes", "axis": name.upper()}
        if geographic:
            attrs.update(
                standard_name=standard, units=f"degrees_{'east' if name == 'x' else 'north'}"
            )
        else:
            attrs["standard_name"] = f"projection_{name}_coordinate"
        coords[name] = (name, value.copy(), attrs)
    return coords


def global_attributes(flow, *, recording_start_time, output_interval, released_volume, end=None):
    """The global attributes of a run: conventions, clock, volume budget, grid, parameters.

    ``end``: how the run ended, attributes by name (``end_reason``,
    ``end_time``, ``stop_criteria``, ``moving_volume``, ``moving_max_speed``),
    once it has.
    """
    grid = flow.grid
    attrs = {
        "Conventions": "CF-1.8",
        "title": "ShallowGranularFlow run",
        "source": f"landlab_granularflow {__version__}",
        "landlab_granularflow_version": __version__,
        # The recorder by the module users import it from, as every run file
        # has named it.
        "history": f"{datetime.now(UTC):%Y-%m-%dT%H:%M:%SZ} recorded with "
        "landlab_granularflow.io.netcdf.Recorder",
        "recording_start_time": recording_start_time,
        "elapsed_time": flow.elapsed_time,
        "output_interval": "None" if output_interval is None else output_interval,
        "released_volume": released_volume,
        "final_volume": flow.total_volume,
        "outflow_volume": flow.volume_outflow,
        **({} if flow.entrainment is None else {"entrained_volume": flow.entrained_volume}),
        "peak_kinetic_energy": flow.peak_kinetic_energy,
        "peak_momentum": flow.peak_momentum,
        **(end or {}),
        "grid_dx": float(grid.dx),
        "grid_dy": float(grid.dy),
        "grid_x_of_lower_left": float(grid.xy_of_lower_left[0]),
        "grid_y_of_lower_left": float(grid.xy_of_lower_left[1]),
    }
    parameters = parameter_attributes(flow.parameters, grid.shape)
    units = {
        **{name: value for name, value in ATTRIBUTE_UNITS.items() if name in attrs},
        **{
            PARAMETER_PREFIX + key: value
            for key, value in flow.parameter_units.items()
            if PARAMETER_PREFIX + key in parameters
        },
    }
    attrs["attribute_units"] = "; ".join(f"{k}: {v}" for k, v in units.items())
    attrs.update(parameters)
    return attrs


# -- parameters ---------------------------------------------------------------


def _parameter_kind(value, shape):
    """("map", 2-D array), ("array", 1-D array) or ("attr", attribute value)."""
    if isinstance(value, (list, tuple)):
        value = np.asarray(value)
    if isinstance(value, np.ndarray) and value.ndim > 0:
        if value.size == shape[0] * shape[1]:
            return "map", value.reshape(shape).copy()
        return "array", value.ravel().copy()
    if isinstance(value, np.ndarray):
        value = value.item()
    if value is None or isinstance(value, (bool, np.bool_)):
        return "attr", str(None if value is None else bool(value))
    if isinstance(value, (int, np.integer)):
        return "attr", int(value)
    if isinstance(value, (float, np.floating)):
        return "attr", float(value)
    return "attr", str(value)


def parameter_attributes(parameters, shape):
    """The scalar run parameters as ``parameter_<name>`` global attributes."""
    attrs = {}
    for key, value in parameters.items():
        kind, converted = _parameter_kind(value, shape)
        if kind == "attr":
            attrs[PARAMETER_PREFIX + key] = converted
    return attrs


def parameter_variables(parameters, units, shape, mapping):
    """The run parameters that are arrays, as ``parameter_<name>`` variables.

    ``units`` gives the units of the parameters that are quantities
    (:attr:`ShallowGranularFlow.parameter_units`).
    """
    variables = {}
    for key, value in parameters.items():
        kind, array = _parameter_kind(value, shape)
        if kind == "attr":
            continue
        name = PARAMETER_PREFIX + key
        attrs = {"long_name": f"Run parameter {key}", "parameter": key}
        if key in units:
            attrs["units"] = units[key]
        if kind == "map":
            variables[name] = (("y", "x"), array, {**attrs, **mapping})
        else:
            variables[name] = ((f"{name}_index",), array, attrs)
    return variables


def run_parameters(ds):
    """The run parameters stored in a dataset, as a dict like ``flow.parameters``.

    Scalars come from the ``parameter_<name>`` global attributes (the strings
    ``"None"``, ``"True"`` and ``"False"`` become None and booleans), maps
    from the variables that carry a ``parameter`` attribute (as arrays of
    one value per node, in node order).

    Examples
    --------
    >>> import xarray as xr
    >>> ds = xr.Dataset(attrs={"parameter_cfl": 0.4, "parameter_reference_slope": "None"})
    >>> run_parameters(ds)
    {'cfl': 0.4, 'reference_slope': None}
    """
    words = {"None": None, "True": True, "False": False}
    parameters = {}
    for name, value in ds.attrs.items():
        if name.startswith(PARAMETER_PREFIX):
            key = name[len(PARAMETER_PREFIX) :]
            if isinstance(value, str):
                value = words.get(value, value)
            elif isinstance(value, np.generic):
                value = value.item()
            parameters[key] = value
    for variable in ds.data_vars.values():
        if "parameter" in variable.attrs:
            parameters[variable.attrs["parameter"]] = variable.values.ravel().copy()
    return parameters


# -- coordinate reference system ----------------------------------------------


def _as_pyproj(crs):
    try:
        import pyproj
    except ImportError:
        return None
    try:
        return pyproj.CRS.from_user_input(crs)
    except pyproj.exceptions.CRSError as error:
        raise ValueError(
            f"crs is not a coordinate reference system pyproj knows: {crs!r}"
        ) from error


def is_geographic(crs):
    """True if ``crs`` is in degrees of longitude and latitude (False for None)."""
    if crs is None:
        return False
    parsed = _as_pyproj(crs)
    if parsed is not None:
        return bool(parsed.is_geographic)
    return names_geographic_crs(str(crs))


def crs_variable(crs):
    """The ``crs`` grid-mapping variable (a scalar with CF attributes), or None."""
    if crs is None:
        return None
    parsed = _as_pyproj(crs)
    if parsed is None:
        if not isinstance(crs, str):
            raise ValueError(
                f"without pyproj, crs must be a WKT or 'EPSG:<code>' string (got {crs!r})"
            )
        is_code = crs.strip().upper().startswith("EPSG:")
        attrs = {"epsg_code": crs.strip()} if is_code else {"crs_wkt": crs, "spatial_ref": crs}
    else:
        with warnings.catch_warnings():
            # Some projections lose a parameter in CF terms; crs_wkt keeps it.
            warnings.simplefilter("ignore", UserWarning)
            cf = parsed.to_cf()
        attrs = {k: v for k, v in cf.items() if v is not None}
        attrs["spatial_ref"] = attrs.get("crs_wkt", parsed.to_wkt())
    attrs["landlab_crs"] = crs if isinstance(crs, str) else parsed.to_string()
    return ((), np.int32(0), attrs)
