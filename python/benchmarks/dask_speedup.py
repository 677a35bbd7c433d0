"""The speed-up of a Dask fleet fit from 1 to 2 workers (one thread each,
threads=1 and RAYON_NUM_THREADS=1, so a worker is one core; LocalCluster on
127.0.0.1), on a folder of houses, each fitted once per run, the runs
alternated (1, 2, 1, 2, ...) so that a machine's load falls on both alike.

    python python/benchmarks/dask_speedup.py DIR [ZONE] [REPEATS] [--pandas] [--static] [--dask-defaults] [--compare]

ZONE ``-`` lets the fit find the zone (the synthetic fleet's ``house``).
Each task hands its share of the paths to the Rust fleet fit, which reads
and fits every CSV on its thread (``fsid.fleet.fit_paths``), the shares
those of ``fit_dask`` (the costliest first, shrinking to single buildings,
handed to whichever worker is free) on workers started with
``fsid.fleet.DASK_CONFIG``. ``--static``: one share per worker of about
equal file size instead (the former ``fit_dask``); ``--dask-defaults``:
Dask's own settings; ``--compare``: both former (static, defaults) and
current, alternated within each repeat; ``--pandas``: the files read with
pandas in the task (``fsid.fleet.fit_files``, static shares). Printed per
run: wall time, and CPU time (user + sys) of each worker, and of the
scheduler, the nannies and this client (one process), so that a loaded
machine's figure can be told from the engine's, and from Dask's task stream
the tail (one worker idle while the other ends its last task) and the share
of the workers' time that went to no task.
"""

import os
import resource
import statistics
import sys
import time
from pathlib import Path

import dask
from dask.distributed import Client, LocalCluster, get_task_stream

import fsid

OPTS = dict(structures="Ti,TiTe,TiTeTh")


def cpu_seconds() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def cluster_cpu(client) -> tuple:
    """CPU seconds used so far by each worker (by address), and by the
    scheduler where it has a process of its own (a LocalCluster's runs in
    this one, with the nannies: counted once, as this process's)."""
    own = client.run_on_scheduler(os.getpid) == os.getpid()
    return client.run(cpu_seconds), 0.0 if own else client.run_on_scheduler(cpu_seconds)


def fit(client, paths, workers: int, zone, static: bool, pandas: bool):
    if pandas:
        shares = fsid.fleet._balanced(paths, workers)
        futures = client.map(fsid.fleet.fit_files, shares, pure=False, threads=1, zone=zone, **OPTS)
        return fsid.fleet.pd.concat(client.gather(futures), ignore_index=True)
    return fsid.fleet.fit_dask(paths, client=client, threads=1, zone=zone,
                               partitions=workers if static else None, **OPTS)


def run(paths, workers: int, zone, static: bool, defaults: bool, pandas: bool) -> tuple:
    with dask.config.set({} if defaults else fsid.fleet.DASK_CONFIG), \
            LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                         dashboard_address=None, processes=True,
                         env={"RAYON_NUM_THREADS": "1"}) as cluster, Client(cluster) as client:
        # Warm the workers (import fsid) outside the clock: a cluster keeps its workers.
        client.run(lambda: __import__("fsid"))
        (w0, s0), own0, t = cluster_cpu(client), cpu_seconds(), time.perf_counter()
        with get_task_stream(client) as stream:
            table = fit(client, paths, workers, zone, static, pandas)
        wall = time.perf_counter() - t
        (w1, s1), own = cluster_cpu(client), cpu_seconds() - own0
    assert len(table) == len(paths) and (table.error == "").all(), table.error[table.error != ""].tolist()
    assert table.building.is_unique
    workers_cpu = sorted(w1[a] - w0[a] for a in w1)
    return wall, workers_cpu, s1 - s0 + own, tail(stream.data)


def tail(tasks) -> tuple:
    """From Dask's task stream: the seconds between the first worker's last
    task ending and the last worker's (one worker idle, the other working),
    and the share of the workers' time from the first task's start to the
    last's end that went to no task (the tail and the gaps between tasks)."""
    spans = {}
    for task in tasks:
        for ss in task["startstops"]:
            if ss["action"] == "compute":
                spans.setdefault(task["worker"], []).append((ss["start"], ss["stop"]))
    start = min(a for v in spans.values() for a, _ in v)
    end = max(b for v in spans.values() for _, b in v)
    last = [max(b for _, b in v) for v in spans.values()]
    busy = sum(b - a for v in spans.values() for a, b in v)
    return max(last) - min(last), 1 - busy / (len(spans) * (end - start))


def idle_bound(per_worker, rest: float, cores: int = 2) -> float:
    """What the run's wall would be on an idle machine of ``cores`` cores,
    from its CPU: the busiest worker, or all the CPU (the workers', the
    scheduler's, the nannies' and this client's) spread over the cores if
    that is more. One worker: its own CPU (the rest runs on the other core)."""
    return max(max(per_worker), (sum(per_worker) + rest) / cores)


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    flags = {a for a in sys.argv[1:] if a.startswith("--")}
    paths = sorted(str(p) for p in Path(args[0]).glob("*.csv"))
    zone = args[1] if len(args) > 1 else "living"
    zone = None if zone == "-" else zone
    repeats = int(args[2]) if len(args) > 2 else 1
    pandas = "--pandas" in flags
    if "--compare" in flags:
        variants = [("former", True, True), ("current", False, False)]
    else:
        variants = [("run", "--static" in flags or pandas, "--dask-defaults" in flags)]
    times = {(v, w): [] for v, _, _ in variants for w in (1, 2)}
    bound = {(v, w): [] for v, _, _ in variants for w in (1, 2)}
    for _ in range(repeats):
        for name, static, defaults in variants:
            for workers in (1, 2):
                wall, per_worker, rest, (last, idle) = run(paths, workers, zone, static, defaults, pandas)
                times[name, workers].append(wall)
                bound[name, workers].append(idle_bound(per_worker, rest))
                print(f"{name}: {workers} worker(s): {wall:.2f} s wall; CPU: workers "
                      f"{' + '.join(f'{c:.2f}' for c in per_worker)} s, scheduler, nannies and client "
                      f"{rest:.2f} s; tail {last:.2f} s, workers idle {100 * idle:.1f} %; load {os.getloadavg()[0]:.1f}", flush=True)
    for name, static, defaults in variants:
        one, two = times[name, 1], times[name, 2]
        pairs = [a / b for a, b in zip(one, two)]
        print(f"{name} ({'static' if static else 'shrinking'} shares, "
              f"{'Dask defaults' if defaults else 'DASK_CONFIG'}, {'pandas' if pandas else 'Rust'} reading), "
              f"{len(paths)} buildings, {repeats} pairs: 1 worker best {min(one):.2f} s, 2 workers best "
              f"{min(two):.2f} s: {min(one) / min(two):.2f}x best of each; pairs "
              f"{', '.join(f'{p:.2f}x' for p in pairs)} (median {statistics.median(pairs):.2f}x, "
              f"worst {min(pairs):.2f}x); by CPU (the idle bound) pairs "
              f"{', '.join(f'{a / b:.2f}x' for a, b in zip(bound[name, 1], bound[name, 2]))}")


if __name__ == "__main__":
    main()
