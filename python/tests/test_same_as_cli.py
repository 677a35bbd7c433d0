"""The CLI and the Python package call one application layer (app/): the
same file read by the same reader gives the same fit, the same validation
scores and, when it is bad, the same line naming the file, row or column."""

import json
import subprocess

import numpy as np
import pandas as pd
import pytest

import fsid
from test_errors import house

OPTS = dict(structures="Ti,TiTe", starts=2)
CLI_OPTS = ["--structure", "Ti,TiTe", "--starts", "2"]

HEADER = "time,Ta,Isol,T_living,Q_living\n"
BAD = {
    "ragged.csv": (HEADER + "0,1,0,20,0\n900,1,0,20\n").encode(),
    "quote.csv": (HEADER + '0,1,0,20,0\n900,"1,0,20,0\n').encode(),
    "utf16.csv": (HEADER + "0,1,0,20,0\n900,1,0,20,0\n").encode("utf-16"),
    "header_only.csv": HEADER.encode(),
    "backwards.csv": (HEADER + "0,1,0,20,0\n900,1,0,20,0\n600,1,0,20,0\n").encode(),
    # Quoted text holding commas: the delimiter is sniffed outside quotes.
    "semicolons.csv": ('"time";"a,b";"c,d"\n0;1;2\n').encode(),
}


def cli_error(fsid_bin, args, cwd):
    out = subprocess.run([fsid_bin, *args], cwd=cwd, capture_output=True, text=True)
    assert out.returncode == 1, out.stderr
    lines = [l for l in out.stderr.splitlines() if not l.startswith("warning:")]
    assert len(lines) == 1 and lines[0].startswith("error: "), out.stderr
    return lines[0][len("error: "):]


@pytest.mark.parametrize("name", sorted(BAD))
def test_a_bad_file_gives_the_same_line_in_the_cli_and_in_python(fsid_bin, tmp_path, name):
    path = tmp_path / name
    path.write_bytes(BAD[name])
    cli = cli_error(fsid_bin, ["fit", str(path), *CLI_OPTS, "-o", str(tmp_path / "m.json")], tmp_path)
    table = fsid.fleet.fit_paths([str(path)], **OPTS)
    assert list(table.error) == [cli]
    assert str(path) in cli


def test_a_good_file_gives_the_same_fit_and_validation_in_the_cli_and_in_python(fsid_bin, tmp_path):
    df = house()
    path = tmp_path / "house.csv"
    df.to_csv(path, index=False, float_format="%.17g")
    subprocess.run(
        [fsid_bin, "fit", str(path), *CLI_OPTS, "-o", str(tmp_path / "model.json"), "-q"], check=True
    )
    model = json.loads((tmp_path / "model.json").read_text())
    chosen = model["zones"]["living"]["chosen"]
    attempt = next(a for a in model["zones"]["living"]["attempts"] if a["structure"] == chosen)
    table = fsid.fleet.fit_paths([str(path)], **OPTS)
    assert list(table.structure) == [chosen]
    np.testing.assert_allclose(table.log_likelihood[0], attempt["log_likelihood"], rtol=1e-12)
    subprocess.run(
        [fsid_bin, "validate", str(tmp_path / "model.json"), str(path), "--out", str(tmp_path / "rep"), "-q"],
        check=True,
    )
    cli = json.loads((tmp_path / "rep" / "validate.json").read_text())["zones"]["living"]
    py = fsid.Model.load(str(tmp_path / "model.json")).validate(pd.read_csv(path, float_precision="round_trip"))
    for key in ["rmse_sim_train", "rmse_sim_validation", "rmse_one_step", "rmse_kalman_updated", "ncpbes"]:
        np.testing.assert_allclose(py.loc["living", key], cli[key], rtol=1e-12, err_msg=key)
    np.testing.assert_allclose(py.loc["living", "ljung_box_p_value"], cli["ljung_box"]["p_value"], rtol=1e-12)


def test_data_sampled_otherwise_than_the_model_is_refused_by_both(fsid_bin, tmp_path):
    """Python's validate had no sampling-time check; the shared loop has the CLI's."""
    df = house()
    path = tmp_path / "house.csv"
    df.to_csv(path, index=False, float_format="%.17g")
    subprocess.run([fsid_bin, "fit", str(path), *CLI_OPTS, "-o", str(tmp_path / "model.json"), "-q"], check=True)
    half = df.iloc[::2].reset_index(drop=True)
    half_path = tmp_path / "half.csv"
    half.to_csv(half_path, index=False, float_format="%.17g")
    cli = cli_error(fsid_bin, ["validate", str(tmp_path / "model.json"), str(half_path)], tmp_path)
    with pytest.raises(fsid.InputError) as e:
        fsid.Model.load(str(tmp_path / "model.json")).validate(half)
    model = str(tmp_path / "model.json")
    assert cli == f"{half_path}: " + str(e.value).replace("the model", model), (cli, str(e.value))
    assert "sampled every 1800 s" in cli


def cli_defaults(fsid_bin, command):
    """``--flag``'s ``[default: V]`` in ``fsid COMMAND --help``, by keyword."""
    out = subprocess.run([fsid_bin, *command.split(), "--help"], capture_output=True, text=True, check=True)
    found, flag = {}, None
    for line in out.stdout.splitlines():
        words = line.strip().split()[:2]  # `-o, --output <OUTPUT>` or `--days <DAYS>`
        named = [w for w in words if w.startswith("--")]
        if named:
            flag = named[0][2:].replace("-", "_")
        elif words and words[0].startswith("-") and len(words[0]) == 3:
            flag = None  # a short flag alone
        if "[default: " in line and flag:
            found[flag] = line.split("[default: ", 1)[1].split("]", 1)[0]
    return found


@pytest.mark.parametrize(
    "command, function, keywords",
    [
        ("fit", fsid.fit, ["starts", "seed", "alpha"]),
        ("excite", fsid.excite, ["days", "step", "seed", "noise", "power"]),
        ("deploy-mpc", fsid.deploy_mpc, ["days", "noise", "seed"]),
        ("fleet excite", fsid.fleet.excite, ["days", "step", "seed", "noise"]),
    ],
)
def test_python_keywords_default_to_the_clis_values(fsid_bin, command, function, keywords):
    """Each keyword's default is its flag's, both from the Rust settings'
    ``Default``: a user who moves between them gets the same run."""
    import inspect

    flags = cli_defaults(fsid_bin, command)
    signature = inspect.signature(function).parameters
    for k in keywords:
        assert k in flags, (command, k, flags)
        assert float(signature[k].default) == float(flags[k]), (command, k)
    if command == "fit":
        assert signature["gains"].default == flags["gains"]
    if command == "fleet excite":
        assert float(signature["start_day"].default) == float(flags["start"])
    if command == "deploy-mpc":
        assert fsid._start_seconds(signature["start"].default) == fsid._start_seconds(flags["start"])
        mpc = fsid._D["mpc"]
        for k in ["step", "horizon", "checkpoints", "weight", "comfort_probability", "observer_noise", "p0"]:
            assert float(mpc[k]) == float(flags[k]), k
