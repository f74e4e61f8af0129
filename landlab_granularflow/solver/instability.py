"""The error a run stops with when its state is not finite or runs away, and where it failed."""

import numpy as np


class NumericalInstabilityError(RuntimeError):
    """The state became non-finite or ran away; the message says when, where and what.

    Attributes
    ----------
    time : float
        Time of the state that failed, s.
    node : int
        The node where it failed first (a non-finite value, else the
        fastest wave).
    """

    def __init__(self, message, time, node):
        super().__init__(message)
        self.time = time
        self.node = node


def instability_error(time, thickness, u, v, n_cols, cause):
    """The error for a state that is not finite or runs away, with where and what.

    Parameters
    ----------
    time : float
        Time of the state, s.
    thickness, u, v : ndarray of float, shape (n_nodes,)
        Vertical thickness (m) and velocities (m/s) of the state.
    n_cols : int
        Columns of the raster, for the row and column of the node.
    cause : str
        What went wrong, said where every value of the state is finite;
        the node named is then the fastest.

    Returns
    -------
    NumericalInstabilityError

    Examples
    --------
    >>> error = instability_error(2.0, np.ones(4), np.array([0.0, 3.0, 1.0, 0.0]),
    ...                           np.zeros(4), 2, "a wave speed of 5 m/s")
    >>> error.node
    1
    >>> print(error)
    numerical instability at t = 2 s: a wave speed of 5 m/s at node 1 (row 0, column 1): ...
    """
    state = np.stack([thickness, u, v])
    broken = ~np.all(np.isfinite(state), axis=0)
    if np.any(broken):
        node = int(np.flatnonzero(broken)[0])
        what = "a non-finite state"
    else:
        node = int(np.argmax(np.hypot(u, v)))
        what = cause
    row, col = divmod(node, n_cols)
    h, u, v = (float(a[node]) for a in state)
    return NumericalInstabilityError(
        f"numerical instability at t = {time:.6g} s: {what} at node {node} (row {row}, "
        f"column {col}): H = {h:.6g} m, u = {u:.6g} m/s, v = {v:.6g} m/s",
        time,
        node,
    )
