"""Releases of the soil that Landlab's ``LandslideProbability`` predicts to fail."""

from .placement import release_where

#: Fields read by :func:`release_from_landslide_probability`.
PROBABILITY_FIELD = "landslide__probability_of_failure"
SOIL_THICKNESS_FIELD = "soil__thickness"


def release_from_landslide_probability(
    grid,
    *,
    threshold=0.5,
    thickness=SOIL_THICKNESS_FIELD,
    thickness_is="bed_normal",
    add=False,
    reference_slope=None,
):
    """Release the soil where Landlab's ``LandslideProbability`` predicts failure.

    Nodes whose ``landslide__probability_of_failure`` (written by
    :meth:`landlab.components.LandslideProbability.calculate_landslide_probability`)
    is at least ``threshold`` release their soil.

    The soil thickness is taken as **bed-normal** by default:
    ``LandslideProbability`` documents ``soil__thickness`` only as "soil depth
    to restrictive layer", but its infinite-slope factor of safety,
    ``C / (h_s rho g sin(theta)) + cos(theta) tan(phi) (1 - 0.5 w) / sin(theta)``,
    is the standard form (Pack et al. 1998, SINMAP) in which ``h_s`` is the
    thickness perpendicular to the slope. Pass ``thickness_is="vertical"``
    for soil thicknesses measured vertically.

    Parameters
    ----------
    grid : RasterModelGrid
        Grid with ``topographic__elevation`` (m) and
        ``landslide__probability_of_failure``.
    threshold : float, optional
        Smallest probability of failure that releases, in (0, 1].
    thickness : float, str or array_like of float, optional
        Released thickness, m; by default the ``soil__thickness`` field.
    thickness_is, add, reference_slope
        See :func:`place_release` (``thickness_is`` defaults to ``"bed_normal"``).

    Returns
    -------
    float
        Volume of the failed soil, m^3 (0.0 if no node reaches the threshold).

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4), xy_spacing=10.0)
    >>> _ = grid.add_zeros("topographic__elevation", at="node")
    >>> _ = grid.add_full("soil__thickness", 1.2, at="node")
    >>> _ = grid.add_field("landslide__probability_of_failure", grid.x_of_node / 30.0, at="node")
    >>> release_from_landslide_probability(grid, threshold=0.6)  # the node at x = 20 m
    120.0
    """
    threshold = float(threshold)
    if not 0.0 < threshold <= 1.0:
        raise ValueError(f"threshold must be a probability in (0, 1] (got {threshold!r})")
    if PROBABILITY_FIELD not in grid.at_node:
        raise ValueError(
            f"the grid has no at-node field {PROBABILITY_FIELD!r}; run "
            "LandslideProbability(grid).calculate_landslide_probability() first"
        )
    failing = grid.at_node[PROBABILITY_FIELD] >= threshold
    return release_where(grid, failing, thickness, thickness_is, add, reference_slope)
