"""Geometry of the bed: slopes, metric, curvature and face gravity.

Computed once per change of the DEM (or of the node statuses) with numpy and
handed to the solver as plain arrays.

Two geometries share one set of arrays, so the solver never branches on the
mode:

* **DEM mode** (``dem_terrain``) is the metric-consistent *form B* on a
  horizontal raster: state is the vertical thickness ``H`` and the horizontal
  components ``u`` of the bed-tangent velocity; gravity and pressure forces
  are projected with the inverse surface metric ``G^-1 = I - c^2 s s^T``, a
  kinematic metric term ``-c^2 (u.Hess(b).u) H s`` keeps the mass on the bed,
  and the basal normal load is ``c (g + f_c kappa)_+`` (Hergarten & Robl
  2015 use the same variables).
* **Reference-plane mode** (``reference_plane_terrain``) is the
  Savage-Hutter form: the grid lies in a plane inclined at ``theta`` whose
  x axis points down-slope, ``b`` is a small bed above that plane, gravity
  has a driving part ``g sin(theta)`` along +x and a normal part
  ``g cos(theta)``.

Walls (closed nodes) never enter a difference, so their elevations are
harmless; open boundary nodes do, which is why
:func:`~landlab_granularflow.io.read_dem` gives open NoData cells
elevations that continue the terrain.
"""

from dataclasses import dataclass

import numpy as np
from landlab import NodeStatus

from .solver import kernels
from .solver.layout import looped_partners
from .solver.layout import node_table


@dataclass(frozen=True)
class Terrain:
    """Node and face geometry in the solver's flat layout.

    Attributes
    ----------
    table : ndarray of float, shape (14, m)
        Node quantities, rows named by the constants of
        :mod:`landlab_granularflow.solver._kernels`: driving gravity per unit
        thickness before projection (m/s^2), inverse metric, metric-term
        direction ``c^2 s``, bed Hessian (1/m), normal gravity (m/s^2),
        cosine of the bed slope, and the bed slope that 3-D speeds are
        measured with (``grad b``, no steeper than a node's gentler facet, see
        :func:`_speed_slope`). A
        :func:`~landlab_granularflow.solver.layout.node_table`: the first
        ``n_nodes`` entries of a row are the nodes' (:attr:`rows`), the
        others padding.
    face_gravity_x, face_gravity_y : ndarray of float, shape (n_nodes,)
        Pressure coefficient ``g c_f^2`` (DEM) or ``g cos(theta)`` on x- and
        y-faces, m/s^2.
    face_nu_x, face_nu_y : ndarray of float, shape (n_nodes,)
        Wave-speed metric factor ``1 - c_f^2 s_n^2`` on x- and y-faces.
    bed : ndarray of float, shape (n_nodes,)
        Bed elevation used by the hydrostatic reconstruction, m.
    """

    table: np.ndarray
    face_gravity_x: np.ndarray
    face_gravity_y: np.ndarray
    face_nu_x: np.ndarray
    face_nu_y: np.ndarray
    bed: np.ndarray

    @property
    def rows(self):
        """The nodes' entries of :attr:`table`, shape ``(14, n_nodes)`` (a view)."""
        return self.table[:, : self.bed.size]

    @property
    def cosine(self):
        """Cosine of the bed slope at nodes (1 in reference-plane mode)."""
        return self.rows[kernels.COSINE]


def node_kinds(grid):
    """The solver's node kinds of a raster grid's node statuses, shape ``grid.shape``.

    Core nodes are evolved, closed nodes walls, looped nodes periodic, and
    every other status (fixed value, fixed gradient) an open boundary.

    Examples
    --------
    >>> from landlab import RasterModelGrid
    >>> grid = RasterModelGrid((3, 4))
    >>> grid.status_at_node[0] = grid.BC_NODE_IS_CLOSED
    >>> node_kinds(grid)[:2].tolist()
    [[2, 1, 1, 1], [1, 0, 0, 1]]
    """
    status = grid.status_at_node
    kind = np.full(status.shape, kernels.OPEN, dtype=np.int8)
    kind[status == NodeStatus.CORE] = kernels.ACTIVE
    kind[status == NodeStatus.CLOSED] = kernels.WALL
    kind[status == NodeStatus.LOOPED] = kernels.LOOPED
    return kind.reshape(grid.shape)


def periodic_bed(elevation, kind):
    """``elevation`` with each looped node given the bed of the cell it stands for.

    Returns the array itself where there is no looped node, else a copy.
    """
    ghosts, partners = looped_partners(kind)
    if not ghosts.size:
        return elevation
    bed = elevation.copy()
    bed.flat[ghosts] = bed.flat[partners]
    return bed


def _padded(values, usable):
    """Copy of a 2-D array with unusable nodes and a one-node rim set to NaN."""
    out = np.full((values.shape[0] + 2, values.shape[1] + 2), np.nan)
    out[1:-1, 1:-1] = np.where(usable, values, np.nan)
    return out


def _differences(padded, axis, spacing):
    """Backward, central and forward differences of each node along ``axis``
    (NaN where a neighbour is missing)."""
    inner = padded[1:-1, 1:-1]
    if axis == 1:
        low, high = padded[1:-1, :-2], padded[1:-1, 2:]
    else:
        low, high = padded[:-2, 1:-1], padded[2:, 1:-1]
    return (inner - low) / spacing, (high - low) / (2.0 * spacing), (high - inner) / spacing


def _first_derivative(padded, axis, spacing):
    """Central difference, one-sided where a neighbour is NaN, else 0."""
    backward, central, forward = _differences(padded, axis, spacing)
    out = np.where(np.isnan(central), np.where(np.isnan(forward), backward, forward), central)
    return np.nan_to_num(out, nan=0.0)


def _speed_slope(central, padded, axis, spacing):
    """Slope along ``axis`` that the 3-D speed of a node is measured with.

    The slope ``central`` (:func:`_first_derivative` along ``axis``,
    computed once by the caller), but no steeper than the gentler of the
    node's two facets (the one-sided differences) where both fall the same
    way. At a break of slope sharper than the cell, such as the edge or the
    foot of a rock step, the central difference averages a steep face and a
    bench; the node's material lies on one of them, and measured with the
    central slope, material moving along the bench would be given the
    vertical speed of the face. On a plane the three differences agree.
    """
    backward, _, forward = _differences(padded, axis, spacing)
    gentler = np.minimum(np.abs(forward), np.abs(backward))
    same_way = forward * backward > 0.0
    clipped = np.sign(central) * np.minimum(np.abs(central), gentler)
    return np.where(same_way, clipped, central)


def _second_derivatives(padded, dx, dy):
    """Bed Hessian by second differences; zero where a stencil node is missing."""
    c = padded[1:-1, 1:-1]
    b_xx = (padded[1:-1, 2:] - 2.0 * c + padded[1:-1, :-2]) / dx**2
    b_yy = (padded[2:, 1:-1] - 2.0 * c + padded[:-2, 1:-1]) / dy**2
    b_xy = (padded[2:, 2:] - padded[:-2, 2:] - padded[2:, :-2] + padded[:-2, :-2]) / (4.0 * dx * dy)
    return [np.nan_to_num(d, nan=0.0) for d in (b_xx, b_xy, b_yy)]


def _flat(*arrays):
    return [np.ascontiguousarray(a, dtype=float).ravel() for a in arrays]


def dem_terrain(elevation, kind, dx, dy, gravity):
    """Form-B geometry of a DEM on a horizontal raster.

    Parameters
    ----------
    elevation : ndarray of float, shape (n_rows, n_cols)
        Bed elevation ``b``, m.
    kind : ndarray of int, shape (n_rows, n_cols)
        Node kinds (``ACTIVE``, ``OPEN``, ``WALL``); walls are left out of
        every difference.
    dx, dy : float
        Node spacing, m.
    gravity : float
        Gravitational acceleration, m/s^2.

    Returns
    -------
    Terrain

    Examples
    --------
    On a plane of slope 3/4 (36.87 degrees) the cosine is 0.8 everywhere, the
    driving gravity is ``-g s`` and the projected along-slope gravity is
    ``g c^2 tan(theta) = g sin(theta) cos(theta)``:

    >>> import numpy as np
    >>> x = np.tile(np.arange(5.0), (4, 1))
    >>> kind = np.zeros((4, 5), dtype=np.int8)
    >>> t = dem_terrain(-0.75 * x, kind, 1.0, 1.0, 10.0)
    >>> float(t.cosine[0]), float(t.table[0, 7])
    (0.8, 7.5)
    >>> float((t.table[2] * t.table[0])[7])
    4.8
    """
    usable = kind != kernels.WALL
    padded = _padded(elevation, usable)
    s_x = _first_derivative(padded, 1, dx)
    s_y = _first_derivative(padded, 0, dy)
    b_xx, b_xy, b_yy = _second_derivatives(padded, dx, dy)
    cos2 = 1.0 / (1.0 + s_x**2 + s_y**2)

    storage = node_table(kernels.N_TERRAIN_ROWS, elevation.size, np.float64)
    table = storage[:, : elevation.size]
    rows = {
        kernels.GRAVITY_X: -gravity * s_x,
        kernels.GRAVITY_Y: -gravity * s_y,
        kernels.INVERSE_METRIC_XX: 1.0 - cos2 * s_x * s_x,
        kernels.INVERSE_METRIC_XY: -cos2 * s_x * s_y,
        kernels.INVERSE_METRIC_YY: 1.0 - cos2 * s_y * s_y,
        kernels.METRIC_X: cos2 * s_x,
        kernels.METRIC_Y: cos2 * s_y,
        kernels.HESSIAN_XX: b_xx,
        kernels.HESSIAN_XY: b_xy,
        kernels.HESSIAN_YY: b_yy,
        kernels.NORMAL_GRAVITY: gravity * np.sqrt(cos2),
        kernels.COSINE: np.sqrt(cos2),
        kernels.SLOPE_X: _speed_slope(s_x, padded, 1, dx),
        kernels.SLOPE_Y: _speed_slope(s_y, padded, 0, dy),
    }
    for row, values in rows.items():
        table[row] = values.ravel()

    face_x = _face_geometry(elevation, usable, s_y, axis=1, spacing=dx)
    face_y = _face_geometry(elevation, usable, s_x, axis=0, spacing=dy)
    return Terrain(
        storage,
        gravity * face_x[0],
        gravity * face_y[0],
        face_x[1],
        face_y[1],
        *_flat(elevation),
    )


def _face_geometry(elevation, usable, tangential_slope, axis, spacing):
    """``c_f^2`` and ``nu_f = 1 - c_f^2 s_n^2`` on the faces along ``axis``.

    The normal slope is exact along the face, the tangential one the mean of
    the two nodes' central slopes. On a face to a wall the inner node's own
    slopes are used, so that the mirrored pressure there balances the
    pressure on the inner faces. Returned in node layout (face ``i`` lies
    above node ``i``); unused faces hold ``c_f = 1``.
    """
    if axis == 0:
        cos2, nu = _face_geometry(
            elevation.T, usable.T, tangential_slope.T, axis=1, spacing=spacing
        )
        shape = elevation.shape[::-1]
        return _flat(cos2.reshape(shape).T, nu.reshape(shape).T)
    low, high = usable[:, :-1], usable[:, 1:]
    s_n = np.zeros_like(elevation)
    s_t = np.zeros_like(elevation)
    s_n[:, :-1] = np.where(low & high, np.diff(elevation, axis=1) / spacing, 0.0)
    t_low, t_high = tangential_slope[:, :-1], tangential_slope[:, 1:]
    s_t[:, :-1] = np.where(low & high, 0.5 * (t_low + t_high), np.where(low, t_low, t_high))
    cos2 = 1.0 / (1.0 + s_n**2 + s_t**2)
    return _flat(cos2, 1.0 - cos2 * s_n**2)


def reference_plane_terrain(bed, kind, dx, dy, gravity, slope, well_balanced):
    """Geometry of the reference-plane (Savage-Hutter) mode.

    Parameters
    ----------
    bed : ndarray of float, shape (n_rows, n_cols)
        Small bed elevation ``b`` above the inclined plane, m.
    kind : ndarray of int, shape (n_rows, n_cols)
        Node kinds.
    dx, dy : float
        Node spacing along the plane, m.
    gravity : float
        Gravitational acceleration, m/s^2.
    slope : float
        Inclination ``theta`` of the plane, degrees; x points down-slope.
    well_balanced : bool
        If True the bed enters through the hydrostatic reconstruction of the
        fluxes instead of a node source.

    Returns
    -------
    Terrain

    Examples
    --------
    >>> import numpy as np
    >>> kind = np.zeros((3, 4), dtype=np.int8)
    >>> t = reference_plane_terrain(np.zeros((3, 4)), kind, 1.0, 1.0, 10.0, 30.0, False)
    >>> round(float(t.table[0, 5]), 12), round(float(t.table[10, 5]), 6)
    (5.0, 8.660254)
    """
    theta = np.radians(slope)
    g_normal = gravity * np.cos(theta)
    n = bed.size
    storage = node_table(kernels.N_TERRAIN_ROWS, n, np.float64)
    table = storage[:, :n]
    table[kernels.GRAVITY_X] = gravity * np.sin(theta)
    if not well_balanced:
        padded = _padded(bed, kind != kernels.WALL)
        table[kernels.GRAVITY_X] -= g_normal * _first_derivative(padded, 1, dx).ravel()
        table[kernels.GRAVITY_Y] -= g_normal * _first_derivative(padded, 0, dy).ravel()
    table[kernels.INVERSE_METRIC_XX] = 1.0
    table[kernels.INVERSE_METRIC_YY] = 1.0
    table[kernels.NORMAL_GRAVITY] = g_normal
    table[kernels.COSINE] = 1.0
    return Terrain(
        storage,
        np.full(n, g_normal),
        np.full(n, g_normal),
        np.ones(n),
        np.ones(n),
        *_flat(bed),
    )
