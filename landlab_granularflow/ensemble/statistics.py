"""Statistics of an ensemble dataset: exceedance probabilities, arrival and runout quantiles."""

from typing import NamedTuple

import numpy as np
import xarray as xr


def succeeded(ds):
    """Boolean array over ``member``: the members that did not fail."""
    if "failed" not in ds:
        return np.ones(ds.sizes["member"], dtype=bool)
    return ~ds["failed"].values.astype(bool)


def exceedance_probability(ds, variable, threshold):
    """Probability that a map exceeds a threshold, over the members that succeeded.

    Parameters
    ----------
    ds : xarray.Dataset
        An ensemble dataset.
    variable : str
        A map with dimensions ``(member, y, x)``: ``"max_depth"`` (m),
        ``"max_pressure"`` (Pa), ``"max_speed"`` (m/s) ...
    threshold : float or sequence of float
        ``h*``, ``p*`` ...: in the variable's units.

    Returns
    -------
    xarray.DataArray
        ``(y, x)`` for one threshold, ``(threshold, y, x)`` for several: at
        each node the fraction of the succeeded members whose value is
        strictly greater than the threshold (NaN, such as a failed member's
        map or a never-reached arrival time, is not greater). All NaN if no
        member succeeded.

    Examples
    --------
    >>> ds = xr.Dataset({"max_depth": (("member", "y", "x"),
    ...                                [[[0.0, 1.0, 2.0]], [[0.0, 0.2, 3.0]]])})
    >>> exceedance_probability(ds, "max_depth", 0.5).values.tolist()
    [[0.0, 0.5, 1.0]]
    """
    values = _member_maps(ds, variable)
    thresholds = np.asarray(threshold, dtype=float)
    if thresholds.ndim > 1 or not np.all(np.isfinite(thresholds)):
        raise ValueError(f"threshold must be a finite number or a list of them (got {threshold!r})")
    ok = succeeded(ds)
    levels = xr.DataArray(np.atleast_1d(thresholds), dims="threshold")
    count = int(ok.sum())
    exceeded = (values.isel(member=ok) > levels).sum("member")
    probability = exceeded / count if count else xr.full_like(exceeded, np.nan, dtype=float)
    probability = probability.astype(float).transpose("threshold", "y", "x")
    units = values.attrs.get("units", "1")
    probability = probability.assign_coords(
        threshold=(
            "threshold",
            levels.values,
            {"units": units, "long_name": f"{variable} threshold"},
        )
    )
    probability.attrs = {
        "units": "1",
        "long_name": f"Probability that {variable} exceeds the threshold",
        "members_used": count,
        "comment": "fraction of the members that succeeded whose value is strictly greater",
    }
    return probability.isel(threshold=0) if thresholds.ndim == 0 else probability


def arrival_time_quantiles(ds, quantiles=(0.1, 0.5, 0.9)):
    """Quantiles of the arrival time at each node, over the members that succeeded.

    A member that never arrives at a node counts as arriving at +infinity.
    The ``q`` quantile is the earliest time by which at least a fraction
    ``q`` of the members have arrived (NumPy's ``inverted_cdf``), NaN where
    fewer than that fraction ever arrive.

    Parameters
    ----------
    ds : xarray.Dataset
        An ensemble dataset with ``arrival_time`` (s).
    quantiles : float or sequence of float, optional
        In [0, 1].

    Returns
    -------
    xarray.DataArray
        ``(y, x)`` for one quantile, ``(quantile, y, x)`` for several, s.

    Examples
    --------
    >>> nan = float("nan")
    >>> ds = xr.Dataset({"arrival_time": (("member", "y", "x"),
    ...                  [[[1.0, 5.0, nan]], [[2.0, nan, nan]], [[3.0, nan, 4.0]],
    ...                   [[4.0, nan, nan]]])})
    >>> arrival_time_quantiles(ds, [0.25, 0.5]).values.tolist()
    [[[1.0, 5.0, 4.0]], [[2.0, nan, nan]]]
    """
    values = _member_maps(ds, "arrival_time")
    levels = _checked_quantiles(quantiles)
    ok = succeeded(ds)
    data = values.values[ok]
    if data.shape[0]:
        data = np.where(np.isnan(data), np.inf, data)
        result = np.quantile(data, np.atleast_1d(levels), axis=0, method="inverted_cdf")
        result[np.isinf(result)] = np.nan
    else:
        result = np.full((np.atleast_1d(levels).size, *data.shape[1:]), np.nan)
    out = xr.DataArray(
        result,
        dims=("quantile", *values.dims[1:]),
        coords={
            "quantile": (
                "quantile",
                np.atleast_1d(levels),
                {"units": "1", "long_name": "Quantile"},
            ),
            **{name: values[name] for name in values.dims[1:] if name in values.coords},
        },
        attrs={
            "units": values.attrs.get("units", "s"),
            "long_name": "Quantile of the arrival time over the ensemble",
            "members_used": int(ok.sum()),
            "comment": "members that never arrive count as arriving at +infinity; NaN where "
            "fewer than that fraction of the members arrive",
        },
    )
    return out.isel(quantile=0) if np.ndim(levels) == 0 else out


class RunoutDistribution(NamedTuple):
    """The runout lengths of an ensemble: values and quantiles, m."""

    #: Runout length of every member that succeeded, ascending, along ``member``.
    values: xr.DataArray
    #: Quantiles, along ``runout_quantile``.
    quantiles: xr.DataArray


def runout_distribution(ds, quantiles=(0.05, 0.5, 0.95)):
    """The runout lengths of the members that succeeded and their quantiles.

    Quantiles interpolate linearly between the sorted values (NumPy's
    default method); they are NaN if no member succeeded.

    Examples
    --------
    >>> ds = xr.Dataset({"runout_length": ("member", [30.0, 10.0, 20.0, 99.0]),
    ...                  "failed": ("member", [False, False, False, True])})
    >>> runout = runout_distribution(ds, [0.0, 0.5, 0.75])
    >>> runout.values.values.tolist(), runout.quantiles.values.tolist()
    ([10.0, 20.0, 30.0], [10.0, 20.0, 25.0])
    """
    levels = np.atleast_1d(_checked_quantiles(quantiles))
    values = ds["runout_length"].isel(member=succeeded(ds))
    values = values.isel(member=np.argsort(values.values, kind="stable"))
    data = values.values
    result = np.quantile(data, levels) if data.size else np.full(levels.size, np.nan)
    attrs = {**ds["runout_length"].attrs, "members_used": int(data.size)}
    quantile_coord = ("runout_quantile", levels, {"units": "1", "long_name": "Quantile"})
    return RunoutDistribution(
        values=values,
        quantiles=xr.DataArray(
            result,
            dims="runout_quantile",
            coords={"runout_quantile": quantile_coord},
            attrs={**attrs, "long_name": "Quantile of the runout length over the ensemble"},
        ),
    )


def add_statistics(
    ds,
    *,
    depth_thresholds=(0.1, 0.5, 1.0),
    pressure_thresholds=(1e4, 1e5, 1e6),
    arrival_quantiles=(0.1, 0.5, 0.9),
    runout_quantiles=(0.05, 0.5, 0.95),
):
    """The dataset with its exceedance maps, arrival-time and runout quantiles added.

    Adds ``max_depth_exceedance`` ``(max_depth_threshold, y, x)``,
    ``max_pressure_exceedance`` ``(max_pressure_threshold, y, x)``,
    ``arrival_time_quantile`` ``(arrival_quantile, y, x)`` and
    ``runout_length_quantile`` ``(runout_quantile,)``: see
    :func:`exceedance_probability`, :func:`arrival_time_quantiles` and
    :func:`runout_distribution`. Thresholds are in m (``h*``) and Pa
    (``p*``). An empty list leaves a statistic out, as does a missing map.
    """
    ds = ds.copy()
    for variable, thresholds in (("max_depth", depth_thresholds),
                                 ("max_pressure", pressure_thresholds)):  # fmt: skip
        if variable in ds and len(thresholds):
            probability = exceedance_probability(ds, variable, list(thresholds))
            ds[f"{variable}_exceedance"] = probability.rename(threshold=f"{variable}_threshold")
    if "arrival_time" in ds and len(arrival_quantiles):
        quantile = arrival_time_quantiles(ds, list(arrival_quantiles))
        ds["arrival_time_quantile"] = quantile.rename(quantile="arrival_quantile")
    if len(runout_quantiles):
        ds["runout_length_quantile"] = runout_distribution(ds, list(runout_quantiles)).quantiles
    return ds


def _member_maps(ds, variable):
    if variable not in ds or ds[variable].dims != ("member", "y", "x"):
        maps = [n for n, v in ds.data_vars.items() if v.dims == ("member", "y", "x")]
        raise ValueError(f"variable must be a map of the members, one of {maps} (got {variable!r})")
    return ds[variable]


def _checked_quantiles(quantiles):
    levels = np.asarray(quantiles, dtype=float)
    if levels.ndim > 1 or levels.size == 0 or not np.all((levels >= 0.0) & (levels <= 1.0)):
        raise ValueError(f"quantiles must be numbers in [0, 1] (got {quantiles!r})")
    return levels
