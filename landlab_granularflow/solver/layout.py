"""The layout of per-node data: staggered node tables, and the cells looped nodes copy.

Every per-node array of the solver and of the terrain is a row of nodes in
the raster's flat node order (row 0 first); this module allocates tables of
such rows and pairs each looped (periodic) perimeter node with the cell it
stands for.
"""

import numpy as np

from ._kernels import LOOPED

#: Bytes by which the rows of a :func:`node_table` are staggered within a
#: 4 KiB page: nine cache lines, so that up to 64 rows start on distinct
#: sets of a cache indexed by the address within a page.
ROW_STAGGER = 9 * 64


def node_table(n_rows, n_nodes, dtype):
    """A table of ``n_rows`` per-node arrays whose rows do not evict one another.

    The kernels read several rows of a table at the same node at once. If a
    row's length in bytes is a multiple of 4 KiB (16 million nodes in double
    precision, a 4000 x 4000 raster), the same node of every row falls on
    the same set of each cache, and the rows evict one another: the sweep of
    a flow on a 4000 x 4000 raster took 1.45 times as long as that of the
    same flow on a 250 x 250 one. The rows are therefore padded to a length
    of :data:`ROW_STAGGER` bytes more than a multiple of 4 KiB.

    Parameters
    ----------
    n_rows : int
        Number of per-node arrays.
    n_nodes : int
        Number of nodes.
    dtype : numpy dtype
        Type of the entries.

    Returns
    -------
    ndarray, shape (n_rows, m)
        Zeros, C-contiguous, ``m >= n_nodes``. Kernels take the table whole
        and index the first ``n_nodes`` entries of a row only; a row's nodes
        are ``table[row, :n_nodes]``. The pages of zeros are allocated when
        first written, so rows written only near a flow cost little memory.

    Examples
    --------
    >>> table = node_table(3, 512, np.float64)
    >>> table.shape, table.strides[0] % 4096
    ((3, 584), 576)
    >>> node_table(3, 512, np.float32).strides[0] % 4096
    576
    """
    itemsize = np.dtype(dtype).itemsize
    page_items = 4096 // itemsize
    offset = ROW_STAGGER // itemsize
    length = n_nodes + (offset - n_nodes) % page_items
    return np.zeros((n_rows, length), dtype=dtype)


def looped_partners(kind):
    """Looped boundary nodes and the cells whose state they copy.

    A looped node in the first (last) column stands for the node in the last
    (first) interior column of its row; likewise for rows.
    """
    n_rows, n_cols = kind.shape
    rows, cols = np.nonzero(kind == LOOPED)
    partner_rows = np.where(rows == 0, n_rows - 2, np.where(rows == n_rows - 1, 1, rows))
    partner_cols = np.where(cols == 0, n_cols - 2, np.where(cols == n_cols - 1, 1, cols))
    ghosts = (rows * n_cols + cols).astype(np.intp)
    partners = (partner_rows * n_cols + partner_cols).astype(np.intp)
    return ghosts, partners
