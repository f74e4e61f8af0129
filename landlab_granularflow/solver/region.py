"""The active region: the tiles of the raster that a step has to visit.

An avalanche covers a small part of a DEM at any moment, so the solver
advances only *tiles* near material. A tile is a band of rows of the sweep
(see :func:`._kernels.sweep`) and a span of columns ``[lo, hi)`` shared by
the band's rows: the columns of every node holding material (``H > 0``) in
the band's rows or within :data:`HALO` rows of them, widened by
:data:`HALO` columns on each side.

Why that is exact, not an approximation: a stage moves material only
across faces with material on at least one side (a dry node next to dry
nodes reconstructs zero on both sides of its faces), so the wet set grows by
at most one node per stage, two per SSP-RK2 step. A halo of two therefore
holds everything a step can wet, and the faces between the region and the
rest have dry nodes on both sides in both stages: they carry exactly the
zero flux a sweep of the whole raster would give them (a halo of one fails
``tests/test_active_region.py``). Outside the region every array that
the kernels read at neighbours holds the dry state (zeros): nodes are
cleared when they leave it. The results are those of a whole-raster sweep,
and the work grows with the flowing area, not the DEM.

The region is found again before every step by scanning only the previous
region, which contains everything the last step can have wetted, so
finding it costs no more than the step itself.

Kernels that work node by node take the region as *segments*: an array of
``(start, stop)`` node ranges, one per interior row of each tile.
"""

import numba as nb
import numpy as np

#: Rows and columns of dry nodes kept around the material.
HALO = 2

_PAR = {"cache": True, "nogil": True, "parallel": True}


@nb.njit(inline="always", cache=True, nogil=True)
def segment_bounds(segments, k):
    """Node range ``(start, stop)`` of segment ``k``, as unsigned integers.

    Unsigned loop indices let numba skip its wrap-around test for negative
    indices, so that loops over a segment vectorise.
    """
    return np.uintp(segments[k, 0]), np.uintp(segments[k, 1])


def every_node(n_nodes):
    """Segments that cover ``n_nodes`` nodes: one range, ``[0, n_nodes)``.

    Examples
    --------
    >>> every_node(12)
    array([[ 0, 12]])
    """
    return np.array([[0, n_nodes]], dtype=np.intp)


@nb.njit(**_PAR)
def fill_segments(values, value, segments):
    """Set ``values`` to ``value`` on the nodes of ``segments``.

    Examples
    --------
    >>> values = np.zeros(6)
    >>> fill_segments(values, 2.0, np.array([[1, 3], [4, 5]]))
    >>> values
    array([0., 2., 2., 0., 2., 0.])
    """
    for k in nb.prange(segments.shape[0]):
        start, stop = segment_bounds(segments, k)
        for i in range(start, stop):
            values[i] = value


class ActiveRegion:
    """The tiles of a raster near material, kept up to date step by step.

    Parameters
    ----------
    shape : tuple of int
        ``(n_rows, n_cols)`` of the raster.
    band_rows : int
        Rows per tile (the sweep's band height).
    track : bool, optional
        If False the region is every interior node, always (a whole-raster
        sweep, for checks and comparisons).

    Examples
    --------
    One wet node in the middle of a 40 x 30 raster, tiles of 16 rows: the
    tiles of rows 0-15 and 16-31 hold it or its halo, each spanning columns
    13 to 17 (the node's column 15, two on either side):

    >>> thickness = np.zeros(40 * 30)
    >>> thickness[17 * 30 + 15] = 1.0
    >>> region = ActiveRegion((40, 30), 16)
    >>> region.find(thickness, np.zeros((1, 40 * 30)))
    >>> region.bands
    array([0, 1])
    >>> region.spans[region.bands]
    array([[13, 18],
           [13, 18]])
    >>> region.segments[[0, -1]]
    array([[ 43,  48],
           [943, 948]])
    """

    def __init__(self, shape, band_rows, *, track=True):
        self._n_rows, self._n_cols = shape
        self._band_rows = band_rows
        n_bands = -(-self._n_rows // band_rows)
        self._track = track
        self.spans = np.zeros((n_bands, 2), dtype=np.intp)
        self._new_spans = np.zeros_like(self.spans)
        self._bands = np.zeros(n_bands, dtype=np.intp)
        self._n_active = 0
        self._segments = np.zeros((self._n_rows, 2), dtype=np.intp)
        self._n_segments = 0
        # Columns [lo, hi) holding material, per row; empty outside the region.
        self._row_wet = np.zeros((self._n_rows, 2), dtype=np.intp)
        self._row_wet[:, 0] = self._n_cols
        # Union of the tiles since the last call of take_touched.
        self._touched = np.zeros_like(self.spans)
        self._touched_segments = np.zeros_like(self._segments)
        self._touched_bands = np.zeros_like(self._bands)
        self._cover_everything()

    @property
    def bands(self):
        """Indices of the tiles' bands (a view)."""
        return self._bands[: self._n_active]

    @property
    def segments(self):
        """``(start, stop)`` node ranges of the region, one per row (a view)."""
        return self._segments[: self._n_segments]

    @property
    def n_nodes(self):
        """Number of nodes in the region."""
        segments = self.segments
        return int(np.sum(segments[:, 1] - segments[:, 0]))

    def set_tracking(self, track):
        """Follow the material (True) or cover every interior node (False)."""
        self._track = bool(track)
        if not self._track:
            self._cover_everything()

    def take_touched(self):
        """Segments of every node the region held since the last call.

        Nodes outside them kept their state all that time. Starts a new
        record (holding the current region).
        """
        _, n_segments = _index_tiles(
            self._touched, self._n_rows, self._n_cols, self._band_rows,
            self._touched_bands, self._touched_segments,
        )  # fmt: skip
        self._touched[:] = self.spans
        return self._touched_segments[:n_segments]

    def find(self, thickness, cleared, *, everywhere=False):
        """Find the region of ``thickness``; clear what leaves it.

        Parameters
        ----------
        thickness : ndarray of float, shape (n_nodes,)
            Material thickness; nodes with ``thickness > 0`` are wet.
        cleared : ndarray of float, shape (n_arrays, n_nodes)
            Arrays set to zero at the nodes that leave the region.
        everywhere : bool, optional
            Scan every node rather than the previous region (after the state
            was set from outside).
        """
        if not self._track:
            return
        if everywhere:
            self._cover_everything()
        _scan_wet_columns(
            thickness, self._n_cols, self._band_rows, self.spans, self.bands, self._row_wet
        )
        _band_spans(self._row_wet, self._band_rows, self._n_cols, HALO, self._new_spans)
        _clear_leaving(
            self._n_rows, self._n_cols, self._band_rows, self.spans, self._new_spans,
            self.bands, cleared,
        )  # fmt: skip
        self.spans[:] = self._new_spans
        self._index()

    def _cover_everything(self):
        self.spans[:, 0] = 1
        self.spans[:, 1] = self._n_cols - 1
        self._index()

    def _index(self):
        self._n_active, self._n_segments = _index_tiles(
            self.spans, self._n_rows, self._n_cols, self._band_rows, self._bands, self._segments
        )
        _widen(self._touched, self.spans)



@nb.njit(**_PAR)
def _scan_wet_columns(thickness, n_cols, band_rows, spans, bands, row_wet):
    """Columns ``[lo, hi)`` of the wet nodes of each row of the tiles.

    A row without wet nodes gets ``(n_cols, 0)``; rows outside the tiles
    are not visited and keep what they hold, which is empty.
    """
    n_rows = row_wet.shape[0]
    for k in nb.prange(bands.size):
        band = bands[k]
        lo_col, hi_col = spans[band, 0], spans[band, 1]
        for row in range(band * band_rows, min((band + 1) * band_rows, n_rows)):
            lo = n_cols
            hi = 0
            start = row * n_cols
            for col in range(lo_col, hi_col):
                if thickness[start + col] > 0.0:
                    lo = min(lo, col)
                    hi = col + 1
            row_wet[row, 0] = lo
            row_wet[row, 1] = hi


@nb.njit(cache=True, nogil=True)
def _band_spans(row_wet, band_rows, n_cols, halo, spans):
    """Span of each band: the wet columns of its rows and ``halo`` rows
    around, widened by ``halo`` and kept inside the interior columns;
    ``(0, 0)`` where there are none."""
    n_rows = row_wet.shape[0]
    for band in range(spans.shape[0]):
        lo = n_cols
        hi = 0
        first = max(band * band_rows - halo, 0)
        last = min((band + 1) * band_rows + halo, n_rows)
        for row in range(first, last):
            lo = min(lo, row_wet[row, 0])
            hi = max(hi, row_wet[row, 1])
        wet = lo < hi
        lo = max(lo - halo, 1)
        hi = min(hi + halo, n_cols - 1)
        spans[band, 0] = lo if wet else 0
        spans[band, 1] = hi if wet else 0


@nb.njit(**_PAR)
def _clear_leaving(n_rows, n_cols, band_rows, old_spans, new_spans, bands, cleared):
    """Zero the nodes of the old tiles ``bands`` that the new spans leave out."""
    for k in nb.prange(bands.size):
        band = bands[k]
        lo, hi = new_spans[band, 0], new_spans[band, 1]
        for row in range(band * band_rows, min((band + 1) * band_rows, n_rows)):
            start = row * n_cols
            for col in range(old_spans[band, 0], old_spans[band, 1]):
                if col < lo or col >= hi:
                    i = start + col
                    for a in range(cleared.shape[0]):
                        cleared[a, i] = 0.0


@nb.njit(cache=True, nogil=True)
def _index_tiles(spans, n_rows, n_cols, band_rows, bands, segments):
    """List the non-empty bands and the segments of their interior rows."""
    n_active = 0
    n_segments = 0
    for band in range(spans.shape[0]):
        lo, hi = spans[band, 0], spans[band, 1]
        if lo >= hi:
            continue
        bands[n_active] = band
        n_active += 1
        for row in range(max(band * band_rows, 1), min((band + 1) * band_rows, n_rows - 1)):
            segments[n_segments, 0] = row * n_cols + lo
            segments[n_segments, 1] = row * n_cols + hi
            n_segments += 1
    return n_active, n_segments


@nb.njit(cache=True, nogil=True)
def _widen(spans, other):
    """Widen each band's span in ``spans`` to hold its span in ``other``."""
    for band in range(spans.shape[0]):
        lo, hi = other[band, 0], other[band, 1]
        if lo >= hi:
            continue
        if spans[band, 0] >= spans[band, 1]:
            spans[band, 0], spans[band, 1] = lo, hi
        else:
            spans[band, 0] = min(spans[band, 0], lo)
            spans[band, 1] = max(spans[band, 1], hi)
