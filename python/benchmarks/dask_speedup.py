"""The speed-up of a Dask fleet fit from 1 to 2 workers (one thread each and
RAYON_NUM_THREADS=1, so a worker is one core; LocalCluster on 127.0.0.1), on a
folder of houses, each fitted once per run.

    python python/benchmarks/dask_speedup.py DIR [ZONE]
"""

import sys
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster

import fsid

OPTS = dict(structures="Ti,TiTe,TiTeTh")


def run(paths, workers: int, zone: str) -> float:
    with LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None, processes=True,
                      env={"RAYON_NUM_THREADS": "1"}) as cluster, Client(cluster) as client:
        # Warm the workers (import fsid) outside the clock.
        client.run(lambda: __import__("fsid"))
        t = time.perf_counter()
        table = fsid.fleet.fit_dask(paths, client=client, partitions=4 * workers, zone=zone, **OPTS)
        elapsed = time.perf_counter() - t
    assert (table.error == "").all(), table.error[table.error != ""].tolist()
    return elapsed


def main() -> None:
    paths = sorted(str(p) for p in Path(sys.argv[1]).glob("*.csv"))
    zone = sys.argv[2] if len(sys.argv) > 2 else "living"
    one = run(paths, 1, zone)
    two = run(paths, 2, zone)
    print(f"{len(paths)} buildings: 1 worker {one:.2f} s ({len(paths) / one:.2f}/s), "
          f"2 workers {two:.2f} s ({len(paths) / two:.2f}/s), speed-up {one / two:.2f}x")


if __name__ == "__main__":
    main()
