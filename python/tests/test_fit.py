"""fsid.fit from a notebook: the Dutch house blg_1 read with pandas and
fitted as `fsid fit` fits the same file, to 1e-9; the model read back, validated,
simulated and predicted."""

import json
import math
import subprocess

import numpy as np
import pandas as pd
import pytest

import fsid
from conftest import DATA

BLG1 = DATA / "measured" / "dutch_house_blg1" / "blg_1.csv"
TRAIN = ("2021-11-22", "2021-12-13")
VALIDATE = ("2021-12-13 00:00", None)


def blg1() -> pd.DataFrame:
    """As a notebook would: read, rename to fsid's convention, kW/m2 to W/m2."""
    df = pd.read_csv(BLG1, sep=";", float_precision="round_trip")
    df = df.rename(columns={"t": "time", "yTi": "T_house", "Thm": "Thm_house", "Ps": "Isol"})
    df["Isol"] = df["Isol"] * 1000
    return df


def close(a, b, at=""):
    """The same JSON; numbers within 1e-9 relative."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), at
        for k in a:
            close(a[k], b[k], f"{at}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), at
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{at}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), f"{at}: {a} != {b}"
    else:
        assert a == b, at


@pytest.fixture(scope="module")
def cli_model(tmp_path_factory, fsid_bin):
    out = tmp_path_factory.mktemp("cli") / "model.json"
    subprocess.run(
        [fsid_bin, "fit", str(BLG1), "--delimiter", ";", "--time", "t",
         "--rename", "yTi=T_house", "--rename", "Thm=Thm_house", "--rename", "Ps=Isol",
         "--scale", "Isol=1000", "--train", "2021-11-22..2021-12-13",
         "--validate", "2021-12-13 00:00..", "--structure", "Ti,TiTe", "-q", "-o", str(out)],
        check=True,
    )
    return json.loads(out.read_text())


@pytest.fixture(scope="module")
def model():
    return fsid.fit(blg1(), structures=["Ti", "TiTe"], train=TRAIN, validate=VALIDATE)


def test_the_python_fit_is_the_cli_fit(model, cli_model):
    mine = json.loads(model.to_json())
    for m in (mine, cli_model):
        m.pop("fsid_version")
        m.pop("data")  # the CLI names its file and hashes it; a DataFrame has neither
        for a in m["zones"]["house"]["attempts"]:
            a.pop("seconds")
    close(mine, cli_model)
    assert model.structures == {"house": cli_model["zones"]["house"]["chosen"]}


def test_the_model_reads_back_and_reports(model):
    back = fsid.Model.from_json(model.to_json())
    assert back.to_json() == model.to_json()
    p = model.parameters
    assert list(p.columns) == ["value", "std_err", "lower", "upper", "at_bound", "fixed"]
    chosen = model.structures["house"]
    attempts = model.attempts
    row = attempts[attempts.chosen].iloc[0]
    assert row.structure == chosen
    assert model.log_likelihood["house"] == row.log_likelihood
    assert model.bic["house"] == row.bic
    inside = p[~p.at_bound]
    assert (inside["lower"] <= inside["value"]).all() and (inside["value"] <= inside["upper"]).all()
    # Ci is held (a medium-temperature heating has no heat scale): no standard error.
    assert p.loc[("house", "Ci"), "fixed"] and np.isnan(p.loc[("house", "Ci"), "std_err"])
    free = p.loc[~p.fixed & ~p.at_bound, "std_err"]
    assert free.notna().any() and (free.dropna() > 0).all()


def test_validate_scores_the_validation_window_as_the_model_recorded(model):
    v = model.validate(blg1())
    chosen = model._chosen("house")
    # The fit scored the same rows the same way: figure 4 as recorded in model.json.
    for k in ("rmse_sim_train", "rmse_sim_validation", "rmse_one_step", "rmse_kalman_updated"):
        assert math.isclose(v.loc["house", k], chosen["scores"][k], rel_tol=1e-12), k
    assert 0 <= v.loc["house", "ljung_box_p_value"] <= 1
    assert v.loc["house", "ncpbes"] >= 0


def test_predict_and_simulate_follow_the_measurements(model):
    df = blg1()
    pred = model.predict(df)
    sim = model.simulate(df)
    y = df["T_house"].to_numpy()
    ok = np.isfinite(y)
    one_step = np.sqrt(np.mean((pred["T_house_one_step"].to_numpy()[ok] - y[ok]) ** 2))
    updated = np.sqrt(np.mean((pred["T_house_updated"].to_numpy()[ok] - y[ok]) ** 2))
    simulated = np.sqrt(np.mean((sim["T_house"].to_numpy()[ok] - y[ok]) ** 2))
    # The filter that sees each measurement beats the one-step prediction, which beats a pure simulation.
    assert updated < one_step < simulated
    # Over the training rows the simulation and the one-step RMSE are the model's recorded ones.
    n = int(np.searchsorted(pred.index.to_numpy(), model.json["train"]["to"]))
    s = sim["T_house"].to_numpy()[:n] - y[:n]
    assert math.isclose(np.sqrt(np.nanmean(s**2)), model._chosen("house")["scores"]["rmse_sim_train"], rel_tol=1e-9)
    e = pred["T_house_one_step"].to_numpy()[:n] - y[:n]
    assert math.isclose(np.sqrt(np.nanmean(e**2)), model._chosen("house")["one_step_rmse"], rel_tol=1e-9)


def same_fit(a, b):
    """The same zones and windows, the fit times aside."""
    a, b = json.loads(a.to_json()), json.loads(b.to_json())
    for m in (a, b):
        for at in m["zones"]["house"]["attempts"]:
            at.pop("seconds")
    assert a["zones"] == b["zones"]
    assert a["train"] == b["train"] and a["validate"] == b["validate"]


def test_a_datetime_index_is_a_time_column(model):
    df = blg1()
    df.index = pd.DatetimeIndex(pd.to_datetime(df.pop("time")))
    same_fit(fsid.fit(df, structures=["Ti", "TiTe"], train=TRAIN, validate=VALIDATE), model)


def test_a_polars_frame_fits_as_the_pandas_one(model):
    import polars as pl  # a test requirement, not a dependency of fsid
    df = blg1()
    df["time"] = pd.to_datetime(df["time"])
    same_fit(fsid.fit(pl.from_pandas(df), structures=["Ti", "TiTe"], train=TRAIN, validate=VALIDATE), model)
