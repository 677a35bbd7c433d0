"""The speed-up of a Dask fleet fit from 1 to 2 workers (one thread each,
threads=1 and RAYON_NUM_THREADS=1, so a worker is one core; LocalCluster on
127.0.0.1), on a folder of houses, each fitted once per run, the runs
alternated (1, 2, 1, 2, ...) so that a machine's load falls on both alike.

    python python/benchmarks/dask_speedup.py DIR [ZONE] [REPEATS] [--pandas]

Each task hands its share of the paths to the Rust fleet fit, which reads
and fits every CSV on its thread (``fsid.fleet.fit_paths``); ``--pandas``
measures the former path instead (the files read with pandas in the task,
``fsid.fleet.fit_files``). Printed per run: wall time, and CPU time
(user + sys) of the workers, the scheduler and this client, so that a
loaded machine's figure can be told from the engine's.
"""

import os
import resource
import sys
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

import fsid

OPTS = dict(structures="Ti,TiTe,TiTeTh")


def cpu_seconds() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def cluster_cpu(client) -> tuple:
    """CPU seconds used so far by each worker (by address), and by the scheduler."""
    return client.run(cpu_seconds), client.run_on_scheduler(cpu_seconds)


def run(paths, workers: int, zone: str, pandas: bool) -> tuple:
    with LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None, processes=True,
                      env={"RAYON_NUM_THREADS": "1"}) as cluster, Client(cluster) as client:
        # Warm the workers (import fsid) outside the clock.
        client.run(lambda: __import__("fsid"))
        (w0, s0), own0, t = cluster_cpu(client), cpu_seconds(), time.perf_counter()
        if pandas:
            shares = fsid.fleet._balanced(paths, workers)
            futures = client.map(fsid.fleet.fit_files, shares, pure=False, threads=1, zone=zone, **OPTS)
            table = fsid.fleet.pd.concat(client.gather(futures), ignore_index=True)
        else:
            table = fsid.fleet.fit_dask(paths, client=client, threads=1, zone=zone, **OPTS)
        wall = time.perf_counter() - t
        (w1, s1), own = cluster_cpu(client), cpu_seconds() - own0
    assert len(table) == len(paths) and (table.error == "").all(), table.error[table.error != ""].tolist()
    workers_cpu = sorted(w1[a] - w0[a] for a in w1)
    return wall, workers_cpu, s1 - s0 + own


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    pandas = "--pandas" in sys.argv
    paths = sorted(str(p) for p in Path(args[0]).glob("*.csv"))
    zone = args[1] if len(args) > 1 else "living"
    repeats = int(args[2]) if len(args) > 2 else 1
    times = {1: [], 2: []}
    cpu_bound = {1: [], 2: []}
    for _ in range(repeats):
        for workers in (1, 2):
            wall, per_worker, rest = run(paths, workers, zone, pandas)
            times[workers].append(wall)
            # What an idle machine's wall would be: the busiest worker's CPU
            # (the workers run side by side) plus the scheduler's and client's.
            cpu_bound[workers].append(max(per_worker) + rest)
            print(f"{workers} worker(s): {wall:.2f} s wall; CPU: workers "
                  f"{' + '.join(f'{c:.2f}' for c in per_worker)} s, scheduler and client {rest:.2f} s; "
                  f"load {os.getloadavg()[0]:.1f}", flush=True)
    one, two = min(times[1]), min(times[2])
    print(f"{len(paths)} buildings ({'pandas' if pandas else 'Rust'} reading), best of {repeats}: "
          f"1 worker {one:.2f} s ({len(paths) / one:.2f}/s), "
          f"2 workers {two:.2f} s ({len(paths) / two:.2f}/s), speed-up {one / two:.2f}x wall; "
          f"by CPU (busiest worker + scheduler + client) {min(cpu_bound[1]):.2f} s -> "
          f"{min(cpu_bound[2]):.2f} s, {min(cpu_bound[1]) / min(cpu_bound[2]):.2f}x")


if __name__ == "__main__":
    main()
