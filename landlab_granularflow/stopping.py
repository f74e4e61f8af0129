"""When a run ends: at rest, or once its movement has decayed to a fraction of its peak.

Under Voellmy friction a thin film on a slope steeper than the friction
angle never stops: a run that waits for exact rest goes on to its
duration, draining films of a centimetre long after the avalanche is
over. The codes of the field end a run instead once a measure of its
movement has fallen below a fraction of the largest it reached:

- AvaFrame's particle code com1DFA: the kinetic energy ``sum m |u|^2 / 2``
  below a fraction of its peak (the option ``stopCrit`` of its
  configuration, 1 % by default);
- NGI's grid code MoT-Voellmy: the quantity of movement ``sum h |u| dA``
  below 1 % of its peak.

:class:`StopCriteria` holds those criteria and exact rest; a run ends at
the first internal step after which one of them holds (or at its
duration). The component's :attr:`~ShallowGranularFlow.kinetic_energy` and
:attr:`~ShallowGranularFlow.momentum` (``rho sum H |U| dA``, the second
measure times the density, so the same fraction) are the measures, their
peaks :attr:`~ShallowGranularFlow.peak_kinetic_energy` and
:attr:`~ShallowGranularFlow.peak_momentum`.

Examples
--------
A film released on a slope steeper than its friction angle keeps moving;
the default criteria end the run once its kinetic energy is below 1 % of
its peak:

>>> import numpy as np
>>> from landlab import RasterModelGrid
>>> from landlab_granularflow import ShallowGranularFlow
>>> grid = RasterModelGrid((6, 40), xy_spacing=1.0)
>>> _ = grid.add_field("topographic__elevation", -0.3 * grid.x_of_node, at="node")
>>> h = grid.add_zeros("granular_flow__depth", at="node")
>>> h[grid.core_nodes[grid.x_of_node[grid.core_nodes] < 6.0]] = 1.0
>>> flow = ShallowGranularFlow(grid, rheology="hydraulic", basal_friction_angle=10.0)
>>> criteria = StopCriteria()
>>> flow.run_one_step(100.0, until=lambda: criteria.reason(flow) is not None)
>>> criteria.reason(flow), bool(flow.elapsed_time < 100.0)
('kinetic_energy', True)
>>> bool(flow.kinetic_energy < 0.01 * flow.peak_kinetic_energy)
True
"""

import math
from dataclasses import dataclass

#: The criteria by name, in the order :meth:`StopCriteria.reason` tests them.
CRITERIA = ("rest", "kinetic_energy", "momentum")
#: What a run that no criterion ended reports as its end.
DURATION = "duration"


@dataclass(frozen=True)
class StopCriteria:
    """The criteria that end a run before its duration; the first that holds ends it.

    Parameters
    ----------
    rest : bool, optional
        End once nothing moves (:attr:`~ShallowGranularFlow.at_rest`).
    kinetic_energy : float or None, optional
        End once the kinetic energy is below this fraction of its peak
        (0 < fraction < 1; default 0.01, com1DFA's ``stopCrit``); None: never.
    momentum : float or None, optional
        End once the momentum (``rho sum H |U| dA``) is below this fraction
        of its peak (MoT-Voellmy's criterion, with 0.01); None (default): never.

    Raises
    ------
    ValueError
        For a fraction that is not a number in (0, 1), naming the criterion.

    Examples
    --------
    >>> StopCriteria().describe()
    'rest, or kinetic_energy below 0.01 of its peak'
    >>> StopCriteria(kinetic_energy=None, momentum=0.01).describe()
    'rest, or momentum below 0.01 of its peak'
    >>> StopCriteria(kinetic_energy=1.5)
    Traceback (most recent call last):
    ...
    ValueError: kinetic_energy must be a fraction of its peak, > 0 and < 1, or None (got 1.5)
    """

    rest: bool = True
    kinetic_energy: float | None = 0.01
    momentum: float | None = None

    def __post_init__(self):
        if not isinstance(self.rest, bool):
            raise ValueError(f"rest must be true or false (got {self.rest!r})")
        for name in ("kinetic_energy", "momentum"):
            value = getattr(self, name)
            if value is None:
                continue
            valid = isinstance(value, int | float) and not isinstance(value, bool)
            if not (valid and math.isfinite(value) and 0.0 < value < 1.0):
                raise ValueError(
                    f"{name} must be a fraction of its peak, > 0 and < 1, or None (got {value!r})"
                )
            object.__setattr__(self, name, float(value))

    @classmethod
    def from_table(cls, table, where="stop"):
        """The criteria of a table such as TOML's ``[run.stop]``.

        Its entries are the criteria by name; ``false`` turns one off, and a
        criterion left out keeps its default.

        Parameters
        ----------
        table : dict
            ``{"rest": bool, "kinetic_energy": fraction or False,
            "momentum": fraction or False}``, any of them.
        where : str, optional
            Where the table comes from, for the messages.

        Raises
        ------
        ValueError
            For an unknown criterion or a bad value, naming it and ``where``.

        Examples
        --------
        >>> StopCriteria.from_table({"kinetic_energy": False, "momentum": 0.01})
        StopCriteria(rest=True, kinetic_energy=None, momentum=0.01)
        >>> StopCriteria.from_table({"energy": 0.01}, where="[run.stop]")
        Traceback (most recent call last):
        ...
        ValueError: [run.stop]: unknown stop criterion 'energy'; the criteria are rest, ...
        """
        if not isinstance(table, dict):
            raise ValueError(f"{where} must be a table of criteria (got {table!r})")
        for name in table:
            if name not in CRITERIA:
                raise ValueError(
                    f"{where}: unknown stop criterion {name!r}; the criteria are "
                    f"{', '.join(CRITERIA)}"
                )
        values = {
            name: None if value is False and name != "rest" else value
            for name, value in table.items()
        }
        try:
            return cls(**values)
        except ValueError as error:
            raise ValueError(f"{where}: {error}") from None

    def reason(self, flow):
        """The first criterion that holds for ``flow`` now, by name; None if none does.

        A fraction of the peak holds only once the measure has had a
        peak: never before the first step, nor while it grows.
        """
        if self.rest and flow.at_rest:
            return "rest"
        measures = (
            ("kinetic_energy", self.kinetic_energy, flow.kinetic_energy, flow.peak_kinetic_energy),
            ("momentum", self.momentum, flow.momentum, flow.peak_momentum),
        )
        for name, fraction, value, peak in measures:
            if fraction is not None and peak > 0.0 and value < fraction * peak:
                return name
        return None

    def end_reason(self, flow):
        """Why a run of ``flow`` that has ended did so: :meth:`reason`, or :data:`DURATION`."""
        return self.reason(flow) or DURATION

    def describe(self):
        """The criteria in words, for summaries and file attributes."""
        words = ["rest"] if self.rest else []
        words += [f"{name} below {getattr(self, name):g} of its peak"
                  for name in CRITERIA[1:] if getattr(self, name) is not None]  # fmt: skip
        return ", or ".join(words) or "none (the duration)"

    def as_table(self):
        """The criteria as a table for :meth:`from_table` (``false`` for one turned off).

        Examples
        --------
        >>> StopCriteria().as_table()
        {'rest': True, 'kinetic_energy': 0.01, 'momentum': False}
        """
        return {name: False if getattr(self, name) is None else getattr(self, name)
                for name in CRITERIA}  # fmt: skip
