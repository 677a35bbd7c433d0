"""An FMU that another tool exported, run by fsid: PythonFMU (PyPI
`pythonfmu`) builds an FMI 2.0 co-simulation FMU from scripts/pythonfmu/Room.py
(one room, C dT/dt = (Ta - T)/R + Q, stepped exactly), `fsid fmu simulate`
runs it, and the trajectory must equal the analytic solution.

    python3 scripts/pythonfmu_crosscheck.py target/debug/fsid

PythonFMU's binary calls into the Python runtime without linking it (it
expects a Python host), so fsid runs with libpython preloaded, as any
non-Python importer must. CI runs this (.ci/run)."""
import math, os, subprocess, sys, sysconfig, tempfile

fsid = os.path.abspath(sys.argv[1])
here = os.path.dirname(os.path.abspath(__file__))
libpython = os.path.join(sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("LDLIBRARY"))
assert sysconfig.get_config_var("Py_ENABLE_SHARED"), "PythonFMU needs a Python built with --enable-shared"
with tempfile.TemporaryDirectory() as d:
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", os.path.join(here, "pythonfmu", "Room.py"), "-d", d],
                   check=True, stdout=subprocess.DEVNULL)
    fmu = os.path.join(d, "Room.fmu")
    with open(os.path.join(d, "in.csv"), "w") as f:
        f.write("time,Q\n0,1000\n")
    out = os.path.join(d, "room.csv")
    env = dict(os.environ, LD_PRELOAD=libpython)
    subprocess.run([fsid, "fmu", "simulate", fmu, "--start", "0", "--stop", "36000", "--step", "3600",
                    "--inputs", os.path.join(d, "in.csv"), "--out", out], check=True, env=env)
    rows = [list(map(float, l.split(","))) for l in open(out).read().splitlines()[1:]]
    # T(t) = Ta + R Q + (T0 - Ta - R Q) exp(-t / RC), R = 0.01 K/W, C = 1e6 J/K, Ta = 0, T0 = 20.
    worst = max(abs(T - (10.0 + 10.0 * math.exp(-t / 1e4))) for t, T in rows)
    print(f"a PythonFMU room through fsid: {len(rows)} points, max difference from the analytic solution {worst:.2e} K")
    assert len(rows) == 11 and worst < 1e-9, (len(rows), worst)
