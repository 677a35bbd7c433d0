"""What crossing into Rust costs: a frame of N rows (float seconds and five
float64 columns) from pandas and from polars, timed at its two stages:
fsid's Python half (`_Frame`: the columns as float64 numpy arrays, views
where the data already are float64) and the Rust half's one copy (the
binding's `frame`, reached by a fit call refused right after it). Prints
whether each column reached numpy without a copy, and medians of R runs.

    python python/benchmarks/zero_copy.py [N] [R]
"""

import statistics
import sys
import time

import numpy as np
import pandas as pd
import polars as pl

from fsid import _fit_options, _Frame, _fsid

COLUMNS = ["Ta", "Isol", "T_living", "Q_living", "Thm_living"]


def frames(n: int):
    rng = np.random.default_rng(0)
    data = {"time": np.arange(n, dtype=np.float64) * 900.0}
    data.update({c: rng.normal(size=n) for c in COLUMNS})
    return pd.DataFrame(data), pl.DataFrame(data)


def to_rust(frame: _Frame) -> None:
    try:  # frame() runs, then the empty training window is refused
        _fsid.fit(frame.time, frame.names, frame.columns, (0, 0), None, False,
                  _fit_options(starts=1))
    except ValueError:
        return
    raise AssertionError("the empty window was not refused")


def median_ms(f, runs: int) -> float:
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 21
    pdf, pldf = frames(n)
    for name, df, col in [("pandas", pdf, lambda c: pdf[c].to_numpy()),
                          ("polars", pldf, lambda c: pldf.get_column(c).to_numpy())]:
        f = _Frame(df)
        views = all(np.shares_memory(a, col(c)) for a, c in zip(f.columns, f.names))
        py = median_ms(lambda: _Frame(df), runs)
        rust = median_ms(lambda: to_rust(f), runs)
        mb = n * 8 * (1 + len(COLUMNS)) / 1e6
        print(f"{name}: {n} rows ({mb:.0f} MB): Python half {py:.2f} ms (no copy: {views}), "
              f"Rust's copy {rust:.2f} ms ({mb / rust:.1f} GB/s)")


if __name__ == "__main__":
    main()
