"""Python overhead against the CLI for one fit: `fsid fit` on the Dutch house
blg_1 (read, fit, write model.json) against `fsid.fit` from a notebook
(pandas read, fit, to_json written), alternated, medians of N runs.

    python python/benchmarks/overhead.py target/debug/fsid [N]
"""

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

import fsid

REPO = Path(__file__).resolve().parents[2]
BLG1 = REPO / "tests/data/measured/dutch_house_blg1/blg_1.csv"
STRUCTURES = ["Ti", "TiTe", "TiTeTh"]


def cli(binary: str, out: Path) -> float:
    t = time.perf_counter()
    subprocess.run(
        [binary, "fit", str(BLG1), "--delimiter", ";", "--time", "t", "--rename", "yTi=T_house",
         "--rename", "Thm=Thm_house", "--rename", "Ps=Isol", "--scale", "Isol=1000",
         "--structure", ",".join(STRUCTURES), "-q", "-o", str(out)],
        check=True,
    )
    return time.perf_counter() - t


def python(out: Path) -> float:
    t = time.perf_counter()
    df = pd.read_csv(BLG1, sep=";", float_precision="round_trip")
    df = df.rename(columns={"t": "time", "yTi": "T_house", "Thm": "Thm_house", "Ps": "Isol"})
    df["Isol"] = df["Isol"] * 1000
    out.write_text(fsid.fit(df, structures=STRUCTURES).to_json())
    return time.perf_counter() - t


def main() -> None:
    binary, n = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 7
    with tempfile.TemporaryDirectory() as d:
        a, b = [], []
        for _ in range(n):
            a.append(cli(binary, Path(d) / "cli.json"))
            b.append(python(Path(d) / "py.json"))
    ca, pb = statistics.median(a), statistics.median(b)
    print(f"CLI fit     median {ca:.3f} s of {n} (min {min(a):.3f})")
    print(f"Python fit  median {pb:.3f} s of {n} (min {min(b):.3f})")
    print(f"overhead    {100 * (pb / ca - 1):+.1f} % (medians), {100 * (min(b) / min(a) - 1):+.1f} % (minima)")


if __name__ == "__main__":
    main()
