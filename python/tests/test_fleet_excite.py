"""fsid.fleet.excite against the CLI's `fsid fleet excite`: the same houses
(truth table and data) for the same seed, and its bad keywords refused."""

import json
import subprocess

import numpy as np
import pandas as pd
import pytest

import fsid

RUN = dict(seed=3, days=2.0, step=1800.0)


def test_the_same_fleet_as_the_cli(fsid_bin, tmp_path):
    subprocess.run(
        [fsid_bin, "-q", "fleet", "excite", "3", "--seed", "3", "--days", "2", "--step", "1800",
         "--out", str(tmp_path / "f")],
        check=True,
    )
    cli_truth = json.loads((tmp_path / "f" / "fleet_truth.json").read_text())
    houses, truth = fsid.fleet.excite(3, **RUN)
    assert list(truth.columns) == list(cli_truth[0].keys())
    # Exactly the CLI's values: JSON numbers round-trip f64 exactly.
    assert truth.to_dict(orient="records") == cli_truth
    assert sorted(houses) == ["house_0001", "house_0002", "house_0003"]
    for name, df in houses.items():
        cli = pd.read_csv(tmp_path / "f" / f"{name}.csv")
        assert list(df.columns) == list(cli.columns)
        assert len(df) == len(cli) == 2 * 48
        # The CSV is rounded to 0.1 mK (1 mK for Ta, 0.01 for Isol and heat).
        np.testing.assert_allclose(df.to_numpy(), cli.to_numpy(), rtol=0, atol=0.006)
        assert df["time"].iloc[0] == 7 * 86_400.0


def test_house_two_of_a_fleet_of_two_is_house_two_of_three():
    two, t2 = fsid.fleet.excite(2, **RUN, threads=1)
    three, t3 = fsid.fleet.excite(3, **RUN)
    assert t2.iloc[1].to_dict() == t3.iloc[1].to_dict()
    pd.testing.assert_frame_equal(two["house_0002"], three["house_0002"])


@pytest.mark.parametrize(
    "kwargs, named",
    [
        (dict(count=0), "count"),
        (dict(count=2, days=-1.0), "days"),
        (dict(count=2, start_day=0.0), "start_day"),
        (dict(count=2, noise=-0.5), "noise"),
        (dict(count=2, seed=-1), "seed"),
    ],
)
def test_a_bad_keyword_is_a_value_error_naming_it(kwargs, named):
    with pytest.raises(ValueError, match=f"^{named} "):
        fsid.fleet.excite(**kwargs)
