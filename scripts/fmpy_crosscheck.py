"""fsid's emulator FMU run by FMPy (a third-party importer, PyPI `fmpy`),
against the same FMU run by `fsid fmu simulate`: FMPy must accept the FMU
(its modelDescription.xml validation) and both trajectories must agree.

    python3 scripts/fmpy_crosscheck.py target/debug/fsid

CI runs it (.ci/run) after installing fmpy."""
import subprocess, sys, tempfile, os
import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

fsid = os.path.abspath(sys.argv[1])
with tempfile.TemporaryDirectory() as d:
    fmu = os.path.join(d, "house.fmu")
    subprocess.run([fsid, "fmu", "export-emulator", "-o", fmu], check=True)
    problems = validate_fmu(fmu)
    assert not problems, problems
    # The switch on a communication point: FMPy also steps to input events in between.
    start, stop, step, switch = 864000.0, 871200.0, 600.0, 867600.0
    # Heat in the living room from t = switch on, held at the communication points.
    with open(os.path.join(d, "in.csv"), "w") as f:
        f.write(f"time,Q_living\n{start},0\n{switch},3000\n")
    ours = os.path.join(d, "fsid.csv")
    subprocess.run([fsid, "fmu", "simulate", fmu, "--start", str(start), "--stop", str(stop), "--step", str(step),
                    "--inputs", os.path.join(d, "in.csv"), "--set", "T_start=291.15", "--out", ours], check=True)
    a = np.genfromtxt(ours, delimiter=",", names=True)
    names = [n for n in a.dtype.names if n.startswith("T_")]
    heat = ["Q_" + n[2:] for n in names]
    living = [1.0 if q == "Q_living" else 0.0 for q in heat]
    rows = np.array([(start, *[0.0] * len(heat)), (switch, *[0.0] * len(heat)),
                     (switch, *[3000.0 * x for x in living]), (stop, *[3000.0 * x for x in living])],
                    dtype=[("time", np.float64)] + [(q, np.float64) for q in heat])
    b = simulate_fmu(fmu, start_time=start, stop_time=stop, output_interval=step, input=rows,
                     start_values={"T_start": 291.15}, output=names)
    # FMPy may repeat a point (an event at the input's switch): compare at fsid's points.
    index = [int(np.flatnonzero(np.isclose(b["time"], t))[-1]) for t in a["time"]]
    b = b[index]
    worst = max(np.max(np.abs(a[n] - b[n])) for n in names)
    rise = a["T_living"][-1] - a["T_living"][0]
    print(f"FMPy and fsid agree on {len(names)} outputs x {len(a)} points: max difference {worst:.2e} K "
          f"(living room {rise:+.2f} K over the run)")
    assert worst < 1e-9, worst
