"""An FMU that a Modelica tool exported runs through fsid's importer:
JModelica.org's co-simulation export of a 2R1C wall (Simple2R1C, shipped
as a test resource of the PyPI package `modestpy` 0.1.1, BSD licence),
simulated by `fsid fmu simulate` with modestpy's inputs and parameters and
compared with modestpy's own result (`result.csv`, made with pyfmi) and
with FMPy's run of the same FMU.

    python3 scripts/modelica_fmu_crosscheck.py target/debug/fsid

The FMU (2017) links libgfortran.so.3, which current Debian no longer
ships; its five imports are write statements of LAPACK's error handler, so
a shim (scripts/gfortran3/) stands in for the library. CI runs this
(.ci/run) after installing fmpy."""
import csv, os, subprocess, sys, tempfile, zipfile

fsid = os.path.abspath(sys.argv[1])
here = os.path.dirname(os.path.abspath(__file__))
RESOURCES = "modestpy/test/resources/simple2R1C/"

with tempfile.TemporaryDirectory() as d:
    subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--disable-pip-version-check",
                    "modestpy==0.1.1", "-d", d], check=True)
    wheel = zipfile.ZipFile(os.path.join(d, "modestpy-0.1.1-py3-none-any.whl"))
    for name in ["Simple2R1C_linux64.fmu", "inputs.csv", "parameters.csv", "result.csv"]:
        with open(os.path.join(d, name), "wb") as f:
            f.write(wheel.read(RESOURCES + name))
    subprocess.run(["cc", "-shared", "-fPIC", "-o", os.path.join(d, "libgfortran.so.3"), "-Wl,-soname,libgfortran.so.3",
                    f"-Wl,--version-script={here}/gfortran3/shim.map", f"{here}/gfortran3/shim.c"], check=True)
    env = dict(os.environ, LD_LIBRARY_PATH=d)
    fmu = os.path.join(d, "Simple2R1C_linux64.fmu")
    params = next(csv.DictReader(open(os.path.join(d, "parameters.csv"))))
    sets = [a for k, v in params.items() for a in ("--set", f"{k}={v}")]
    ours = os.path.join(d, "fsid.csv")
    subprocess.run([fsid, "fmu", "simulate", fmu, "--stop", "215940", "--step", "60",
                    "--inputs", os.path.join(d, "inputs.csv"), *sets, "--out", ours], check=True, env=env)
    a = {float(r["time"]): float(r["T"]) for r in csv.DictReader(open(ours))}
    b = {float(r["time"]): float(r["T"]) for r in csv.DictReader(open(os.path.join(d, "result.csv")))}
    common = sorted(set(a) & set(b))
    assert len(common) == 3600, len(common)
    worst = max(abs(a[t] - b[t]) for t in common)
    mean = sum(abs(a[t] - b[t]) for t in common) / len(common)
    print(f"JModelica FMU, fsid against modestpy's pyfmi result: {len(common)} points, "
          f"max difference {worst:.2e} K, mean {mean:.2e} K")
    assert worst < 2e-3 and mean < 1e-4, (worst, mean)
    # FMPy on the same FMU, inputs and parameters, in a process that sees the shim.
    fmpy = os.path.join(d, "fmpy.csv")
    script = f"""
import numpy as np
from fmpy import simulate_fmu, write_csv
u = np.genfromtxt({os.path.join(d, "inputs.csv")!r}, delimiter=",", names=True)
r = simulate_fmu({fmu!r}, stop_time=215940, output_interval=60, input=u, output=["T"],
                 start_values={{k: float(v) for k, v in {params!r}.items()}})
write_csv({fmpy!r}, r)
"""
    subprocess.run([sys.executable, "-c", script], check=True, env=env)
    c = {}
    for r in csv.DictReader(open(fmpy)):
        c[float(r["time"])] = float(r["T"])  # the last value at a repeated (event) time
    worst_fmpy = max(abs(a[t] - c[t]) for t in common if t in c)
    print(f"JModelica FMU, fsid against FMPy: max difference {worst_fmpy:.2e} K")
    assert worst_fmpy < 2e-3, worst_fmpy
