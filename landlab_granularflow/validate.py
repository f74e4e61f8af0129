"""Checks of parameter values shared by the component, its laws and the release tools."""

import numpy as np


def angle_in_degrees(value, name, upper=90.0):
    """Return ``value`` as a float array of angles, checked to lie in [0, upper).

    Parameters
    ----------
    value : float or array_like of float
        Angle(s) in degrees.
    name : str
        Name of the parameter, for the error message.
    upper : float, optional
        Exclusive upper bound, degrees.

    Returns
    -------
    ndarray of float
        A 0-d array for a scalar, else a 1-d array.

    Examples
    --------
    >>> float(angle_in_degrees(30, "phi"))
    30.0
    >>> angle_in_degrees(95.0, "phi")
    Traceback (most recent call last):
    ...
    ValueError: phi must be an angle in degrees in [0, 90) (got 95.0)
    """
    angle = _floats(value, name, "a finite angle in degrees")
    if angle.ndim > 1:
        angle = angle.ravel()
    if angle.size == 0 or not np.all(np.isfinite(angle)):
        raise ValueError(f"{name} must be a finite angle in degrees (got {value!r})")
    if np.any(angle < 0.0) or np.any(angle >= upper):
        bad = angle[(angle < 0.0) | (angle >= upper)].flat[0]
        raise ValueError(
            f"{name} must be an angle in degrees in [0, {upper:g}) (got {float(bad)!r})"
        )
    return angle


def positive(value, name):
    """Return ``value`` as a float, checked to be finite and > 0.

    Examples
    --------
    >>> positive(2, "rate")
    2.0
    >>> positive(0.0, "rate")
    Traceback (most recent call last):
    ...
    ValueError: rate must be a positive number (got 0.0)
    >>> positive("fast", "rate")
    Traceback (most recent call last):
    ...
    ValueError: rate must be a positive number (got 'fast')
    """
    number = _floats(value, name, "a positive number")
    if number.ndim or not np.isfinite(number) or number <= 0.0:
        raise ValueError(f"{name} must be a positive number (got {value!r})")
    return float(number)


def _floats(value, name, what):
    """``value`` as a float array; a ValueError saying it must be ``what`` if it is not numbers."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what} (got {value!r})") from None
