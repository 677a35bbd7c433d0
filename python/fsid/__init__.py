"""fsid in Python: grey-box RC models of buildings by Kalman-filter maximum
likelihood, on pandas or polars DataFrames.

A DataFrame follows fsid's column convention: a ``time`` column (seconds, or
timestamps) or a DatetimeIndex, ``T_<zone>`` measured temperatures (degC,
gaps allowed), ``Q_<zone>`` heat (W) or ``Thm_<zone>`` medium temperature or
``U_<zone>`` a heating signal, ``Ta`` ambient (degC), ``Isol`` irradiance
(W/m2). The numbers go to Rust as float64 arrays and every computation runs
with the GIL released. ``fit`` writes the same model.json as ``fsid fit``; ``excite`` makes the
data ``fsid excite`` makes and ``deploy_mpc`` runs ``fsid deploy-mpc``'s
loops (the same Rust code, on the emulator's house).
"""

from __future__ import annotations

import json
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
import pandas as pd

from . import _fsid
from ._fsid import InputError

__all__ = ["fit", "excite", "deploy_mpc", "Model", "InputError", "structures", "FORMAT", "fleet"]

FORMAT: int = _fsid.FORMAT

# Every keyword default below, from the Rust settings' `Default`s (their only
# source): `help(fsid.fit)` shows the values `fsid fit --help` shows.
_D: Dict[str, Dict[str, Any]] = _fsid.defaults()


def structures() -> List[str]:
    """The names of every structure fsid can fit (``Ti``, ``TiTe``, ...)."""
    return list(_fsid.structures())


def _is_polars(df: Any) -> bool:
    return type(df).__module__.split(".")[0] == "polars"


def _seconds(values: Any, name: str) -> Tuple[np.ndarray, bool]:
    """A time column as float seconds (since the epoch for timestamps), and whether it held timestamps."""
    if isinstance(values, (pd.Series, pd.Index)) and isinstance(values.dtype, pd.DatetimeTZDtype):
        return pd.DatetimeIndex(values).tz_convert("UTC").tz_localize(None).asi8 / 1e9, True
    arr = np.asarray(values)
    if np.issubdtype(arr.dtype, np.datetime64):
        return arr.astype("datetime64[ns]").astype(np.int64) / 1e9, True
    if np.issubdtype(arr.dtype, np.number) and not np.issubdtype(arr.dtype, np.bool_):
        return arr.astype(np.float64), False
    parsed = pd.to_datetime(pd.Series(arr), errors="coerce", utc=True)
    bad = np.flatnonzero(parsed.isna().to_numpy())
    if bad.size:
        k = int(bad[0])
        raise InputError(
            f"column `{name}`, row {k + 1}: `{arr[k]}` is not a time (seconds or a timestamp)"
        )
    return parsed.dt.tz_localize(None).astype("int64").to_numpy() / 1e9, True


def _numbers(values: Any, name: str):
    """A column as float64, or the line saying which row is not a number."""
    arr = np.asarray(values)
    if arr.dtype.kind in "fiub":
        return np.ascontiguousarray(arr, dtype=np.float64)
    coerced = pd.to_numeric(pd.Series(arr), errors="coerce").to_numpy(dtype=np.float64)
    given = pd.notna(pd.Series(arr)).to_numpy()
    bad = np.flatnonzero(given & np.isnan(coerced))
    if bad.size:
        k = int(bad[0])
        return f"column `{name}`, row {k + 1}: `{arr[k]}` is not a number (dtype {arr.dtype})"
    return coerced


class _Frame:
    """A DataFrame's time and columns as fsid reads them."""

    def __init__(self, df: Any):
        if _is_polars(df):
            names = list(df.columns)
            get = lambda c: df.get_column(c).to_numpy()  # noqa: E731
            index = None
        elif isinstance(df, pd.DataFrame):
            names = [str(c) for c in df.columns]
            get = lambda c: df[c]  # noqa: E731
            index = df.index
        else:
            raise ValueError(f"expected a pandas or polars DataFrame, not {type(df).__name__}")
        if "time" in names:
            self.time, self.timestamps = _seconds(get("time"), "time")
            names.remove("time")
        elif isinstance(index, pd.DatetimeIndex):
            self.time, self.timestamps = _seconds(index, "time")
        else:
            raise InputError("missing column `time` (seconds or timestamps), and no DatetimeIndex")
        self.time = np.ascontiguousarray(self.time, dtype=np.float64)
        self.names = names
        self.columns = [_numbers(get(c), c) for c in names]

    def seconds(self, t: Any) -> float:
        """A window's end as the time column counts: seconds, or a timestamp."""
        if self.timestamps and not isinstance(t, (int, float, np.number)):
            ts = pd.Timestamp(t)
            if ts.tzinfo is not None:
                ts = ts.tz_convert("UTC").tz_localize(None)
            return ts.value / 1e9
        return float(t)

    def rows(self, window: Any, what: str) -> Tuple[int, int]:
        """The rows ``from <= time < to`` of ``(from, to)``, either end None for open."""
        try:
            t0, t1 = window
        except (TypeError, ValueError):
            raise ValueError(f"{what}: expected (from, to), not {window!r}") from None
        lo = -np.inf if t0 is None else self.seconds(t0)
        hi = np.inf if t1 is None else self.seconds(t1)
        a = int(np.searchsorted(self.time, lo, side="left"))
        b = int(np.searchsorted(self.time, hi, side="left"))
        if a >= b:
            raise ValueError(f"{what} {window!r} holds no rows")
        return a, b


def _windows(frame: _Frame, train: Any, validate: Any):
    """(train rows, validation rows, whole) as ``fsid fit``'s --train and --validate."""
    n = len(frame.time)
    if isinstance(validate, str):
        if validate != "none":
            raise ValueError(f"validate {validate!r}: expected (from, to), None or 'none'")
        return (frame.rows(train, "train") if train is not None else None), None, True
    t = frame.rows(train, "train") if train is not None else None
    v = frame.rows(validate, "validate") if validate is not None else None
    if t is None and v is None:
        return None, None, False

    def rest(w, what):
        if w[1] < n:
            return (w[1], n)
        if w[0] > 0:
            return (0, w[0])
        raise ValueError(f"{what} covers all the data: give the other window too")

    if v is None:
        v = rest(t, "train")
    if t is None:
        t = rest(v, "validate")
    if v[0] < t[1] and t[0] < v[1]:
        raise ValueError("the validation window overlaps the training window: validate on data the fit has not seen")
    return t, v, False


def _holds(hold: Any) -> List[Tuple[Optional[str], str]]:
    if hold is None:
        return []
    if isinstance(hold, str):
        return [(None, hold)]
    if isinstance(hold, dict):
        return [(k, v) for k, v in hold.items()]
    raise ValueError("hold: 'zoh', 'foh' or a dict {input: 'zoh'|'foh'}")


def _names(x: Any, what: str) -> List[str]:
    if x is None:
        return []
    if isinstance(x, str):
        return [s for s in x.split(",") if s]
    if all(isinstance(s, str) for s in x):
        return list(x)
    raise ValueError(f"{what}: a name or a list of names")


def _fit_options(
    zone: Any = None,
    structures: Any = None,
    starts: int = _D["fit"]["starts"],
    seed: int = _D["fit"]["seed"],
    select: Optional[str] = None,
    alpha: float = _D["fit"]["alpha"],
    x0_sigma: float = _D["fit"]["x0_sigma"],
    hold: Any = None,
    gain: Optional[Sequence[str]] = None,
    gains: str = _D["fit"]["gains"],
    timestamps: bool = False,
) -> dict:
    """The fit's keywords as the Rust half takes them (one dict, built once
    for ``fit`` and the fleet's calls alike)."""
    return dict(
        zones=_names(zone, "zone"),
        structures=_names(structures, "structures"),
        starts=int(starts),
        seed=int(seed),
        select=select,
        alpha=float(alpha),
        x0_sigma=float(x0_sigma),
        holds=_holds(hold),
        gain=list(gain or []),
        gains=str(gains),
        timestamps=bool(timestamps),
    )


def fit(
    df: Any,
    zone: Any = None,
    structures: Any = None,
    train: Any = None,
    validate: Any = None,
    starts: int = _D["fit"]["starts"],
    seed: int = _D["fit"]["seed"],
    hold: Any = None,
    select: Optional[str] = None,
    alpha: float = _D["fit"]["alpha"],
    x0_sigma: float = _D["fit"]["x0_sigma"],
    gain: Optional[Sequence[str]] = None,
    gains: str = _D["fit"]["gains"],
) -> "Model":
    """Fit every zone of ``df`` (or those named by ``zone``) as ``fsid fit`` does.

    ``structures``: names such as ``["Ti", "TiTe"]`` (default the paper's six);
    ``train``/``validate``: ``(from, to)`` in the time column's terms (seconds,
    or timestamps), either end ``None``; ``validate="none"`` fits the whole
    record; the defaults are the first and second half. ``hold``: ``"foh"`` or
    ``{"Ta": "foh"}``. ``select``: ``"cv"``, ``"lr"`` or ``"bic"``.
    ``gains``: ``"none"``, ``"daily"`` or ``"weekly"``, a learned profile of
    heat no column measures (``fsid fit --gains``; ``Model.gains_profile``).

    Raises ``fsid.InputError`` for data fsid cannot use (naming column and
    row), ``ValueError`` for a bad argument.
    """
    if not isinstance(starts, (int, np.integer)) or starts < 1:
        raise ValueError(f"starts {starts!r}: a whole number >= 1")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed {seed!r}: a whole number >= 0")
    frame = _Frame(df)
    t, v, whole = _windows(frame, train, validate)
    options = _fit_options(
        zone, structures, starts, seed, select, alpha, x0_sigma, hold, gain, gains, frame.timestamps
    )
    text = _fsid.fit(frame.time, frame.names, frame.columns, t, v, whole, options)
    return Model(text, _checked=True)


class Model:
    """A fitted building: model.json as fsid writes and reads it."""

    def __init__(self, text: str, _checked: bool = False):
        if not _checked:
            _fsid.check_model(text)
        # Kept as given: to_json() returns the very text read or written.
        self._text = text
        self.json: Dict[str, Any] = json.loads(self._text)

    @classmethod
    def from_json(cls, text: str) -> "Model":
        """Read model.json text (the CLI's or ``to_json``'s), checked as the CLI checks it."""
        return cls(text)

    @classmethod
    def load(cls, path: str) -> "Model":
        """Read a model.json file."""
        with open(path, encoding="utf-8") as f:
            return cls(f.read())

    def to_json(self) -> str:
        """The model.json text, exactly as ``fsid fit`` would write it."""
        return self._text

    def save(self, path: str) -> None:
        """Write model.json to ``path``."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self._text)

    @property
    def zones(self) -> List[str]:
        """The zones fitted."""
        return list(self.json["zones"])

    @property
    def structures(self) -> Dict[str, str]:
        """The chosen structure of each zone."""
        return {z: v["chosen"] for z, v in self.json["zones"].items()}

    def _chosen(self, zone: str) -> Dict[str, Any]:
        z = self.json["zones"][zone]
        return next(a for a in z["attempts"] if a["structure"] == z["chosen"])

    @property
    def attempts(self) -> pd.DataFrame:
        """Every structure tried, per zone: lnL, AIC, BIC, RMSEs, flags, and which was chosen."""
        rows = []
        for zone, z in self.json["zones"].items():
            for a in z["attempts"]:
                rows.append(
                    {
                        "zone": zone,
                        "structure": a["structure"],
                        "chosen": a["structure"] == z["chosen"],
                        "n_states": a["n_states"],
                        "n_parameters": a["n_parameters"],
                        "log_likelihood": a["log_likelihood"],
                        "aic": a["aic"],
                        "bic": a["bic"],
                        "one_step_rmse": a["one_step_rmse"],
                        **a["scores"],
                        "flags": [f["kind"] for f in a["flags"]],
                        "seconds": a["seconds"],
                    }
                )
        return pd.DataFrame(rows)

    @property
    def parameters(self) -> pd.DataFrame:
        """The chosen structures' parameters, indexed by (zone, parameter): value, std_err, lower, upper, at_bound, fixed."""
        rows = []
        for zone in self.zones:
            for name, p in self._chosen(zone)["parameters"].items():
                rows.append({"zone": zone, "parameter": name, **p})
        df = pd.DataFrame(rows)
        df["std_err"] = df["std_err"].astype(float)
        return df.set_index(["zone", "parameter"])

    @property
    def gains_profile(self) -> Optional[pd.DataFrame]:
        """Each zone's learned gains profile (``fit(gains="daily"|"weekly")``),
        W into its air hour by hour (24 hours from 00:00, or 168 from Monday
        00:00), one column per zone; ``None`` for a model without one."""
        profiles = {
            z: self.json["zones"][z]["gains_profile"]["hourly"]
            for z in self.zones
            if self.json["zones"][z].get("gains_profile")
        }
        if not profiles:
            return None
        df = pd.DataFrame(profiles)
        df.index.name = "hour"
        return df

    def _chosen_stat(self, key: str) -> pd.Series:
        return pd.Series({z: self._chosen(z)[key] for z in self.zones}, name=key)

    @property
    def log_likelihood(self) -> pd.Series:
        """lnL (with the 2 pi constant) of each zone's chosen structure."""
        return self._chosen_stat("log_likelihood")

    @property
    def aic(self) -> pd.Series:
        return self._chosen_stat("aic")

    @property
    def bic(self) -> pd.Series:
        return self._chosen_stat("bic")

    def _rows_of(self, frame: _Frame, window: Optional[Dict[str, float]]) -> Optional[Tuple[int, int]]:
        if window is None:
            return None
        a = int(np.searchsorted(frame.time, window["from"], side="left"))
        b = int(np.searchsorted(frame.time, window["to"], side="left"))
        return (a, b) if a < b else None

    def validate(self, df: Any, window: Any = None, in_sample: bool = False) -> pd.DataFrame:
        """The paper's figure-4 RMSEs (K) and residual diagnostics per zone, as ``fsid validate``.

        Scored on ``window`` ``(from, to)``, else the model's validation
        window; ``in_sample=True`` scores the training window. Where ``df``
        holds a zone's noise-free temperature (``Ttrue_<zone>``, as
        ``fsid.excite`` gives), also ``rmse_kalman_updated_truth`` and
        ``rmse_measured_truth``: the updated output and the measurement
        against it.
        """
        frame = _Frame(df)
        train = self._rows_of(frame, self.json["train"])
        if train is None:
            raise InputError("the data hold none of the model's training window")
        if in_sample:
            scored = train
        elif window is not None:
            scored = frame.rows(window, "window")
        else:
            scored = self._rows_of(frame, self.json.get("validate"))
            if scored is None:
                raise ValueError("the model has no validation window in these data: give window=(from, to) or in_sample=True")
        if not in_sample and scored[0] < train[1] and train[0] < scored[1]:
            raise ValueError("the validation window overlaps the model's training window")
        out = _fsid.validate(self._text, frame.time, frame.names, frame.columns, train, scored)
        table = pd.DataFrame.from_dict(out, orient="index")
        table.insert(0, "structure", [self.structures[z] for z in table.index])
        table.index.name = "zone"
        return table

    def _runs(self, df: Any):
        frame = _Frame(df)
        index = pd.Index(frame.time, name="time")
        return index, _fsid.simulate(self._text, frame.time, frame.names, frame.columns)

    def simulate(self, df: Any) -> pd.DataFrame:
        """Each zone's pure simulation over ``df``'s inputs, from the estimated initial state at its first row."""
        index, runs = self._runs(df)
        return pd.DataFrame({f"T_{z}": np.asarray(r[0]) for z, r in runs.items()}, index=index)

    def predict(self, df: Any) -> pd.DataFrame:
        """The Kalman filter over ``df``: one-step predictions ``T_<zone>_one_step`` and updated outputs ``T_<zone>_updated``."""
        index, runs = self._runs(df)
        cols: Dict[str, np.ndarray] = {}
        for z, r in runs.items():
            cols[f"T_{z}_one_step"] = np.asarray(r[1])
            cols[f"T_{z}_updated"] = np.asarray(r[2])
        return pd.DataFrame(cols, index=index)

    def __repr__(self) -> str:
        chosen = ", ".join(f"{z}: {s}" for z, s in self.structures.items())
        return f"<fsid.Model {chosen}>"


def _frame(names: List[str], arrays: List[np.ndarray]) -> pd.DataFrame:
    """Columns made in Rust as a DataFrame, without copying them again."""
    return pd.DataFrame(dict(zip(names, arrays)), copy=False)


def excite(
    days: float = _D["excite"]["days"],
    step: float = _D["excite"]["step"],
    building: Optional[str] = None,
    weather: Optional[str] = None,
    seed: int = _D["excite"]["seed"],
    start_day: float = _D["excite"]["start_day"],
    noise: float = _D["excite"]["noise"],
    sensor: str = "living",
    band: Tuple[float, float] = _D["excite"]["band"],
    power: float = _D["excite"]["power"],
) -> pd.DataFrame:
    """Identification data from fsid's emulator, as ``fsid excite`` makes them.

    ``days`` of samples every ``step`` s from day ``start_day`` of the
    weather's year, after a day of warm-up, under the identification
    thermostat (``power`` W on below ``band[0]`` degC in ``sensor``'s zone,
    off above ``band[1]``). ``building``: a house TOML (default the shipped
    house), ``weather``: an EPW/TMY file (default Uccle). Columns ``time``
    (s), ``Ta``, ``Isol``, ``T_<zone>`` (with seeded noise of ``noise``
    degC), ``Q_<zone>`` (mean W over the next step), ``Ttrue_<zone>``; the
    values as computed (``fsid excite``'s CSV rounds them to 0.1 mK, 1 mK
    for Ta, 0.01 for Isol and Q; its Parquet does not).
    """
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed {seed!r}: a whole number >= 0")
    lo, hi = band
    names, arrays = _fsid.excite(
        float(days), float(step), _path(building), _path(weather), int(seed),
        float(start_day), float(noise), str(sensor), (float(lo), float(hi)), float(power),
    )
    return _frame(names, arrays)


def _path(p: Any) -> Optional[str]:
    return None if p is None else str(p)


def _start_seconds(start: Any) -> float:
    """``MM-DD`` or a day of the year (1 to 365), as ``fsid deploy-mpc --start``: s of the year."""
    if isinstance(start, bool) or not isinstance(start, (str, int, float, np.integer, np.floating)):
        raise ValueError(f"start {start!r}: expected MM-DD (such as 12-01) or a day of the year (1 to 365)")
    return _fsid.start_seconds(str(start))


def deploy_mpc(
    model: Any,
    start: Any = _D["deploy"]["start_day"],
    days: float = _D["deploy"]["days"],
    building: Optional[str] = None,
    weather: Optional[str] = None,
    baseline: bool = False,
    noise: float = _D["deploy"]["noise"],
    seed: int = _D["deploy"]["seed"],
    **mpc: Any,
) -> Tuple[Dict[str, Any], pd.DataFrame]:
    """The model's aggregate as an MPC against fsid's emulator, as ``fsid deploy-mpc``.

    ``model``: a ``Model`` or model.json text; ``start``: ``"MM-DD"`` or a
    day of the year (default 335: 1 December); ``baseline=True`` also runs the thermostat over the same
    period. ``mpc``: the controller's settings by ``deploy-mpc``'s option
    names (``step``, ``horizon``, ``checkpoints``, ``u_max``, ``weight``,
    ``formulation``, ``margin``, ``comfort_probability``, ``observe_every``,
    ``observer_noise``, ``p0``). Comfort and price are the paper's defaults.

    Returns ``(kpis, closed_loop)``: ``kpis`` as kpis.json's ``mpc`` (and
    ``baseline``) entries, ``closed_loop`` the MPC's record, one row per step.
    """
    text = model.to_json() if isinstance(model, Model) else str(model)
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed {seed!r}: a whole number >= 0")
    kpis, names, arrays = _fsid.deploy_mpc(
        text, _start_seconds(start), float(days), _path(building), _path(weather),
        bool(baseline), float(noise), int(seed), mpc,
    )
    k = json.loads(kpis)
    if k.get("baseline") is None:
        k.pop("baseline", None)
    return k, _frame(names, arrays)


from . import fleet  # noqa: E402  (fleet uses the helpers above)
