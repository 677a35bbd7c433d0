"""Fleets from Python: one Rust call per partition, on this process and on a
Dask LocalCluster of two workers on loopback; the same table as
`fsid fleet fit` on the same files, a damaged file an error row."""

import os
import subprocess
import threading
import time

import numpy as np
import pandas as pd
import pytest

import fsid
from test_errors import house


def _require(module):
    """`module`, or the test fails with one line saying how to install it
    (a missing tool is a failure here, never a silent skip)."""
    try:
        return __import__(module, fromlist=["_"])
    except ImportError:
        pytest.fail(f"{module} is missing: pip install -r python/requirements-test.txt", pytrace=False)

OPTS = dict(structures=["Ti", "TiTe"], starts=2)
NUMBERS = ["log_likelihood", "aic", "bic", "rmse_sim_validation", "ncpbes", "Ci", "Ci_se"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet")
    for seed in range(1, 5):
        house(seed=seed).to_csv(d / f"house{seed}.csv", index=False)
    (d / "broken.csv").write_text("time,Ta,Isol,T_living,Q_living\n0,1,0,20,0\n900,abc,0,20,0\n")
    return d


def files(folder):
    return sorted(str(p) for p in folder.glob("*.csv"))


@pytest.fixture(scope="module")
def local(folder):
    return fsid.fleet.fit_files(files(folder), **OPTS)


def test_every_house_fitted_and_the_damaged_one_reported(local):
    assert list(local.building) == ["broken", "house1", "house2", "house3", "house4"]
    assert local.error[0].endswith("broken.csv: column `Ta`, row 2: `abc` is not a number (dtype object)")
    assert local.zone[0] == ""
    assert (local.error[1:] == "").all()
    assert (local.zone[1:] == "living").all()
    assert np.isfinite(local.log_likelihood[1:]).all()


def test_the_cli_fleet_gives_the_same_table(folder, local, fsid_bin, tmp_path):
    out = tmp_path / "models.parquet"
    subprocess.run(
        [fsid_bin, "fleet", "fit", str(folder), "--structure", "Ti,TiTe", "--starts", "2", "-q", "--out", str(out)],
        check=True,
    )
    cli = pd.read_parquet(out)
    assert list(cli.building) == list(local.building)
    # The CLI reads the file itself: its line names the cell as its reader does.
    assert cli.error[0].endswith("broken.csv: column `Ta`, row 2: `abc` is not a number"), cli.error[0]
    good = local.error == ""
    for c in NUMBERS:
        np.testing.assert_allclose(cli[c][good], local[c][good], rtol=1e-12, err_msg=c)
    assert list(cli.structure) == list(local.structure)


def test_paths_read_in_rust_give_the_same_table_and_the_clis_line(folder, local, tmp_path):
    """fit_paths: the CSV files read by the Rust fleet fit (the Dask task's
    path), the same numbers as pandas' reading, the damaged file's line as
    the CLI writes it; a semicolon file with timestamps reads as the comma
    file with seconds (the same fit, its time shifted by the epoch)."""
    table = fsid.fleet.fit_paths(files(folder), **OPTS)
    assert list(table.building) == list(local.building)
    assert table.error[0].endswith("broken.csv: column `Ta`, row 2: `abc` is not a number"), table.error[0]
    good = local.error == ""
    for c in NUMBERS:
        np.testing.assert_allclose(table[c][good], local[c][good], rtol=1e-12, err_msg=c)
    h = pd.read_csv(folder / "house1.csv", float_precision="round_trip")
    h["time"] = pd.to_datetime(h.time + 1.6e9, unit="s").dt.strftime("%Y-%m-%d %H:%M:%S")
    h.to_csv(tmp_path / "stamped.csv", sep=";", index=False, float_format="%.17g")
    (tmp_path / "ragged.csv").write_text("time,Ta,Isol,T_living,Q_living\n0,1,0,20,0\n900,1,0,20\n")
    pd.read_csv(folder / "house2.csv", float_precision="round_trip").to_parquet(tmp_path / "parquet2.parquet")
    more = fsid.fleet.fit_paths(
        [str(tmp_path / n) for n in ("stamped.csv", "ragged.csv", "parquet2.parquet")], **OPTS
    )
    assert list(more.building) == ["parquet2", "ragged", "stamped"]
    assert more.error[1].endswith("ragged.csv: row 2: 4 fields, but the header has 5; every row needs one value per column (or pass --delimiter)"), more.error[1]
    assert (more.error[[0, 2]] == "").all()
    # The Parquet file through pandas: house2's fit exactly; the stamped file: house1's.
    np.testing.assert_allclose(more.log_likelihood[0], local.log_likelihood[2], rtol=1e-12)
    np.testing.assert_allclose(more.log_likelihood[2], local.log_likelihood[1], rtol=1e-9)


@pytest.fixture(scope="module")
def client():
    distributed = _require("dask.distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True
    )
    c = distributed.Client(cluster, timeout=60)
    yield c
    c.close()
    cluster.close()


def test_dask_on_two_workers_gives_the_same_table(folder, local, client):
    table = fsid.fleet.fit_dask(files(folder), client=client, **OPTS)
    assert list(table.building) == list(local.building)
    good = local.error == ""
    for c in NUMBERS:
        np.testing.assert_allclose(table[c][good], local[c][good], rtol=1e-12, err_msg=c)


def test_a_folder_is_taken_as_the_cli_takes_it(folder, local, client, tmp_path):
    """``fit_dask("folder")`` (and ``fit_paths``) fit the folder's files, as
    ``fsid fleet fit DIR`` does; a folder without data files is one error."""
    table = fsid.fleet.fit_dask(str(folder), client=client, **OPTS)
    assert list(table.building) == list(local.building)
    assert list(fsid.fleet.fit_paths(folder, **OPTS).building) == list(local.building)
    with pytest.raises(ValueError, match="no .csv or .parquet file in the folder"):
        fsid.fleet.fit_paths(tmp_path, **OPTS)


def test_dask_shares_the_costliest_first_shrinking_to_single_buildings(tmp_path):
    """fit_dask's shares: every path once, the largest files first, each share
    at most half of what is left per worker, the last ones single files."""
    sizes = [5000, 100, 3000, 3000, 800, 100, 2500, 1200, 900, 4000, 700, 60]
    paths = []
    for i, n in enumerate(sizes):
        (tmp_path / f"b{i:02}.csv").write_text("x" * n)
        paths.append(str(tmp_path / f"b{i:02}.csv"))
    shares = fsid.fleet._guided(paths + [str(tmp_path / "missing.csv")], workers=2)
    flat = [p for s in shares for p in s]
    assert sorted(flat) == sorted(paths + [str(tmp_path / "missing.csv")])
    cost = [sum(max(1, len(open(p).read())) if "missing" not in p else 1 for p in s) for s in shares]
    assert [len(open(p).read()) for p in flat[:3]] == [5000, 4000, 3000]
    assert len(shares[-1]) == 1 and len(shares[-2]) == 1
    left = sum(cost)
    for c, s in zip(cost, shares):
        assert len(s) == 1 or c <= left / 4, (c, left)
        left -= c


def test_dask_worker_that_dies_is_retried_and_no_building_lost_or_counted_twice(folder, local, tmp_path):
    """A worker killed as its first task starts (os._exit, as a machine that
    dies): its nanny starts another, Dask reruns the task, and the table has
    every building once with the numbers of the local fit."""
    distributed = _require("dask.distributed")
    marker = str(tmp_path / "killed")

    class DieAtTheFirstTask(distributed.WorkerPlugin):
        def transition(self, key, start, finish, **kwargs):
            if finish == "executing":
                try:
                    os.close(os.open(marker, os.O_CREAT | os.O_EXCL))
                except FileExistsError:
                    return
                os._exit(1)

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True
    ) as cluster, distributed.Client(cluster, timeout=60) as c:
        c.register_plugin(DieAtTheFirstTask())
        table = fsid.fleet.fit_dask(files(folder), client=c, **OPTS)
    assert os.path.exists(marker), "no worker was killed"
    assert list(table.building) == list(local.building)
    assert table.error[0].endswith("broken.csv: column `Ta`, row 2: `abc` is not a number"), table.error[0]
    good = local.error == ""
    for col in NUMBERS:
        np.testing.assert_allclose(table[col][good], local[col][good], rtol=1e-12, err_msg=col)


def test_dask_on_a_long_dataframe(folder, local, client):
    import dask.dataframe as dd

    frames = []
    for p in files(folder):
        if "broken" in p:
            continue
        f = pd.read_csv(p, float_precision="round_trip")
        f["building"] = p.rsplit("/", 1)[-1][:-4]
        frames.append(f)
    ddf = dd.from_pandas(pd.concat(frames, ignore_index=True), npartitions=3)
    table = fsid.fleet.fit_dask(ddf, client=client, **OPTS)
    assert list(table.building) == ["house1", "house2", "house3", "house4"]
    want = local[local.building != "broken"].reset_index(drop=True)
    np.testing.assert_allclose(table.log_likelihood, want.log_likelihood, rtol=1e-12)


@pytest.fixture(scope="module")
def ray_local():
    """A Ray head of 2 CPUs on loopback, no dashboard, no usage report (nothing
    leaves the machine). Ray's single-machine mode (RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0)
    puts every server on 127.0.0.1: Linux's default is the machine's address,
    and `_node_ip_address="127.0.0.1"` is turned back into it."""
    import os

    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    ray = _require("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    assert ray.util.get_node_ip_address() == "127.0.0.1"
    yield ray
    ray.shutdown()


def test_ray_on_two_cpus_gives_the_same_table(folder, local, ray_local):
    table = fsid.fleet.fit_ray(files(folder), **OPTS)
    assert list(table.building) == list(local.building)
    assert table.error[0] == local.error[0]
    good = local.error == ""
    for c in NUMBERS:
        np.testing.assert_allclose(table[c][good], local[c][good], rtol=1e-12, err_msg=c)


def test_ray_refuses_bad_options_before_any_task(folder, ray_local):
    with pytest.raises(ValueError, match="validate: a fleet takes"):
        fsid.fleet.fit_ray(files(folder), validate=("a", "b"))


def test_ray_worker_that_dies_is_retried_and_no_building_lost_or_counted_twice(folder, local, ray_local, tmp_path):
    """A Ray worker killed (SIGKILL) while it reads a building that is a named
    pipe nobody writes yet: Ray reruns the task on another worker, which gets
    the data once the test writes it, and the table has every building once
    with the numbers of the local fit."""
    psutil = _require("psutil")
    paths = [p for p in files(folder) if "house1" not in p]
    pipe = tmp_path / "house1.csv"
    os.mkfifo(pipe)
    result = {}
    fit = threading.Thread(target=lambda: result.update(table=fsid.fleet.fit_ray(paths + [str(pipe)], **OPTS)))
    fit.start()
    # The task that opens the pipe blocks there (a FIFO's open waits for a
    # writer); the others end: wait until one Ray task alone runs, for 2 s.
    victim, alone_since, deadline = None, None, time.monotonic() + 60
    while victim is None and time.monotonic() < deadline:
        time.sleep(0.25)
        running = [p for p in psutil.process_iter(["cmdline"]) if _runs_a_fleet_task(p)]
        alone_since = (alone_since or time.monotonic()) if len(running) == 1 else None
        if alone_since and time.monotonic() - alone_since > 2:
            victim = running[0]
    if victim is not None:
        victim.kill()
        # Gone before the pipe is opened for writing: a writer's open pairs
        # with whichever reader waits, and the dying one would break the pipe.
        try:
            victim.wait(timeout=30)
        except psutil.NoSuchProcess:
            pass
    with open(pipe, "w") as w:  # blocks until the rerun task opens it
        w.write((folder / "house1.csv").read_text())
    assert victim is not None, "no Ray task was left waiting on the pipe"
    fit.join(120)
    assert not fit.is_alive(), "fit_ray did not finish after the rerun"
    table = result["table"]
    assert list(table.building) == list(local.building)
    good = local.error == ""
    for col in NUMBERS:
        np.testing.assert_allclose(table[col][good], local[col][good], rtol=1e-12, err_msg=col)


def _runs_a_fleet_task(p) -> bool:
    """A Ray worker running fit_ray's task (Ray titles it ``ray::<function>``)."""
    cmd = p.info.get("cmdline") or []
    return bool(cmd) and cmd[0].startswith("ray::_fit_files_on")
