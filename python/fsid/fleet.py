"""Fleets: many buildings fitted by one Rust call (rayon over the buildings,
each building's fit on one thread), on one machine or across a Dask cluster.

The table has one row per building and zone, as ``fsid fleet fit`` writes it:
``building, zone, structure, flags, error, log_likelihood, aic, bic,
rmse_sim_validation, rmse_one_step, ncpbes, seconds`` and ``<parameter>`` /
``<parameter>_se`` for every parameter. A building that fails has its error
in ``error`` and never stops the others.

``fit_dask`` and ``fit_ray`` partition the buildings over a cluster's
workers; each task fits its share in one Rust call (no Python loop per
building; ``fit_dask``'s tasks hand their CSV paths to Rust, which reads
and fits each file on the thread that fits it). Ray is optional (``pip install 'fsid[ray]'``); ``fit_ray`` says
so when it is missing.
"""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Iterable, List, Optional, Tuple

import numpy as np
import pandas as pd

from . import _D, _fit_options, _Frame, _frame, _fsid, _numbers

__all__ = ["fit", "fit_files", "fit_paths", "fit_dask", "fit_ray", "excite", "DASK_CONFIG"]


def _options(validate: Any = None, **fit: Any) -> Tuple[dict, bool]:
    """The fit's keywords for the Rust half, and whether to fit the whole record."""
    if validate not in (None, "none"):
        raise ValueError("validate: a fleet takes the default halves (None) or 'none'")
    return _fit_options(**fit), validate == "none"


def fit(df: Any, building: str = "building", threads: Optional[int] = None, **options: Any) -> pd.DataFrame:
    """Fit every building of a long-format DataFrame (a ``building`` column,
    each building's rows in time order) in one Rust call; the fleet table.
    ``threads``: buildings fitted at once (default rayon's: $RAYON_NUM_THREADS
    or every core).

    ``options``: ``fsid.fit``'s (``zone``, ``structures``, ``starts``,
    ``seed``, ``select``, ``alpha``, ``x0_sigma``, ``hold``, ``gain``), and
    ``validate=None`` (halves) or ``"none"``.
    """
    opts, whole = _options(**options)
    if _is_polars_frame(df):
        ids_col = df.get_column(building).to_numpy()
        rest = df.drop(building)
    else:
        if building not in df.columns:
            raise ValueError(f"no building column `{building}`")
        ids_col = df[building].to_numpy()
        rest = df.drop(columns=[building])
    codes, ids = pd.factorize(pd.Series(ids_col).astype(str), sort=True)
    frame = _Frame(rest)
    table = _fsid.fleet_fit(
        [str(i) for i in ids],
        np.ascontiguousarray(codes, dtype=np.int64),
        frame.time,
        frame.names,
        frame.columns,
        opts,
        whole,
        None if threads is None else int(threads),
    )
    return pd.DataFrame(table)


def _is_polars_frame(df: Any) -> bool:
    return type(df).__module__.split(".")[0] == "polars"


def _read(path: str) -> pd.DataFrame:
    if str(path).lower().endswith(".parquet"):
        return pd.read_parquet(path)
    # round_trip: the exact float of every cell, as the CLI parses it.
    return pd.read_csv(path, float_precision="round_trip")


def _stem(path: str) -> str:
    name = str(path).replace("\\", "/").rsplit("/", 1)[-1]
    return name.rsplit(".", 1)[0]


def fit_files(paths: Any, threads: Optional[int] = None, **options: Any) -> pd.DataFrame:
    """Fit buildings, one CSV or Parquet file each (named by the file's stem):
    the files are read with pandas, then all fitted in one Rust call. A file
    that cannot be read is an error row."""
    frames, errors = [], []
    for p in _building_files(paths):
        try:
            f = _read(p)
        except Exception as e:  # a damaged file is that building's error row
            errors.append(_error_row(p, f"{p}: cannot read: {e}"))
            continue
        bad = _first_bad_column(f)
        if bad is not None:
            errors.append(_error_row(p, f"{p}: {bad}"))
            continue
        f.insert(0, "__building", _stem(p))
        frames.append(f)
    table = (
        fit(pd.concat(frames, ignore_index=True), building="__building", threads=threads, **options)
        if frames
        else pd.DataFrame()
    )
    if errors:
        table = pd.concat([table, pd.DataFrame(errors)], ignore_index=True)
    return table.sort_values(["building", "zone"], na_position="first", ignore_index=True) if len(table) else table


def _error_row(path: str, error: str) -> dict:
    return {"building": _stem(path), "zone": "", "structure": "", "flags": "", "error": error}


def _first_bad_column(f: pd.DataFrame) -> Optional[str]:
    """The line for a file's first column that is not numeric, checked per
    file so that one damaged cell does not turn a whole fleet's column to text."""
    for c in f.columns:
        if c == "time" or f[c].dtype.kind in "fiub":
            continue
        bad = _numbers(f[c], str(c))
        if isinstance(bad, str):
            return bad
        f[c] = bad
    return None


def _balanced(paths: List[str], n: int) -> List[List[str]]:
    """The paths in ``n`` shares of about equal work: a fit costs about its
    rows, so its file's size; the largest file first to the lightest share
    (longest-processing-time first). Sizes of files that cannot be read
    count 0: they are error rows."""
    import heapq

    def size(p: str) -> int:
        try:
            return os.path.getsize(p)
        except OSError:
            return 0

    n = max(1, min(n, len(paths)))
    shares: List[List[str]] = [[] for _ in range(n)]
    heap = [(0, i) for i in range(n)]
    for s, p in sorted(((size(p), p) for p in paths), reverse=True):
        load, i = heapq.heappop(heap)
        shares[i].append(p)
        heapq.heappush(heap, (load + s, i))
    return [sorted(s) for s in shares if s]


def _guided(paths: List[str], workers: int, grain: int = 2) -> List[List[str]]:
    """Shares for a cluster that hands the next task to the first free
    worker: the largest files first (the rows are the one guess of a fit's
    cost before it runs; fits of files of one size still differ by half,
    which the small last shares absorb), each share ``1 / (grain * workers)`` of the cost still unassigned (at
    least one file). The first shares are large, so the tasks are few (about
    ``grain * workers * ln(n / (grain * workers))``), the last are single
    buildings, so the time one worker idles while another ends its last task
    is at most about one building's fit, whatever the fits' spread. Each
    task costs a worker about 1 ms between fits: grain 2 (15 shares for 40
    buildings on 2 workers) left the workers idle 0.3-0.4 % of a 1-worker
    run, grain 4 (24 shares) 0.5 %, grain 8 0.8-0.9 %, for the same tails.
    """

    def size(p: str) -> int:
        try:
            return max(1, os.path.getsize(p))
        except OSError:
            return 1

    costly = sorted(((size(p), p) for p in paths), key=lambda sp: (-sp[0], sp[1]))
    left = sum(s for s, _ in costly)
    shares: List[List[str]] = []
    i = 0
    while i < len(costly):
        goal, share, cost = left / (grain * max(1, workers)), [], 0
        while i < len(costly) and (not share or cost + costly[i][0] <= goal):
            share.append(costly[i][1])
            cost += costly[i][0]
            i += 1
        left -= cost
        shares.append(share)
    return shares


def fit_paths(paths: Any, threads: Optional[int] = None, **options: Any) -> pd.DataFrame:
    """Fit buildings, one file each (named by the file's stem), the CSV files
    read in Rust inside the fit's threads (one Rust call, no Python per
    building: what a cluster's task runs), Parquet files and URLs (``s3://``,
    ``gs://``: what pandas fetches) through pandas (``fit_files``). A file that cannot be read or used is its building's
    error row, the line naming the file, column and row as the CLI's."""
    opts, whole = _options(**options)
    paths = _building_files(paths)
    csv = [p for p in paths if _local_csv(p)]
    parts = []
    if csv:
        parts.append(pd.DataFrame(_fsid.fleet_fit_files(csv, opts, whole, None if threads is None else int(threads))))
    others = [p for p in paths if not _local_csv(p)]
    if others:
        parts.append(fit_files(others, threads=threads, **options))
    parts = [p for p in parts if len(p)]
    if not parts:
        return pd.DataFrame()
    table = pd.concat(parts, ignore_index=True)
    return table.sort_values(["building", "zone"], na_position="first", ignore_index=True)


def _building_files(paths: Any) -> List[str]:
    """The buildings' files: a folder (as ``fsid fleet fit DIR`` takes it)
    gives its ``.csv`` and ``.parquet`` entries, sorted (one that is not a
    file, a folder or a FIFO named ``*.csv``, becomes its error row, as in
    the CLI); one path is that file; otherwise the paths given."""
    if isinstance(paths, (str, os.PathLike)):
        path = os.fspath(paths)
        if not os.path.isdir(path):
            return [path]
        names = sorted(n for n in os.listdir(path) if n.lower().endswith((".csv", ".parquet")))
        if not names:
            raise ValueError(f"{path}: no .csv or .parquet file in the folder")
        return [os.path.join(path, n) for n in names]
    return [os.fspath(p) for p in paths]


def _local_csv(path: str) -> bool:
    """A file Rust reads itself: a local path (not a URL pandas would fetch) not ending in .parquet."""
    return "://" not in path and not path.lower().endswith(".parquet")


# Dask settings for workers that do nothing but fit fleets (``dask.config.set``
# before a LocalCluster starts, or the workers' dask.yaml on a real cluster).
# Each of these wakes every worker (and the scheduler and nanny) many times a
# second: the statistical profiler samples every thread's stack each 10 ms,
# the tick monitor runs each 20 ms, the memory monitor each 100 ms, the system
# monitor each 500 ms. Measured on an idle 2-worker LocalCluster (docs/benchmarks/2026-12-17.md,
# "Dask 1 -> 2 workers"): 0.126 of a core of background CPU with Dask's
# defaults, 0.021 with these, CPU the fits share on a loaded cluster. The
# memory monitor still stops a runaway worker, within 1 s instead of 0.1 s.
DASK_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def fit_dask(
    paths_or_ddf: Any,
    client: Any = None,
    building: str = "building",
    partitions: Optional[int] = None,
    threads: Optional[int] = None,
    **options: Any,
) -> pd.DataFrame:
    """Fit a fleet on a Dask cluster: each task fits its share of the
    buildings in one Rust call (``fit_paths`` for paths: the CSV files read
    by the Rust fleet fit on the worker; ``fit`` for the partitions of a
    long-format dask DataFrame, shuffled so that a building's rows are in
    one partition). Paths are cut into shares the largest files first, each
    half of each worker's part of what is left (``_guided``), so the
    first shares are large and the last single buildings: Dask hands
    the next share to whichever worker is free and no worker waits long on
    another's tail (``partitions``: that many shares of about equal size
    instead). Dask reruns the task of a worker that dies, and results are
    gathered once per task, so no building is lost or counted twice.
    ``client``: a ``dask.distributed.Client`` (default: the current one).
    ``threads``: the rayon threads of each task (default rayon's in that
    worker: $RAYON_NUM_THREADS or every core); for one core per worker
    start workers with ``--nthreads 1`` and pass ``threads=1``; workers that
    only fit fleets spend less on Dask's own clocks with ``DASK_CONFIG``.
    Returns the fleet table as a pandas DataFrame.
    """
    from dask.distributed import default_client

    client = client or default_client()
    _options(**options)  # bad options fail here, not on a worker
    if isinstance(paths_or_ddf, (list, tuple, str, os.PathLike)):
        paths = _building_files(paths_or_ddf)
        workers = _worker_threads(client)
        shares = _balanced(paths, partitions) if partitions else _guided(paths, workers)
        # The shares in their order: the large ones first, the small ones last.
        futures = [
            client.submit(fit_paths, share, pure=False, priority=len(shares) - i, threads=threads, **options)
            for i, share in enumerate(shares)
        ]
        parts = client.gather(futures)
    else:
        ddf = paths_or_ddf.shuffle(on=building)
        parts_ = ddf.to_delayed()
        import dask

        futures = client.compute([dask.delayed(_fit_partition)(p, building, dict(options, threads=threads)) for p in parts_])
        parts = client.gather(futures)
    parts = [p for p in parts if len(p)]
    if not parts:
        return pd.DataFrame()
    table = pd.concat(parts, ignore_index=True)
    return table.sort_values(["building", "zone"], na_position="first", ignore_index=True)


def _worker_threads(client: Any) -> int:
    """The tasks the cluster runs at once: its workers' threads."""
    workers = client.scheduler_info()["workers"].values()
    return max(1, sum(int(w.get("nthreads", 1)) for w in workers))


def _fit_partition(df: pd.DataFrame, building: str, options: dict) -> pd.DataFrame:
    if len(df) == 0:
        return pd.DataFrame()
    return fit(df.sort_values([building, "time"]), building=building, **options)


def _ray():
    try:
        import ray
    except ImportError:
        raise ImportError(
            "fsid.fleet.fit_ray needs Ray, which is not installed: pip install 'fsid[ray]' (or ray>=2.9)"
        ) from None
    return ray


def fit_ray(
    paths: Any,
    partitions: Optional[int] = None,
    cpus_per_task: int = 1,
    **options: Any,
) -> pd.DataFrame:
    """Fit a fleet of files (one CSV or Parquet per building) on a Ray
    cluster: the paths cut into shares as ``fit_dask`` cuts them (the
    costliest first, shrinking to single buildings, for the tasks the
    cluster runs at once: its CPUs over ``cpus_per_task``; ``partitions``:
    that many shares of about equal size instead), each share a Ray task
    that calls ``fit_files`` (one Rust call), submitted in that order, the
    tables gathered. Ray reruns the
    task of a worker that dies (``max_retries``), and each share's table is
    taken once, so no building is lost or counted twice. Uses the running
    Ray (``ray.init(address=...)`` first to join a cluster; without one, a
    local Ray is started). Each task's fit runs on ``cpus_per_task`` rayon
    threads, as many as Ray reserved for it.
    """
    ray = _ray()
    _options(**options)  # bad options fail here, not on a worker
    paths = _building_files(paths)
    if not paths:
        return pd.DataFrame()
    if not ray.is_initialized():
        ray.init(include_dashboard=False)
    cpus = int(ray.cluster_resources().get("CPU", 1))
    slots = max(1, cpus // cpus_per_task)
    chunks = _balanced(paths, partitions) if partitions else _guided(paths, slots)
    task = ray.remote(_fit_files_on).options(num_cpus=cpus_per_task, max_retries=3)
    parts = ray.get([task.remote(c, cpus_per_task, options) for c in chunks])
    parts = [p for p in parts if len(p)]
    if not parts:
        return pd.DataFrame()
    table = pd.concat(parts, ignore_index=True)
    return table.sort_values(["building", "zone"], na_position="first", ignore_index=True)


def _fit_files_on(paths: List[str], threads: int, options: dict) -> pd.DataFrame:
    """``fit_files`` on ``threads`` threads (a Ray task's CPUs), not the machine's."""
    return fit_files(paths, threads=threads, **options)


def excite(
    count: int,
    seed: int = _D["fleet_excite"]["seed"],
    start_day: float = _D["fleet_excite"]["start_day"],
    days: float = _D["fleet_excite"]["days"],
    step: float = _D["fleet_excite"]["step"],
    noise: float = _D["fleet_excite"]["noise"],
    threads: Optional[int] = None,
) -> Tuple[Dict[str, pd.DataFrame], pd.DataFrame]:
    """A synthetic fleet of ``count`` single-family houses, as ``fsid fleet
    excite`` makes it (the same design, so the same houses for the same
    ``seed``): ``(houses, truth)``. ``houses``: ``{"house_0001": DataFrame}``,
    the columns ``time, Ta, Isol, T_house, Q_house, Ttrue_house, Qg_house``
    as computed (the CLI's CSV rounds them); ``truth``: one row per house,
    the columns of ``fleet_truth.json`` (what was drawn, ``floor_area``,
    ``heater_power``, ``ua``, ``ua_ambient``, ``ua_air``, ``ua_ground``,
    ``capacity``). House ``i`` depends on ``seed`` and ``i`` only.
    ``threads``: houses made at once (default rayon's).
    """
    for name, v in (("count", count), ("seed", seed)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < (1 if name == "count" else 0):
            raise ValueError(f"{name} {v!r}: a whole number >= {1 if name == 'count' else 0}")
    text, made = _fsid.fleet_excite(
        int(count), int(seed), float(start_day), float(days), float(step), float(noise), threads,
    )
    houses = {name: _frame(names, arrays) for name, _building, names, arrays in made}
    return houses, pd.DataFrame(json.loads(text))
