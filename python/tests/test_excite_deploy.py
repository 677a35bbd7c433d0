"""fsid.excite and fsid.deploy_mpc against the CLI: the same seed gives
`fsid excite`'s CSV to the CSV's precision, and the same model and period
give `fsid deploy-mpc`'s kpis.json and closed_loop.csv (the same Rust code
in plants::excite and mpc::deploy, so to 1e-9)."""

import json
import math
import subprocess

import numpy as np
import pandas as pd
import pytest

import fsid

# A week of January at 15 min: enough for a two-structure fit of the house's zones.
DAYS, STEP, SEED = 7, 900, 3
# The CSV's rounding, per column prefix (plants::excite::Excitation::rounded).
PLACES = {"Ta": 3, "Isol": 2, "Q": 2}


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory, fsid_bin):
    d = tmp_path_factory.mktemp("deploy")
    run = lambda *a: subprocess.run([fsid_bin, "-q", *a], cwd=d, check=True)  # noqa: E731
    run("excite", "--days", str(DAYS), "--step", str(STEP), "--seed", str(SEED), "-o", "jan.csv")
    run("fit", "jan.csv", "--structure", "Ti,TiTe", "-o", "model.json")
    run("deploy-mpc", "model.json", "--start", "01-10", "--days", "2", "--baseline",
        "--horizon", "12", "--out", "run")
    return d


def test_excite_equals_the_cli_csv_to_its_precision(cli_run):
    cli = pd.read_csv(cli_run / "jan.csv", float_precision="round_trip")
    py = fsid.excite(days=DAYS, step=STEP, seed=SEED)
    assert list(py.columns) == list(cli.columns)
    assert len(py) == len(cli) == DAYS * 86400 // STEP
    for c in cli.columns:
        places = PLACES.get(c, PLACES.get(c.split("_")[0], 4 if c != "time" else None))
        tol = 0.0 if places is None else 0.5 * 10.0 ** -places * (1 + 1e-9)
        err = np.max(np.abs(py[c].to_numpy() - cli[c].to_numpy()))
        assert err <= tol + 1e-12, f"{c}: {err} > {tol}"
    # Not the CSV rounded again: the DataFrame holds the values as computed.
    assert not np.array_equal(py["T_living"].to_numpy(), cli["T_living"].to_numpy())
    assert (py.dtypes == np.float64).all()


def test_another_seed_gives_other_noise():
    a = fsid.excite(days=1, step=STEP, seed=1)
    b = fsid.excite(days=1, step=STEP, seed=2)
    assert np.array_equal(a["Ttrue_living"], b["Ttrue_living"])
    assert not np.array_equal(a["T_living"], b["T_living"])


# The controller's computation time per step (wall clock): the one KPI a rerun changes.
CLOCKED = {"time_rat"}


def close(a, b, at=""):
    if isinstance(a, dict):
        assert a.keys() == b.keys(), at
        for k in a.keys() - CLOCKED:
            close(a[k], b[k], f"{at}.{k}")
    elif isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), f"{at}: {a} != {b}"
    else:
        assert a == b, at


def test_deploy_mpc_equals_the_cli_kpis_and_record(cli_run):
    model = fsid.Model.load(str(cli_run / "model.json"))
    kpis, loop = fsid.deploy_mpc(model, start="01-10", days=2, baseline=True, horizon=12)
    cli = json.loads((cli_run / "run" / "kpis.json").read_text())
    close(kpis["mpc"], cli["mpc"], "mpc")
    close(kpis["baseline"], cli["baseline"], "baseline")
    assert kpis["mpc"]["days"] == 2.0 and kpis["mpc"]["energy_kwh"] > 0
    assert 0 < kpis["mpc"]["time_rat"] < 1
    record = pd.read_csv(cli_run / "run" / "closed_loop.csv", float_precision="round_trip")
    assert list(loop.columns) == list(record.columns) and len(loop) == len(record) == 48
    same = [c for c in loop.columns if c != "controller_seconds"]  # the wall clock's
    np.testing.assert_allclose(loop[same].to_numpy(), record[same].to_numpy(), rtol=1e-9, atol=1e-9)
    assert (loop["controller_seconds"] > 0).all()


def test_deploy_mpc_refuses_bad_settings(cli_run):
    model = fsid.Model.load(str(cli_run / "model.json"))
    with pytest.raises(ValueError, match="formulation `lp`: expected one of"):
        fsid.deploy_mpc(model, days=1, formulation="lp")
    with pytest.raises(ValueError, match="unknown MPC setting `horizont`"):
        fsid.deploy_mpc(model, days=1, horizont=3)
    with pytest.raises(ValueError, match="start '13-01'"):
        fsid.deploy_mpc(model, start="13-01", days=1)
    with pytest.raises(fsid.InputError, match="no-such-house.toml"):
        fsid.deploy_mpc(model, days=1, building="no-such-house.toml")
    with pytest.raises(fsid.InputError, match="no aggregate"):
        fsid.deploy_mpc(model.to_json().replace('"aggregate"', '"aggregate_gone"'), days=1)


def test_excite_refuses_an_unknown_sensor():
    with pytest.raises(ValueError, match="sensor attic: no such zone"):
        fsid.excite(days=1, sensor="attic")


def test_excite_and_deploy_release_the_gil(cli_run):
    """While Rust runs, this thread keeps running Python: the GIL is released."""
    import threading
    import time

    model = fsid.Model.load(str(cli_run / "model.json"))
    for work in [lambda: fsid.excite(days=DAYS, step=STEP),
                 lambda: fsid.deploy_mpc(model, start="01-10", days=1, horizon=12)]:
        done = threading.Event()
        worker = threading.Thread(target=lambda: (work(), done.set()))
        ticks, t0 = 0, time.perf_counter()
        worker.start()
        while not done.is_set():
            ticks += 1
            time.sleep(0.002)
        worker.join()
        seconds = time.perf_counter() - t0
        # A held GIL would let this loop tick once or twice (it waits for the
        # whole call); a free one every 2 ms or so, slower on a loaded machine.
        assert ticks >= 5, (ticks, seconds)


def test_validate_scores_against_the_truth_as_the_cli_does(cli_run, fsid_bin):
    """Where the frame holds `Ttrue_<zone>`, `Model.validate` scores the
    updated output and the measurement against it, as `fsid validate` does
    (validate.json's `against_truth`); without it, no such columns."""
    subprocess.run([fsid_bin, "-q", "validate", "model.json", "jan.csv", "--out", "val"],
                   cwd=cli_run, check=True)
    cli = json.loads((cli_run / "val" / "validate.json").read_text())["zones"]
    df = pd.read_csv(cli_run / "jan.csv", float_precision="round_trip")
    model = fsid.Model.load(str(cli_run / "model.json"))
    table = model.validate(df)
    assert len(table) == 9
    for zone, row in table.iterrows():
        t = cli[zone]["against_truth"]
        assert math.isclose(row["rmse_kalman_updated_truth"], t["rmse_kalman_updated"], rel_tol=1e-9)
        assert math.isclose(row["rmse_measured_truth"], t["rmse_measured"], rel_tol=1e-9)
        assert 0.2 < row["rmse_measured_truth"] < 0.4, "the 0.3 K noise excite draws"
    blind = model.validate(df[[c for c in df.columns if not c.startswith("Ttrue_")]])
    assert "rmse_kalman_updated_truth" not in blind.columns


def test_deploy_mpc_refuses_a_run_too_large_for_memory_as_the_cli_does(cli_run, fsid_bin):
    out = subprocess.run(
        [fsid_bin, "deploy-mpc", "model.json", "--horizon", "100000", "--days", "1", "--out", "big"],
        cwd=cli_run, capture_output=True, text=True,
    )
    assert out.returncode == 1, out.stderr
    line = out.stderr.strip().splitlines()[-1]
    cli = line[line.index("--horizon"):]
    assert cli.startswith("--horizon 100000: the LP would need about "), line
    model = fsid.Model.load(str(cli_run / "model.json"))
    with pytest.raises(ValueError) as e:
        fsid.deploy_mpc(model, days=1, horizon=100000)
    # The same line, the keywords in place of the flags.
    assert str(e.value) == cli.replace("--", "")
