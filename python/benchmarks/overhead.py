"""Python overhead against the CLI for one fit: `fsid fit` on the Dutch house
blg_1 (read, fit, write model.json) against `fsid.fit` from a notebook
(pandas read, fit, to_json written), alternated, medians of N runs, wall
time and CPU time (the CLI's from its rusage, Python's from the process's,
every thread counted), then where Python's time goes (medians per stage).

    python python/benchmarks/overhead.py target/debug/fsid [N]
"""

import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

import fsid
from fsid import _fit_options, _Frame, _fsid

REPO = Path(__file__).resolve().parents[2]
BLG1 = REPO / "tests/data/measured/dutch_house_blg1/blg_1.csv"
STRUCTURES = ["Ti", "TiTe", "TiTeTh"]


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cli(binary: str, out: Path):
    t, c = time.perf_counter(), children_cpu()
    subprocess.run(
        [binary, "fit", str(BLG1), "--delimiter", ";", "--time", "t", "--rename", "yTi=T_house",
         "--rename", "Thm=Thm_house", "--rename", "Ps=Isol", "--scale", "Isol=1000",
         "--structure", ",".join(STRUCTURES), "-q", "-o", str(out)],
        check=True,
    )
    return time.perf_counter() - t, children_cpu() - c


def read() -> pd.DataFrame:
    df = pd.read_csv(BLG1, sep=";", float_precision="round_trip")
    df = df.rename(columns={"t": "time", "yTi": "T_house", "Thm": "Thm_house", "Ps": "Isol"})
    df["Isol"] = df["Isol"] * 1000
    return df


def python(out: Path):
    t, c = time.perf_counter(), time.process_time()
    out.write_text(fsid.fit(read(), structures=STRUCTURES).to_json())
    return time.perf_counter() - t, time.process_time() - c


def stages(out: Path) -> dict:
    """One notebook fit cut at its stages: (wall s, CPU s) each."""
    s = {}
    clock = lambda: (time.perf_counter(), time.process_time())  # noqa: E731
    since = lambda c: tuple(b - a for a, b in zip(c, clock()))  # noqa: E731
    c = clock()
    df = read()
    s["read_csv"], c = since(c), clock()
    frame = _Frame(df)
    s["to numpy"], c = since(c), clock()
    options = _fit_options(structures=STRUCTURES)
    text = _fsid.fit(frame.time, frame.names, frame.columns, None, None, False, options)
    s["Rust fit"], c = since(c), clock()
    model = fsid.Model(text, _checked=True)
    s["Model (json.loads)"], c = since(c), clock()
    out.write_text(model.to_json())
    s["write"] = since(c)
    return s


def main() -> None:
    binary, n = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 7
    with tempfile.TemporaryDirectory() as d:
        a, b, parts = [], [], []
        for _ in range(n):
            a.append(cli(binary, Path(d) / "cli.json"))
            b.append(python(Path(d) / "py.json"))
            parts.append(stages(Path(d) / "st.json"))
    for what, runs in [("CLI fit   ", a), ("Python fit", b)]:
        wall, cpu = [r[0] for r in runs], [r[1] for r in runs]
        print(f"{what}  wall median {statistics.median(wall):.3f} s (min {min(wall):.3f}), "
              f"CPU median {statistics.median(cpu):.3f} s (min {min(cpu):.3f}), {n} runs")
    med = lambda runs, i: statistics.median(r[i] for r in runs)  # noqa: E731
    for i, what in [(0, "wall"), (1, "CPU ")]:
        print(f"overhead {what}  {100 * (med(b, i) / med(a, i) - 1):+.1f} % (medians), "
              f"{100 * (min(r[i] for r in b) / min(r[i] for r in a) - 1):+.1f} % (minima)")
    print("Python's stages (medians):")
    for k in parts[0]:
        wall, cpu = (statistics.median(p[k][i] for p in parts) * 1e3 for i in (0, 1))
        print(f"  {k:<20} wall {wall:8.2f} ms  CPU {cpu:8.2f} ms")


if __name__ == "__main__":
    main()
