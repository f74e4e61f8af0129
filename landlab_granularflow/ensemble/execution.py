"""Running the members of an ensemble: one member, all in this process, or on Dask."""

import logging
import math
import time
import uuid

import numpy as np

from .. import runner
from ..driver import advance
from ..driver import output_times
from ..io.schema import HAZARD_VARIABLES
from .dataset import SUMMARY_VARIABLES
from .dataset import base_dataset
from .dataset import combine

#: Maps each member returns, (y, x): the hazard maps and the final deposit.
MEMBER_MAPS = (*HAZARD_VARIABLES, "final_depth")
#: Environment of the workers of the LocalCluster that :func:`run_ensemble` starts. A
#: worker may import numba before it applies these, so :func:`run_member` also sets
#: the numba threads itself (``numba.set_num_threads(1)`` during the run).
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}

_DASK_MISSING = (
    'running an ensemble on Dask needs the "dask" extra: '
    'pip install "landlab-granularflow[dask]" (or run it with run_serial / workers = 0)'
)


def run_member(member, *, maps=MEMBER_MAPS, numba_threads=1):
    """Run one member; return its maps and summary, or what went wrong.

    The run steps like :func:`landlab_granularflow.runner.run` (chunks that
    end on the output times, stopping at rest if the configuration says so)
    but records nothing, so a worker holds only the grid of the run.

    Parameters
    ----------
    member : Member
        The member.
    maps : sequence of str, optional
        Maps to return (from :data:`MEMBER_MAPS`).
    numba_threads : int or None, optional
        Threads of the numba kernels during the run (restored after); None
        leaves them as they are.

    Returns
    -------
    dict
        ``index``, and either ``maps`` (name to a ``(rows, columns)`` array,
        row 0 south) and ``summary`` (the scalars of
        :func:`~landlab_granularflow.runner.summarize` with ``at_rest``,
        ``came_to_rest``, ``end_reason`` and ``wall_time``), or ``error``
        (``"ExceptionType: message"``) if the run raised.

    Examples
    --------
    >>> from landlab_granularflow.demo import DEMO_CONFIG
    >>> from landlab_granularflow.ensemble.members import Ensemble
    >>> config = runner.load_config(DEMO_CONFIG, duration=1.0)
    >>> bad = Ensemble(config, members=[{"basal_friction_angle": 95.0}]).members[0]
    >>> run_member(bad)["error"]
    'ValueError: basal_friction_angle must be an angle in degrees in [0, 90) (got 95.0)'
    """
    start = time.perf_counter()
    previous = None
    try:
        if numba_threads is not None:
            import numba

            previous = numba.get_num_threads()
            numba.set_num_threads(int(numba_threads))
        grid, flow, released = runner.build_run(member.config)
        released = _scale_release(grid, released, member)
        _advance(flow, member.config)
        summary = runner.summarize(grid, flow, released)
        summary["end_reason"] = member.config.stop.end_reason(flow)
        summary["at_rest"] = flow.at_rest
        summary["came_to_rest"] = math.nan if flow.came_to_rest is None else flow.came_to_rest
        fields = {**HAZARD_VARIABLES, "final_depth": "granular_flow__depth"}
        result_maps = {
            name: np.array(grid.at_node[fields[name]], dtype=float).reshape(grid.shape)
            for name in maps
        }
    except Exception as error:  # a failed member is reported, not raised
        return {"index": member.index, "error": f"{type(error).__name__}: {error}"}
    finally:
        if previous is not None:
            numba.set_num_threads(previous)
    summary["wall_time"] = time.perf_counter() - start
    return {"index": member.index, "maps": result_maps, "summary": _plain_summary(summary)}


def _scale_release(grid, released, member):
    factor = member.release_factor
    if member.release_volume is not None:
        volume = float(member.release_volume)
        if not volume > 0.0:
            raise ValueError(f"release_volume must be positive, m3 (got {volume!r})")
        if not released > 0.0:
            raise ValueError("the release holds no material: it cannot be scaled to a volume")
        factor = volume / released
    if not (math.isfinite(factor) and factor > 0.0):
        raise ValueError(f"release_thickness_factor must be positive (got {factor!r})")
    if factor != 1.0:
        grid.at_node["granular_flow__depth"] *= factor
        released *= factor
    return released


def _advance(flow, config):
    """Step the flow through the run as :func:`runner.run` does, recording nothing."""
    times = output_times(config.duration, config.output_interval)
    advance(flow, times, stop=config.stop)


def _plain_summary(summary):
    plain = {name: float(summary[name]) for name in SUMMARY_VARIABLES if name in summary}
    plain["peak_speed"] = float(summary["max_speed"])
    plain["steps"] = int(summary["steps"])
    plain["at_rest"] = bool(summary["at_rest"])
    plain["end_reason"] = summary["end_reason"]
    return plain


def run_ensemble(ensemble, *, client=None, n_workers=2, progress=None, maps=MEMBER_MAPS):
    """Run the members on Dask and combine them into one dataset.

    Parameters
    ----------
    ensemble : Ensemble
        The ensemble.
    client : distributed.Client, optional
        Where to run. Default: the :func:`local_cluster` of ``n_workers``
        worker processes of one thread each (numba kernels on one thread
        too), started and closed here.
    n_workers : int, optional
        Workers of that cluster.
    progress : callable, optional
        Called as ``progress(completed, total, failed)`` as members finish.
    maps : sequence of str, optional
        Maps to keep of each member (default all of :data:`MEMBER_MAPS`).

    Returns
    -------
    xarray.Dataset
        See ``docs/ensembles.md``. Members that raised are in ``failed`` and
        ``error``; the others are complete.

    Raises
    ------
    ImportError
        Without Dask (the ``dask`` extra).
    ValueError
        For a base run that cannot be built (checked before any member
        runs), or bad ``n_workers`` or ``maps``.
    """
    distributed = import_distributed()
    maps = _checked_maps(maps)
    base = base_dataset(ensemble.base)
    if client is not None:
        results = _run_on(distributed, client, ensemble.members, maps, progress)
    else:
        with local_cluster(n_workers) as cluster, distributed.Client(cluster) as own:
            results = _run_on(distributed, own, ensemble.members, maps, progress)
    return combine(ensemble, base, results, maps)


def local_cluster(n_workers=2):
    """The :class:`distributed.LocalCluster` that :func:`run_ensemble` starts.

    ``n_workers`` worker processes of one thread each, with
    :data:`WORKER_ENV`, no dashboard and only errors logged. Use it as a
    context manager; connect a :class:`distributed.Client` to it to run
    several ensembles on one cluster.

    Raises
    ------
    ImportError
        Without Dask (the ``dask`` extra).
    ValueError
        If ``n_workers`` is not a positive integer.
    """
    distributed = import_distributed()
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise ValueError(f"n_workers must be a positive integer (got {n_workers!r})")
    return distributed.LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        env=WORKER_ENV,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    )


def run_serial(ensemble, *, progress=None, maps=MEMBER_MAPS, numba_threads=None):
    """Run the members one after the other in this process (no Dask needed).

    Parameters and the result are those of :func:`run_ensemble`;
    ``numba_threads`` is passed to :func:`run_member` (None: as they are).
    The maps are bitwise those of :func:`run_ensemble`.

    Examples
    --------
    >>> from landlab_granularflow.demo import DEMO_CONFIG
    >>> from landlab_granularflow.ensemble.members import Ensemble
    >>> config = runner.load_config(DEMO_CONFIG, duration=2.0)
    >>> ensemble = Ensemble(config, members=[{"basal_friction_angle": 20.0},
    ...                                      {"basal_friction_angle": 95.0}])
    >>> ds = run_serial(ensemble)
    >>> ds["max_depth"].dims, ds["failed"].values.tolist()
    (('member', 'y', 'x'), [False, True])
    >>> ds["basal_friction_angle"].attrs["units"], str(ds["error"].values[1])[:11]
    ('degree', 'ValueError:')
    """
    maps = _checked_maps(maps)
    base = base_dataset(ensemble.base)
    results = {}
    failed = 0
    for member in ensemble.members:
        results[member.index] = run_member(member, maps=maps, numba_threads=numba_threads)
        failed += "error" in results[member.index]
        if progress is not None:
            progress(len(results), len(ensemble), failed)
    return combine(ensemble, base, results, maps)


def import_distributed():
    """The ``distributed`` module, or an ImportError that names the ``dask`` extra."""
    try:
        import distributed
    except ImportError as error:
        raise ImportError(_DASK_MISSING) from error
    return distributed


def _checked_maps(maps):
    maps = tuple(maps)
    unknown = [name for name in maps if name not in MEMBER_MAPS]
    if unknown or not maps or len(set(maps)) != len(maps):
        raise ValueError(f"maps must name distinct maps of {list(MEMBER_MAPS)} (got {list(maps)})")
    return maps


def _run_on(distributed, client, members, maps, progress):
    token = uuid.uuid4().hex[:8]
    futures = client.map(
        run_member,
        members,
        key=[f"granularflow-member-{member.index}-{token}" for member in members],
        pure=False,
        maps=maps,
    )
    index_of = {future.key: member.index for future, member in zip(futures, members, strict=True)}
    results = {}
    failed = 0
    try:
        for future in distributed.as_completed(futures):
            index = index_of[future.key]
            if future.status == "finished":
                results[index] = future.result()
            else:  # the task itself catches errors: this is a lost worker or the like
                error = future.exception()
                results[index] = {"index": index, "error": f"{type(error).__name__}: {error}"}
            future.release()
            failed += "error" in results[index]
            if progress is not None:
                progress(len(results), len(members), failed)
    except BaseException:
        client.cancel(futures)
        raise
    return results
