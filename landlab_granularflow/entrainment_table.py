"""The ``[entrainment]`` table of a run configuration: the law, its parameters, the erodible layer.

::

    [entrainment]
    law = "hungr"                 # or "shear_stress"
    growth_rate = 0.01            # the law's parameters, and bed_density (kg/m3)
    soil_depth = 2.0              # the erodible layer, m, vertical; or a raster
                                  # file on the DEM's grid (NoData: no layer)

Without the table a run erodes nothing. :func:`check_entrainment_table`
checks the table when the configuration is read;
:func:`entrainment_keywords` adds ``soil__depth`` to the run's grid and
gives the component its keywords (see
:mod:`landlab_granularflow.bed_erosion`).
"""

from pathlib import Path

import numpy as np

from .bed_erosion import SOIL_FIELD
from .io.dem import read_raster
from .model_table import ConfigError
from .model_table import is_number
from .rheology.entrainment import Entrainment
from .rheology.entrainment import build_entrainment


def check_entrainment_table(table, folder, where):
    """The ``[entrainment]`` table, checked; a soil raster's path made absolute.

    Parameters
    ----------
    table : dict or None
        The table as read (None or empty: no entrainment).
    folder : Path
        Folder of the configuration file, for a relative raster path.
    where : str
        The file, for the messages.

    Returns
    -------
    dict
        ``law``, ``soil_depth`` (a float, or a Path) and the law's
        parameters; empty without entrainment.

    Raises
    ------
    ConfigError
        For a missing or unknown law, a missing ``soil_depth``, an entry
        that is not a number, or a parameter out of range or not the law's.

    Examples
    --------
    >>> check_entrainment_table({"law": "hungr", "growth_rate": 0.01, "soil_depth": 2}, Path(),
    ...                         "run.toml")
    {'law': 'hungr', 'soil_depth': 2.0, 'growth_rate': 0.01}
    >>> check_entrainment_table({"law": "hungr", "growth_rate": -1, "soil_depth": 2}, Path(),
    ...                         "run.toml")
    Traceback (most recent call last):
    ...
    landlab_granularflow.model_table.ConfigError: run.toml: [entrainment] growth_rate must be ...
    """
    if not table:
        return {}
    parameters = dict(table)
    law, soil = parameters.pop("law", None), parameters.pop("soil_depth", None)
    if law not in Entrainment.registry:
        raise ConfigError(
            f"{where}: [entrainment] needs a law, one of {sorted(Entrainment.registry)} "
            f"(got {law!r})"
        )
    if not (is_number(soil) or (isinstance(soil, str) and soil)):
        raise ConfigError(
            f"{where}: [entrainment] needs soil_depth, the erodible layer: a number of m or a "
            f"raster file on the DEM's grid (got {soil!r})"
        )
    for name, value in parameters.items():
        if not is_number(value):
            raise ConfigError(f"{where}: [entrainment] {name} must be a number (got {value!r})")
    try:
        _, unknown = build_entrainment(law, parameters)
    except ValueError as error:
        raise ConfigError(f"{where}: [entrainment] {error}") from None
    if unknown:
        raise ConfigError(
            f"{where}: [entrainment] {', '.join(sorted(unknown))}: not a parameter of "
            f"entrainment {law!r}; its parameters are "
            f"{list(Entrainment.registry[law].parameter_names())}"
        )
    soil = folder / soil if isinstance(soil, str) else float(soil)
    return {"law": law, "soil_depth": soil, **parameters}


def entrainment_keywords(grid, table):
    """The component's keywords of a checked table; puts ``soil__depth`` on ``grid``.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4))
    >>> entrainment_keywords(grid, {"law": "hungr", "soil_depth": 1.5, "growth_rate": 0.01})
    {'entrainment': 'hungr', 'growth_rate': 0.01}
    >>> float(grid.at_node["soil__depth"].max())
    1.5
    >>> entrainment_keywords(grid, {})
    {}
    """
    if not table:
        return {}
    parameters = dict(table)
    soil = parameters.pop("soil_depth")
    if isinstance(soil, Path):
        where = f"soil depth raster {str(soil)!r}"
        soil = np.nan_to_num(read_raster(soil).at_nodes_of(grid, what=where))
    depth = np.broadcast_to(np.asarray(soil, dtype=float), (grid.number_of_nodes,))
    grid.add_field(SOIL_FIELD, depth.copy(), at="node", units="m", clobber=True)
    return {"entrainment": parameters.pop("law"), **parameters}
