"""Type stubs of the native half of fsid (Rust, PyO3). Use the functions of
`fsid` and `fsid.fleet`; these take the columns as fsid.fit prepares them."""

from typing import Any, Dict, List, Optional, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

FORMAT: int

class InputError(Exception):
    """Data fsid cannot use: the message names the column and row, as the CLI's line."""

Column = Union[npt.NDArray[np.float64], str]
Hold = Tuple[Optional[str], str]

class FitOptions(TypedDict):
    """fsid.fit's keywords as ``fsid._fit_options`` builds them."""

    zones: List[str]
    structures: List[str]
    starts: int
    seed: int
    select: Optional[str]
    alpha: float
    x0_sigma: float
    holds: List[Hold]
    gain: List[str]

def structures() -> List[str]: ...
def defaults() -> Dict[str, Dict[str, Any]]: ...
def start_seconds(start: str) -> float: ...
def fit(
    time: npt.NDArray[np.float64],
    names: List[str],
    columns: List[Column],
    train: Optional[Tuple[int, int]],
    validate: Optional[Tuple[int, int]],
    whole: bool,
    options: FitOptions,
) -> str:
    """Fit every zone; model.json text."""

def check_model(text: str) -> str:
    """model.json checked as the CLI checks it (InputError if not usable)."""

def validate(
    model: str,
    time: npt.NDArray[np.float64],
    names: List[str],
    columns: List[Column],
    train: Tuple[int, int],
    scored: Tuple[int, int],
) -> Dict[str, Dict[str, float]]:
    """Figure-4 RMSEs and residual diagnostics per zone."""

def simulate(
    model: str,
    time: npt.NDArray[np.float64],
    names: List[str],
    columns: List[Column],
) -> Dict[str, Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]]:
    """Per zone: (pure simulation, one-step predictions, updated outputs)."""

def fleet_fit(
    ids: List[str],
    building: npt.NDArray[np.int64],
    time: npt.NDArray[np.float64],
    names: List[str],
    columns: List[Column],
    options: FitOptions,
    whole: bool,
    threads: Optional[int] = None,
) -> Dict[str, list]:
    """A long-format fleet fitted in one call: the fleet table's columns."""

def fleet_fit_files(
    paths: List[str],
    options: FitOptions,
    whole: bool,
    threads: Optional[int] = None,
) -> Dict[str, list]:
    """CSV files, one building each, read and fitted in Rust in one call: the fleet table's columns."""

def excite(
    days: float,
    step: float,
    building: Optional[str],
    weather: Optional[str],
    seed: int,
    start_day: float,
    noise: float,
    sensor: str,
    band: Tuple[float, float],
    power: float,
) -> Tuple[List[str], List[npt.NDArray[np.float64]]]:
    """`fsid excite` on the emulator: column names and float64 columns."""

def fleet_excite(
    count: int,
    seed: int,
    start_day: float,
    days: float,
    step: float,
    noise: float,
    threads: Optional[int] = ...,
) -> Tuple[str, List[Tuple[str, str, List[str], List[npt.NDArray[np.float64]]]]]:
    """`fsid fleet excite` in memory: the truths' JSON, and per house its name, building TOML, column names and float64 columns."""

def deploy_mpc(
    model: str,
    start: float,
    days: float,
    building: Optional[str],
    weather: Optional[str],
    baseline: bool,
    noise: float,
    seed: int,
    mpc: Dict[str, object],
) -> Tuple[str, List[str], List[npt.NDArray[np.float64]]]:
    """`fsid deploy-mpc` on the emulator: kpis JSON text, the record's names and columns."""
