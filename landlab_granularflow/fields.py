"""The fields of :class:`~landlab_granularflow.ShallowGranularFlow`: names, units, meaning.

:data:`FIELDS` is the component's ``_info`` (Landlab's description of the
fields a component reads and writes); :data:`PEAK_FIELDS` names the hazard
maps among them. ``soil__depth`` (the erodible layer) and
``granular_flow__eroded_depth`` are used only with entrainment (see
:mod:`landlab_granularflow.bed_erosion`).
"""

#: The hazard maps, in the order of HazardPeaks.
PEAK_FIELDS = tuple(
    f"granular_flow__{name}"
    for name in ("max_depth", "max_speed", "max_pressure", "max_momentum_flux", "arrival_time")
)

#: The component's fields, Landlab's ``_info``.
FIELDS = {
    "topographic__elevation": {
        "dtype": float,
        "intent": "in",
        "optional": False,
        "units": "m",
        "mapping": "node",
        "doc": "Land surface topographic elevation",
    },
    "granular_flow__depth": {
        "dtype": float,
        "intent": "inout",
        "optional": False,
        "units": "m",
        "mapping": "node",
        "doc": "Bed-normal thickness of the granular flow or deposit",
    },
    "granular_flow__x_velocity": {
        "dtype": float,
        "intent": "out",
        "optional": False,
        "units": "m/s",
        "mapping": "node",
        "doc": "Depth-averaged granular flow velocity, x component",
    },
    "granular_flow__y_velocity": {
        "dtype": float,
        "intent": "out",
        "optional": False,
        "units": "m/s",
        "mapping": "node",
        "doc": "Depth-averaged granular flow velocity, y component",
    },
    "granular_flow__max_depth": {
        "dtype": float,
        "intent": "out",
        "optional": False,
        "units": "m",
        "mapping": "node",
        "doc": "Peak bed-normal granular flow depth since the start of the run",
    },
    "granular_flow__max_speed": {
        "dtype": float,
        "intent": "out",
        "optional": False,
        "units": "m/s",
        "mapping": "node",
        "doc": "Peak granular flow speed since the start of the run",
    },
    "granular_flow__max_pressure": {
        "dtype": float,
        "intent": "out",
        "optional": False,
        "units": "Pa",
        "mapping": "node",
        "doc": "Peak dynamic pressure of the granular flow, density times speed squared",
    },
    "granular_flow__max_momentum_flux": {
        "dtype": float,
        "intent": "out",
        "optional": False,
        "units": "m3/s2",
        "mapping": "node",
        "doc": "Peak granular flow momentum flux, depth times speed squared",
    },
    "granular_flow__arrival_time": {
        "dtype": float,
        "intent": "out",
        "optional": False,
        "units": "s",
        "mapping": "node",
        "doc": "Time at which the granular flow depth first exceeded the arrival depth",
    },
    "soil__depth": {
        "dtype": float,
        "intent": "inout",
        "optional": True,
        "units": "m",
        "mapping": "node",
        "doc": "Depth of soil or weathered bedrock",
    },
    "granular_flow__eroded_depth": {
        "dtype": float,
        "intent": "out",
        "optional": True,
        "units": "m",
        "mapping": "node",
        "doc": "Vertical thickness of bed eroded by the granular flow since the start of the run",
    },
}
