"""fsid's emulator FMU run by FMPy (a third-party importer, PyPI `fmpy`),
against the same FMU run by `fsid fmu simulate`: FMPy must accept the FMU
(its modelDescription.xml validation) and both trajectories must agree.
Then model exchange: the test FMU fmi/tests/fmus/switch.c (a fan that
switches at an event once its input passes 0.5), compiled here, with an
input step, held (FMPy: two rows at the step's time), integrated by fsid
and by FMPy's CVode; and a ramp of the outdoor air, linear (FMPy's
default), against FMPy's fixed-step Euler at 0.1 s: within 1e-4 K. (FMPy
sets inputs between its solver calls without restarting CVode, whose
history then lags a moving input: 5e-4 K off the exact solution here at
any output interval, where fsid is 7e-6 K off; FMPy's Euler converges to it.)

    python3 scripts/fmpy_crosscheck.py target/debug/fsid

CI runs it (.ci/run) after installing fmpy."""
import subprocess, sys, tempfile, os, zipfile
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
                    "--inputs", os.path.join(d, "in.csv"), "--allow-missing-inputs", "--set", "T_start=291.15", "--out", ours], check=True)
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


def switch_fmu(d):
    """fmi/tests/fmus/switch.c and .xml packaged as an FMU, as the Rust tests build it."""
    src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fmi", "tests", "fmus")
    so = os.path.join(d, "switch.so")
    subprocess.run([os.environ.get("CC", "cc"), "-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-o", so,
                    os.path.join(src, "switch.c"), "-I" + src], check=True)
    fmu = os.path.join(d, "switch.fmu")
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(os.path.join(src, "switch.xml"), "modelDescription.xml")
        z.write(so, "binaries/linux64/switch.so")
    return fmu


with tempfile.TemporaryDirectory() as d:
    fmu = switch_fmu(d)
    stop, step = 7200.0, 600.0
    dtype = [("time", np.float64), ("u", np.float64), ("Ta", np.float64)]
    cases = {
        # The fan's input steps at 1 h: an event. FMPy reads a step from two rows at one time.
        "hold": ("time,u,Ta\n0,0,5\n3600,1,5\n", [(0, 0, 5), (3600, 0, 5), (3600, 1, 5), (7200, 1, 5)], step),
        # The fan on from the start (set in initialization), the outdoor air up 1 K and down
        # again: FMPy's Euler, inputs set at every 0.1 s step, is 2e-5 K off the exact solution.
        "linear": ("time,u,Ta\n0,1,5\n3600,1,6\n7200,1,5\n", [(0, 1, 5), (3600, 1, 6), (7200, 1, 5)], 0.1),
    }
    for mode, (text, rows, interval) in cases.items():
        solver = {"solver": "CVode", "relative_tolerance": 1e-8} if mode == "hold" else \
            {"solver": "Euler", "step_size": interval}
        with open(os.path.join(d, "in.csv"), "w") as f:
            f.write(text)
        ours = os.path.join(d, mode + ".csv")
        subprocess.run([fsid, "fmu", "simulate", fmu, "--stop", str(stop), "--step", str(step), "--inputs",
                        os.path.join(d, "in.csv"), "--inputs-interpolation", mode, "--out", ours], check=True)
        a = np.genfromtxt(ours, delimiter=",", names=True)
        b = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=stop, output_interval=interval,
                         input=np.array(rows, dtype=dtype), output=["T"], **solver)
        index = [int(np.flatnonzero(np.isclose(b["time"], t))[-1]) for t in a["time"]]
        worst = np.max(np.abs(a["T"] - b["T"][index]))
        print(f"model exchange, inputs {mode}: FMPy and fsid agree on {len(a)} points: max difference "
              f"{worst:.2e} K (the room {a['T'][0]:.2f} -> {a['T'][-1]:.2f} degC)")
        assert worst < 1e-4, (mode, worst)
