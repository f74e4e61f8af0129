"""The numerical options of :class:`~landlab_granularflow.ShallowGranularFlow`.

How the equations are solved and what the hazard maps count, as opposed to
the physics (the laws, density, gravity, the reference plane), which are
the component's keywords. The component takes them as one ``options``
argument: a :class:`NumericalOptions`, a dict of its fields, or None for
the defaults (:func:`numerical_options`).
"""

import dataclasses
from collections.abc import Mapping

import numpy as np

from .rheology.parameters import refuse_unknown
from .validate import positive

#: Storage precisions of the solver's state.
DTYPES = ("float64", "float32")
#: Where the earth-pressure coefficient enters the pressure term.
PRESSURE_FORMS = ("seed", "conservative")
#: What a driver may change between calls of ``run_one_step``.
DRIVER_EDITS = ("anywhere", "none")
#: Units of the options that are quantities.
OPTION_UNITS = {"cfl": "1", "film_thickness": "m", "arrival_depth": "m"}


@dataclasses.dataclass(frozen=True)
class NumericalOptions:
    """Numerical options of a run, each checked when the options are made.

    Parameters
    ----------
    cfl : float, optional
        Courant number of the adaptive step, in (0, 0.5] (default 0.4).
    pressure_form : {"seed", "conservative"}, optional
        Where the earth-pressure coefficient K enters the pressure term:
        outside the gradient (``"seed"``, the default: the seed paper's
        Eq. 1; robust when K switches between cells) or inside the face flux.
        Identical for a uniform K.
    hydrostatic_reconstruction : bool, optional
        Well-balanced treatment of the bed for lakes at rest (default
        False). Reference-plane mode only: on steep DEMs the first-order
        bed step clips gravity.
    film_thickness : float or None, optional
        Residual thickness, m: material this thin or thinner holds still
        (velocity zero), stays in the deposit and is taken along again by a
        flow that arrives over it. None (default): 5e-4 times the thickest
        release, fixed at the first step.
    arrival_depth : float, optional
        Depth that defines the arrival time, m (default 0.01); the peak
        speed, pressure and momentum flux count only material deeper than
        this.
    active_region : bool, optional
        Advance only the tiles of the grid near material (default True), so
        that the cost of a step grows with the flowing area rather than the
        DEM; False sweeps the whole grid every step. The results are the
        same.
    dtype : {"float64", "float32"}, optional
        Storage precision of the solver's state (default ``"float64"``; the
        fields stay float64, the arithmetic double precision): ``"float32"``
        halves the memory of a run and its memory traffic, at the cost of
        rounding the state to about 7 significant digits every step.
    driver_edits : {"anywhere", "none"}, optional
        What a model loop may change between calls of ``run_one_step``.
        ``"anywhere"`` (default): every call compares the whole DEM and the
        depth and velocity fields with what the solver holds and takes up any
        change (another component lowering the bed, material added by
        hand). On a large DEM with a small flow these whole-grid passes cost
        several steps per call. ``"none"``: the loop promises to leave
        ``topographic__elevation`` and the flow's fields alone (reading them
        is fine, and so are changes made through the component, such as
        :meth:`~landlab_granularflow.ShallowGranularFlow.deposit`); a call
        then compares only the flow's region and one slab of the rest of
        the grid, a slab further each call, and raises
        :class:`~landlab_granularflow.solver_link.FieldEditError` at the
        first change it finds. A change that no slab reaches before the run
        ends is not seen.

    Raises
    ------
    ValueError
        If an option is out of its range.

    Examples
    --------
    >>> options = NumericalOptions(cfl=0.3, dtype=np.float32)
    >>> options.cfl, options.dtype, options.pressure_form
    (0.3, 'float32', 'seed')
    >>> NumericalOptions(cfl=0.7)
    Traceback (most recent call last):
    ...
    ValueError: cfl must be in (0, 0.5] for positivity (got 0.7)
    """

    cfl: float = 0.4
    pressure_form: str = "seed"
    hydrostatic_reconstruction: bool = False
    film_thickness: float | None = None
    arrival_depth: float = 0.01
    active_region: bool = True
    dtype: str = "float64"
    driver_edits: str = "anywhere"

    def __post_init__(self):
        cfl = positive(self.cfl, "cfl")
        if cfl > 0.5:
            raise ValueError(f"cfl must be in (0, 0.5] for positivity (got {self.cfl!r})")
        if self.pressure_form not in PRESSURE_FORMS:
            raise ValueError(
                f"pressure_form must be 'seed' or 'conservative' (got {self.pressure_form!r})"
            )
        film = self.film_thickness
        try:
            dtype = np.dtype(self.dtype).name
        except TypeError:
            dtype = None
        if dtype not in DTYPES:
            raise ValueError(f"dtype must be 'float64' or 'float32' (got {self.dtype!r})")
        if self.driver_edits not in DRIVER_EDITS:
            raise ValueError(
                f"driver_edits must be 'anywhere' or 'none' (got {self.driver_edits!r})"
            )
        # Frozen: the checked values replace the given ones through object.__setattr__.
        checked = {
            "cfl": cfl,
            "hydrostatic_reconstruction": bool(self.hydrostatic_reconstruction),
            "film_thickness": None if film is None else positive(film, "film_thickness"),
            "arrival_depth": positive(self.arrival_depth, "arrival_depth"),
            "active_region": bool(self.active_region),
            "dtype": dtype,
        }
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @classmethod
    def names(cls):
        """The names of the options, in the order of the fields.

        Examples
        --------
        >>> NumericalOptions.names()[:2]
        ('cfl', 'pressure_form')
        """
        return tuple(field.name for field in dataclasses.fields(cls))

    @classmethod
    def defaults(cls):
        """The default of each option, by name.

        Examples
        --------
        >>> NumericalOptions.defaults()["arrival_depth"]
        0.01
        """
        return {field.name: field.default for field in dataclasses.fields(cls)}


def refuse_as_keywords(keywords):
    """Raise a ValueError naming the options among ``keywords``: they belong in ``options``.

    Examples
    --------
    >>> refuse_as_keywords(["basal_friction_angle"])
    >>> refuse_as_keywords(["dtype", "cfl"])
    Traceback (most recent call last):
    ...
    ValueError: cfl, dtype: a numerical option, not a keyword; pass it in options ...
    """
    moved = sorted(set(keywords) & set(NumericalOptions.names()))
    if moved:
        raise ValueError(
            f"{', '.join(moved)}: a numerical option, not a keyword; pass it in options "
            f"(options={{{moved[0]!r}: ...}} or NumericalOptions({moved[0]}=...))"
        )


def numerical_options(options):
    """The :class:`NumericalOptions` that the component's ``options`` argument stands for.

    Parameters
    ----------
    options : NumericalOptions, dict or None
        The options, a dict of some of their fields (the others keep their
        defaults), or None for the defaults.

    Returns
    -------
    NumericalOptions

    Raises
    ------
    ValueError
        If ``options`` is none of these, if the dict names something that
        is not an option, or if an option is out of its range.

    Examples
    --------
    >>> numerical_options({"cfl": 0.25}).cfl
    0.25
    >>> numerical_options(None) == NumericalOptions()
    True
    >>> numerical_options({"clf": 0.25})
    Traceback (most recent call last):
    ...
    ValueError: clf: not a numerical option (did you mean cfl?); the options are ...
    """
    if options is None:
        return NumericalOptions()
    if isinstance(options, NumericalOptions):
        return options
    if not isinstance(options, Mapping):
        raise ValueError(
            f"options must be a NumericalOptions, a dict of its fields or None "
            f"(got {type(options).__name__})"
        )
    refuse_unknown(options, NumericalOptions.names(), "a numerical option", "the options are")
    return NumericalOptions(**options)
