"""The Basic Model Interface (BMI) of :class:`ShallowGranularFlow`.

Landlab wraps the component (``landlab.bmi.wrap_as_bmi``); frameworks that
speak BMI (CSDMS PyMT, coupling scripts) drive it with ``initialize(config)``,
``set_value``, ``update_until`` and ``get_value``. The configuration is
Landlab's YAML: a ``grid`` section, a ``clock`` section (seconds) and the
component's keywords under ``shallow_granular_flow`` (the numerical options
as a mapping, ``options: {cfl: 0.3}``);
``landlab_granularflow/data/bmi_config.yaml`` is an example.

Examples
--------
>>> import numpy as np
>>> model = BmiShallowGranularFlow()
>>> model.initialize(str(EXAMPLE_CONFIG))
>>> depth = np.zeros(model.get_grid_size(0))
>>> depth[10 * 30 + 15] = 2.0
>>> model.set_value("granular_flow__depth", depth)
>>> model.update_until(2.0)
>>> model.get_current_time()
2.0
>>> out = np.empty_like(depth)
>>> bool(model.get_value("granular_flow__max_depth", out).max() == 2.0)
True
"""

from importlib.resources import files

from landlab.bmi import wrap_as_bmi

from .component import ShallowGranularFlow

#: The BMI class: ``BmiShallowGranularFlow().initialize("config.yaml")``.
BmiShallowGranularFlow = wrap_as_bmi(ShallowGranularFlow)

#: An example configuration (a 20 x 30 grid of 5 m on a 26.6 degree plane, 4 s).
EXAMPLE_CONFIG = files("landlab_granularflow") / "data" / "bmi_config.yaml"
