"""Bad input as a notebook meets it: InputError naming column and row, as the CLI's line; ValueError for arguments."""

import numpy as np
import pandas as pd
import pytest

import fsid


def house(n=1344, seed=1):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 900.0
    ta = 5 + 3 * np.sin(t / 86400 * 2 * np.pi)
    q = rng.choice([0.0, 2000.0], size=n)
    ti = np.empty(n)
    ti[0] = 20
    for k in range(1, n):
        ti[k] = ti[k - 1] + 900 * ((ta[k - 1] - ti[k - 1]) / (0.01 * 5e6) + q[k - 1] / 5e6)
    return pd.DataFrame({"time": t, "Ta": ta, "Isol": 0 * t, "Q_living": q, "T_living": ti + rng.normal(0, 0.05, n)})


def test_a_missing_column_is_named():
    df = house().drop(columns=["Ta"])
    with pytest.raises(fsid.InputError, match=r"^missing column `Ta`$"):
        fsid.fit(df, structures="Ti", starts=1)


def test_a_missing_heating_column_is_the_cli_line():
    df = house().drop(columns=["Q_living"])
    with pytest.raises(fsid.InputError, match="zone `living` has no heating column: expected `Q_living` \\(W\\)"):
        fsid.fit(df, structures="Ti", starts=1)


def test_a_non_numeric_column_names_its_row():
    df = house()
    df["Ta"] = df["Ta"].astype(object)
    df.loc[5, "Ta"] = "cold"
    with pytest.raises(fsid.InputError, match=r"^column `Ta`, row 6: `cold` is not a number \(dtype object\)$"):
        fsid.fit(df, structures="Ti", starts=1)


def test_a_non_numeric_column_nobody_uses_is_no_error():
    df = house()
    df["note"] = "a comment"
    m = fsid.fit(df, structures="Ti", starts=1)
    assert m.structures == {"living": "Ti"}


def test_time_going_backwards_names_the_row():
    df = house()
    df.loc[10, "time"] = df.loc[8, "time"]
    with pytest.raises(fsid.InputError, match=r"^column `time`, row 11: time 7200 does not come after the previous row's 8100; rows must be in time order$"):
        fsid.fit(df, structures="Ti", starts=1)


def test_a_gap_in_an_input_names_column_and_row():
    df = house()
    df.loc[3, "Q_living"] = np.nan
    with pytest.raises(fsid.InputError, match=r"^column `Q_living`, row 4: missing value in an input"):
        fsid.fit(df, structures="Ti", starts=1)


def test_bad_arguments_are_value_errors():
    df = house()
    with pytest.raises(ValueError, match="unknown structure"):
        fsid.fit(df, structures=["TiXx"])
    with pytest.raises(ValueError, match="starts"):
        fsid.fit(df, starts=0)
    with pytest.raises(ValueError, match="select `best`"):
        fsid.fit(df, select="best")
    with pytest.raises(ValueError, match="select cv needs a validation window"):
        fsid.fit(df, select="cv", validate="none")
    with pytest.raises(ValueError, match="overlaps"):
        fsid.fit(df, train=(0, 600000), validate=(500000, None))
    with pytest.raises(ValueError, match="pandas or polars"):
        fsid.fit({"time": [0, 1]})


def test_a_damaged_model_json_is_an_input_error():
    m = fsid.fit(house(), structures="Ti", starts=1)
    text = m.to_json().replace(f'"format": {fsid.FORMAT}', '"format": 9')
    with pytest.raises(fsid.InputError, match="format 9, written by a newer fsid"):
        fsid.Model.from_json(text)
    with pytest.raises(fsid.InputError, match="^not an fsid model file"):
        fsid.Model.from_json("{}")
