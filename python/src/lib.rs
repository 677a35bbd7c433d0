//! `fsid._fsid`: the Rust half of the Python package. Columns come in as
//! numpy float64 arrays (or, for a column that is not numeric, the line
//! saying why, raised only if the fit asks for it); models go out as
//! model.json text, which the Python half (`fsid/__init__.py`) wraps. Every
//! computation runs with the GIL released. A data error is `InputError`
//! with the CLI's line (without a file name), an option error `ValueError`.

use std::collections::BTreeMap;

use fsid_app::fleet_excite::{FleetError, FleetExcite, FleetHouse};
use fsid_app::table::{ReadOptions, Table};
use identify::building::{self, Columns, FitError, FitOptions, Select, Silent, Windows};
use identify::controller_model::ControllerModel;
use identify::discretize::Hold;
use identify::fleet::{self, Loaded};
use identify::validation;
use mpc::deploy::{DeployError, Deployment, Forecast, PlantSource, RunSettings};
use mpc::settings::MpcSettings;
use nalgebra::DMatrix;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyUntypedArrayMethods};
use plants::emulator::{EmulatorPlant, EmulatorSource};
use plants::excite::{ExciteSettings, House};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    _fsid,
    InputError,
    PyException,
    "Data fsid cannot use: the message names the column and row."
);

/// A DataFrame's columns as the fit reads them.
struct Frame {
    time: Vec<f64>,
    columns: Vec<(String, Result<Vec<f64>, String>)>,
}

impl Columns for Frame {
    fn time(&self) -> &[f64] {
        &self.time
    }
    fn names(&self) -> Vec<String> {
        self.columns.iter().map(|(n, _)| n.clone()).collect()
    }
    fn column(&self, name: &str) -> Result<Vec<f64>, String> {
        match self.columns.iter().find(|(n, _)| n == name) {
            Some((_, Ok(v))) => Ok(v.clone()),
            Some((_, Err(e))) => Err(e.clone()),
            None => Err(format!("missing column `{name}`")),
        }
    }
}

/// A column from Python: a float64 array, or the line saying why it is not numeric.
#[derive(FromPyObject)]
enum PyColumn<'py> {
    Numbers(PyReadonlyArray1<'py, f64>),
    Bad(String),
}

/// The frame's columns, each copied once out of numpy: the computation runs
/// with the GIL released, when Python code on another thread could write to
/// an array it borrowed; one memcpy (about 10 us for blg_1's 4,181 rows
/// and five columns, BENCHMARKS.md) is the price of that safety. The time
/// column is checked as the CLI checks it.
fn frame(
    time: PyReadonlyArray1<f64>,
    names: Vec<String>,
    columns: Vec<PyColumn>,
) -> PyResult<Frame> {
    if names.len() != columns.len() {
        return Err(PyValueError::new_err("as many names as columns"));
    }
    let rows = time.len();
    let columns = names
        .into_iter()
        .zip(columns)
        .map(|(n, c)| {
            let v = match c {
                PyColumn::Numbers(a) => {
                    if a.len() != rows {
                        return Err(InputError::new_err(format!(
                            "column `{n}` has {} rows, the time column {rows}",
                            a.len()
                        )));
                    }
                    Ok(a.as_array().to_vec())
                }
                PyColumn::Bad(e) => Err(e),
            };
            Ok((n, v))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let time = building::BuildingData::new(time.as_array().to_vec(), Vec::new())
        .map_err(to_py)?
        .time;
    Ok(Frame { time, columns })
}

fn to_py(e: FitError) -> PyErr {
    match e {
        FitError::Data(m) | FitError::Column(m) => InputError::new_err(m),
        FitError::Argument(m) => PyValueError::new_err(m),
        FitError::Setting(e) => setting_error(&e),
        FitError::Field { .. } => InputError::new_err(e.line_named("", &keyword)[2..].to_string()),
    }
}

/// A settings field as `fsid.fit`'s keyword for it.
fn keyword(field: &str) -> String {
    match field {
        "zones" => "zone",
        "holds" => "hold",
        "gain_columns" => "gain",
        other => other,
    }
    .to_string()
}

/// A setting out of its range as a `ValueError` naming the keyword.
fn setting_error(e: &identify::SettingsError) -> PyErr {
    PyValueError::new_err(e.named(&keyword(e.field)))
}

fn gains_profile(s: &str) -> PyResult<identify::gains::Profile> {
    identify::gains::Profile::parse(s).ok_or_else(|| {
        PyValueError::new_err(format!("gains `{s}`: expected none, daily or weekly"))
    })
}

fn hold(s: &str) -> PyResult<Hold> {
    Hold::parse(s).ok_or_else(|| PyValueError::new_err(format!("hold `{s}`: expected zoh or foh")))
}

/// `fsid.fit`'s keywords, as the Python half builds them once
/// (`fsid._fit_options`) for the fit and the fleet alike.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct FitKeywords {
    zones: Vec<String>,
    structures: Vec<String>,
    starts: usize,
    seed: u64,
    select: Option<String>,
    alpha: f64,
    x0_sigma: f64,
    holds: Vec<(Option<String>, String)>,
    gain: Vec<String>,
    gains: String,
    timestamps: bool,
}

impl FitKeywords {
    /// The fit's options, each keyword checked (a `ValueError` naming it).
    fn options(self) -> PyResult<FitOptions> {
        let select = match self.select.as_deref() {
            None => None,
            Some(s) => Some(Select::parse(s).ok_or_else(|| {
                PyValueError::new_err(format!("select `{s}`: expected one of cv, lr, bic"))
            })?),
        };
        let holds = self
            .holds
            .into_iter()
            .map(|(n, h)| Ok((n, hold(&h)?)))
            .collect::<PyResult<_>>()?;
        let o = FitOptions::default()
            .zones(self.zones)
            .structures(self.structures)
            .starts(self.starts)
            .seed(self.seed)
            .select(select)
            .alpha(self.alpha)
            .x0_sigma(self.x0_sigma)
            .holds(holds)
            .gain_columns(self.gain)
            .gains(
                gains_profile(&self.gains)?,
                identify::gains::Calendar::of(self.timestamps),
            );
        o.validate().map_err(|e| setting_error(&e))?;
        Ok(o)
    }
}

/// The windows as `fsid fit` resolves them (the application layer's rules):
/// the halves by default, the rest beside one window given.
fn windows(
    rows: usize,
    train: Option<(usize, usize)>,
    validate: Option<(usize, usize)>,
    whole: bool,
) -> PyResult<Windows> {
    let request = fsid_app::windows::WindowRequest {
        rows,
        train: train.map(|(a, b)| a..b),
        validate: validate.map(|(a, b)| a..b),
        whole,
        train_label: "train".into(),
        validate_label: "validate".into(),
    };
    fsid_app::windows::resolve(&request).map_err(app_error)
}

/// An application-layer error: `ValueError` for an argument, else `InputError`.
fn app_error(e: fsid_app::AppError) -> PyErr {
    match e {
        fsid_app::AppError::Argument(m) => PyValueError::new_err(m),
        e => InputError::new_err(e.line("", "")),
    }
}

/// Fit every zone; returns model.json text.
#[pyfunction]
#[pyo3(signature = (time, names, columns, train, validate, whole, options))]
#[allow(clippy::too_many_arguments)] // the frame's three parts, the windows' three, the fit's
fn fit(
    py: Python<'_>,
    time: PyReadonlyArray1<f64>,
    names: Vec<String>,
    columns: Vec<PyColumn>,
    train: Option<(usize, usize)>,
    validate: Option<(usize, usize)>,
    whole: bool,
    options: FitKeywords,
) -> PyResult<String> {
    let data = frame(time, names, columns)?;
    let opts = options.options()?;
    let w = windows(data.time.len(), train, validate, whole)?;
    py.allow_threads(|| {
        let ts = building::sampling_time(&data.time).map_err(to_py)?;
        let fitted = building::fit_building(&data, ts, &w, &opts, &Silent).map_err(to_py)?;
        Ok(fitted.model.to_json())
    })
}

/// model.json text checked as the CLI checks it; returns it as fsid writes it.
#[pyfunction]
fn check_model(py: Python<'_>, text: String) -> PyResult<String> {
    py.allow_threads(|| {
        ControllerModel::from_json(&text)
            .map(|m| m.to_json())
            .map_err(|e| InputError::new_err(e.to_string()))
    })
}

fn read_model(text: &str) -> PyResult<ControllerModel> {
    ControllerModel::from_json(text).map_err(|e| InputError::new_err(e.to_string()))
}

/// A zone's inputs (rows, in the model's order) and measurements from the frame.
fn zone_data(
    data: &Frame,
    ss: &identify::StateSpace,
    measured: &str,
) -> PyResult<(DMatrix<f64>, Vec<f64>)> {
    let y = data.column(measured).map_err(InputError::new_err)?;
    let mut u = DMatrix::zeros(ss.n_inputs(), y.len());
    for (row, name) in ss.inputs.iter().enumerate() {
        let v = data.column(name).map_err(InputError::new_err)?;
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return Err(InputError::new_err(format!(
                "column `{name}`, row {}: missing value in an input; inputs must be complete (only temperatures may have gaps)",
                k + 1
            )));
        }
        u.row_mut(row).copy_from_slice(&v);
    }
    Ok((u, y))
}

/// The figure-4 RMSEs and residual diagnostics of every zone: `{zone: {name: value}}`.
#[pyfunction]
fn validate(
    py: Python<'_>,
    model: String,
    time: PyReadonlyArray1<f64>,
    names: Vec<String>,
    columns: Vec<PyColumn>,
    train: (usize, usize),
    scored: (usize, usize),
) -> PyResult<Py<PyDict>> {
    let data = frame(time, names, columns)?;
    let reports = py.allow_threads(|| -> PyResult<BTreeMap<String, Vec<(&str, f64)>>> {
        let m = read_model(&model)?;
        let ts = building::sampling_time(&data.time).map_err(to_py)?;
        let scored = fsid_app::validate::run(&fsid_app::validate::ValidateRequest {
            model: &m,
            model_name: "the model",
            data: &data,
            ts,
            train: train.0..train.1,
            validate: scored.0..scored.1,
        })
        .map_err(app_error)?;
        Ok(scored
            .into_iter()
            .map(|(zone, z)| (zone, python_scores(&z.report)))
            .collect())
    })?;
    let d = PyDict::new(py);
    for (zone, values) in reports {
        let z = PyDict::new(py);
        for (k, v) in values {
            z.set_item(k, v)?;
        }
        d.set_item(zone, z)?;
    }
    Ok(d.unbind())
}

/// A zone's scores as `Model.validate`'s columns.
fn python_scores(r: &fsid_app::validate::ZoneReport) -> Vec<(&'static str, f64)> {
    let mut scores = vec![
        ("rmse_sim_train", r.rmse_sim_train),
        ("rmse_sim_validation", r.rmse_sim_validation),
        ("rmse_one_step", r.rmse_one_step),
        ("rmse_kalman_updated", r.rmse_kalman_updated),
        ("ljung_box_statistic", r.ljung_box.statistic),
        ("ljung_box_p_value", r.ljung_box.p_value),
        ("ncpbes", r.ncpbes),
    ];
    // As `fsid validate`: against the noise-free temperature where the frame holds it.
    if let Some(t) = &r.against_truth {
        scores.push(("rmse_kalman_updated_truth", t.scores.rmse_kalman_updated));
        scores.push(("rmse_measured_truth", t.scores.rmse_measured));
    }
    scores
}

/// Per zone: (simulated, one-step predicted, updated) outputs.
type Runs = BTreeMap<String, (Vec<f64>, Vec<f64>, Vec<f64>)>;
/// [`Runs`] as numpy arrays, moved into Python without a copy.
type PyRuns = BTreeMap<String, (Py<PyArray1<f64>>, Py<PyArray1<f64>>, Py<PyArray1<f64>>)>;

/// Per zone: the pure simulation from the estimated initial state at the
/// first row, and the Kalman filter's one-step predictions and updated
/// outputs: `{zone: (simulated, predicted, updated)}`.
#[pyfunction]
fn simulate(
    py: Python<'_>,
    model: String,
    time: PyReadonlyArray1<f64>,
    names: Vec<String>,
    columns: Vec<PyColumn>,
) -> PyResult<PyRuns> {
    let data = frame(time, names, columns)?;
    let runs = py.allow_threads(|| -> PyResult<Runs> {
        let m = read_model(&model)?;
        let mut out = BTreeMap::new();
        for (zone, z) in &m.zones {
            let a = z.chosen_attempt();
            let (u, y) = zone_data(&data, &a.state_space, &z.measured)?;
            let noise = a.noise.identified();
            let holds = a.holds();
            let (model, qd) = a.state_space.c2d_held(&noise.qc, m.sampling_time, &holds);
            let held = identify::discretize::held_inputs(&u, &holds);
            let simulated = validation::simulate(&model, &noise.x0, &held, 0..y.len());
            let filter = identify::kalman::KalmanFilter::new(
                model,
                qd,
                DMatrix::from_element(1, 1, noise.r),
                nalgebra::DVector::from_column_slice(&noise.x0),
                noise.p0.clone(),
            );
            let run =
                identify::kalman::run(filter, &held, &DMatrix::from_row_slice(1, y.len(), &y))
                    .map_err(|e| InputError::new_err(format!("zone `{zone}`: {e}")))?;
            out.insert(
                zone.clone(),
                (
                    simulated,
                    run.predicted.row(0).iter().copied().collect(),
                    run.updated.row(0).iter().copied().collect(),
                ),
            );
        }
        Ok(out)
    })?;
    let array = |v: Vec<f64>| v.into_pyarray(py).unbind();
    Ok(runs
        .into_iter()
        .map(|(z, (s, p, u))| (z, (array(s), array(p), array(u))))
        .collect())
}

/// Fit a fleet in long format: `building` holds each row's building index
/// into `ids`; the rows of one building must be in time order. Returns the
/// fleet table's columns `{name: list}`.
#[pyfunction]
#[pyo3(signature = (ids, building, time, names, columns, options, whole, threads=None))]
#[allow(clippy::too_many_arguments)] // the long table's five parts, then the fit's
fn fleet_fit(
    py: Python<'_>,
    ids: Vec<String>,
    building: PyReadonlyArray1<i64>,
    time: PyReadonlyArray1<f64>,
    names: Vec<String>,
    columns: Vec<PyColumn>,
    options: FitKeywords,
    whole: bool,
    threads: Option<usize>,
) -> PyResult<Py<PyDict>> {
    let pool = pool(threads)?;
    let opts = options.options()?;
    let codes = building.as_array().to_vec();
    let time = time.as_array().to_vec();
    let cols: Vec<(String, Result<Vec<f64>, String>)> = names
        .into_iter()
        .zip(columns)
        .map(|(n, c)| {
            let v = match c {
                PyColumn::Numbers(a) => Ok(a.as_array().to_vec()),
                PyColumn::Bad(e) => Err(e),
            };
            (n, v)
        })
        .collect();
    let rows = py.allow_threads(|| {
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); ids.len()];
        for (row, &c) in codes.iter().enumerate() {
            if let Some(m) = usize::try_from(c).ok().and_then(|c| members.get_mut(c)) {
                m.push(row);
            }
        }
        let load = |name: &str| -> Result<Loaded<Frame>, String> {
            let i = ids
                .iter()
                .position(|n| n == name)
                .expect("a listed building");
            let take = |v: &[f64]| members[i].iter().map(|&r| v[r]).collect::<Vec<f64>>();
            let data = Frame {
                time: take(&time),
                columns: cols
                    .iter()
                    .map(|(n, c)| (n.clone(), c.as_ref().map(|v| take(v)).map_err(Clone::clone)))
                    .collect(),
            };
            loaded(name, data, whole)
        };
        fit_in(pool.as_ref(), &ids, load, &opts)
    });
    table(py, &rows)
}

/// Fit a fleet of CSV files, one building each, named by the file's stem,
/// every file read in Rust inside the fit's threads (`files.rs`): the call a
/// Dask or Ray worker makes with its share of the paths. A file that cannot
/// be read or used is its building's error row. Returns the fleet table's
/// columns `{name: list}`.
#[pyfunction]
#[pyo3(signature = (paths, options, whole, threads=None))]
fn fleet_fit_files(
    py: Python<'_>,
    paths: Vec<std::path::PathBuf>,
    options: FitKeywords,
    whole: bool,
    threads: Option<usize>,
) -> PyResult<Py<PyDict>> {
    let pool = pool(threads)?;
    let opts = options.options()?;
    let named: BTreeMap<String, std::path::PathBuf> = paths
        .into_iter()
        .map(|p| {
            let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned());
            (stem.unwrap_or_default(), p)
        })
        .collect();
    let ids: Vec<String> = named.keys().cloned().collect();
    let rows = py.allow_threads(|| {
        let load = |name: &str| -> Result<Loaded<Table>, String> {
            let read = Table::read(&named[name], &ReadOptions::default());
            // Named by its path, as the CLI names a file in its lines.
            let path = named[name].display().to_string();
            loaded(&path, read.map_err(|e| format!("{e:#}"))?, whole)
        };
        fit_in(pool.as_ref(), &ids, load, &opts)
    });
    table(py, &rows)
}

/// A pool of `threads` threads, or None for rayon's own.
fn pool(threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match threads {
        Some(0) => Err(PyValueError::new_err("threads: at least 1")),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Some)
            .map_err(|e| PyRuntimeError::new_err(e.to_string())),
        None => Ok(None),
    }
}

/// One building's data with its time checked as the CLI checks it, its
/// sampling time and the fleet's windows (halves, or the whole record).
fn loaded<C: Columns>(name: &str, data: C, whole: bool) -> Result<Loaded<C>, String> {
    let time = data.time().to_vec();
    building::BuildingData::new(time.clone(), Vec::new()).map_err(|e| e.line(name))?;
    let ts = building::sampling_time(&time).map_err(|e| e.line(name))?;
    let windows = if whole {
        Windows::whole(time.len())
    } else {
        Windows::halves(time.len())
    };
    Ok(Loaded {
        source: name.to_string(),
        data,
        ts,
        windows,
    })
}

/// The fleet's rows, its buildings spread over `pool` (or rayon's global pool).
fn fit_in<C, L>(
    pool: Option<&rayon::ThreadPool>,
    ids: &[String],
    load: L,
    opts: &FitOptions,
) -> Vec<fleet::Row>
where
    C: Columns,
    L: Fn(&str) -> Result<Loaded<C>, String> + Send + Sync,
{
    let results = match pool {
        Some(p) => p.install(|| fleet::fit_fleet(ids, load, opts, &Silent)),
        None => fleet::fit_fleet(ids, load, opts, &Silent),
    };
    results.iter().flat_map(fleet::rows).collect()
}

/// The fleet rows as columns, as `fsid fleet fit` writes them.
fn table(py: Python<'_>, rows: &[fleet::Row]) -> PyResult<Py<PyDict>> {
    let d = PyDict::new(py);
    let text = |f: fn(&fleet::Row) -> &str| rows.iter().map(f).collect::<Vec<_>>();
    d.set_item("building", text(|r| &r.building))?;
    d.set_item("zone", text(|r| &r.zone))?;
    d.set_item("structure", text(|r| &r.structure))?;
    d.set_item("flags", text(|r| &r.flags))?;
    d.set_item("error", text(|r| &r.error))?;
    let num = |f: fn(&fleet::Row) -> f64| rows.iter().map(f).collect::<Vec<_>>();
    d.set_item("log_likelihood", num(|r| r.log_likelihood))?;
    d.set_item("aic", num(|r| r.aic))?;
    d.set_item("bic", num(|r| r.bic))?;
    d.set_item("rmse_sim_validation", num(|r| r.rmse_sim_validation))?;
    d.set_item("rmse_one_step", num(|r| r.rmse_one_step))?;
    d.set_item("ncpbes", num(|r| r.ncpbes))?;
    d.set_item("seconds", num(|r| r.seconds))?;
    for p in fleet::parameter_names(rows) {
        let (v, s): (Vec<f64>, Vec<f64>) = rows
            .iter()
            .map(|r| {
                r.parameters
                    .iter()
                    .find(|(n, _, _)| *n == p)
                    .map_or((f64::NAN, f64::NAN), |(_, v, s)| (*v, *s))
            })
            .unzip();
        d.set_item(&p, v)?;
        d.set_item(format!("{p}_se"), s)?;
    }
    Ok(d.unbind())
}

/// Columns as float64 numpy arrays, each handed over without a copy.
type Arrays = Vec<Py<PyArray1<f64>>>;

/// Rows made in Rust as numpy columns (the transposition is the one copy).
fn columns(py: Python<'_>, width: usize, rows: &[Vec<f64>]) -> Arrays {
    (0..width)
        .map(|j| {
            let c: Vec<f64> = rows.iter().map(|r| r[j]).collect();
            c.into_pyarray(py).unbind()
        })
        .collect()
}

fn load_error(e: plants::defaults::LoadError) -> PyErr {
    InputError::new_err(e.to_string())
}

/// The weather must cover `(from, to)`, as `fsid`'s check without `--weather-hold`.
fn covers(w: &weather::Weather, (from, to): (f64, f64)) -> PyResult<()> {
    match w.first_uncovered(from, to) {
        None => Ok(()),
        Some(t) => Err(InputError::new_err(format!(
            "the weather does not cover the run: no weather at t = {t} s (day {:.2}); the run (warm-up included) goes from {from} s to {to} s",
            t / 86_400.0 + 1.0
        ))),
    }
}

/// `fsid excite` on the emulator: the columns' names and values, as computed
/// (the CSV rounds them, the Parquet does not).
#[pyfunction]
#[pyo3(signature = (days, step, building, weather, seed, start_day, noise, sensor, band, power))]
#[allow(clippy::too_many_arguments)] // one per keyword of fsid.excite
fn excite(
    py: Python<'_>,
    days: f64,
    step: f64,
    building: Option<std::path::PathBuf>,
    weather: Option<std::path::PathBuf>,
    seed: u64,
    start_day: f64,
    noise: f64,
    sensor: String,
    band: (f64, f64),
    power: f64,
) -> PyResult<(Vec<String>, Arrays)> {
    let settings = ExciteSettings {
        start_day,
        days,
        step,
        seed,
        noise,
        band,
        power,
    };
    settings.validate().map_err(|e| setting_error(&e))?;
    let made = py.allow_threads(|| -> PyResult<_> {
        let b = plants::defaults::load_building(building.as_deref()).map_err(load_error)?;
        let w = plants::defaults::load_weather(weather.as_deref()).map_err(load_error)?;
        let zones: Vec<String> = b.zones.iter().map(|z| z.name.clone()).collect();
        let areas: Vec<f64> = b.zones.iter().map(|z| z.floor_area).collect();
        let sensor = zones.iter().position(|z| *z == sensor).ok_or_else(|| {
            PyValueError::new_err(format!(
                "sensor {sensor}: no such zone (zones: {})",
                zones.join(", ")
            ))
        })?;
        let span = settings.span();
        covers(&w, span)?;
        let house = House {
            plant: Box::new(EmulatorPlant::new(b.clone(), w.clone(), span.0, 20.0)),
            zones: &zones,
            floor_areas: &areas,
            sensor,
            weather: &w,
        };
        plants::excite::excite(house, &settings, &mut || {})
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    })?;
    let arrays = columns(py, made.columns.len(), &made.rows);
    Ok((made.columns, arrays))
}

/// `fsid fleet excite` in memory (`fsid_app::fleet_excite`): the truths as
/// fleet_truth.json's text, and each house's name, building TOML, column
/// names and values as computed (the CLI's CSV rounds them).
#[pyfunction]
#[pyo3(signature = (count, seed, start_day, days, step, noise, threads=None))]
#[allow(clippy::too_many_arguments)] // one per keyword of fsid.fleet.excite
fn fleet_excite(
    py: Python<'_>,
    count: usize,
    seed: u64,
    start_day: f64,
    days: f64,
    step: f64,
    noise: f64,
    threads: Option<usize>,
) -> PyResult<FleetHouses> {
    let pool = pool(threads)?;
    let request = FleetExcite {
        count,
        seed,
        start_day,
        days,
        step,
        noise,
    };
    let (truths, mut houses) = py
        .allow_threads(|| {
            let houses = std::sync::Mutex::new(Vec::with_capacity(count));
            let run = || {
                request.run(|h: FleetHouse| -> Result<(), FleetError> {
                    houses.lock().expect("no panic holds it").push(h);
                    Ok(())
                })
            };
            let truths = match &pool {
                Some(p) => p.install(run),
                None => run(),
            };
            truths.map(|t| (t, houses.into_inner().expect("no panic holds it")))
        })
        .map_err(fleet_error)?;
    houses.sort_by(|a, b| a.name.cmp(&b.name));
    let text =
        serde_json::to_string(&truths).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let houses = houses
        .into_iter()
        .map(|h| {
            let arrays = columns(py, h.data.columns.len(), &h.data.rows);
            (h.name, h.building, h.data.columns, arrays)
        })
        .collect();
    Ok((text, houses))
}

/// The truths' JSON and per house (name, building, columns, values).
type FleetHouses = (String, Vec<(String, String, Vec<String>, Arrays)>);

fn fleet_error(e: FleetError) -> PyErr {
    match e {
        FleetError::Settings(s) => setting_error(&s),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

fn deploy_error(e: DeployError) -> PyErr {
    match e {
        DeployError::Build(mpc::controllers::from_model::BuildError::Settings(s)) => {
            setting_error(&s)
        }
        DeployError::Stopped { .. } => PyRuntimeError::new_err(e.to_string()),
        e => InputError::new_err(e.to_string()),
    }
}

/// `fsid deploy-mpc` on the emulator: kpis.json's `mpc` and `baseline` as
/// JSON text, and the MPC's closed-loop record (names, columns).
#[pyfunction]
#[pyo3(signature = (model, start, days, building, weather, baseline, noise, seed, mpc))]
#[allow(clippy::too_many_arguments)] // one per keyword of fsid.deploy_mpc
fn deploy_mpc(
    py: Python<'_>,
    model: String,
    start: f64,
    days: f64,
    building: Option<std::path::PathBuf>,
    weather: Option<std::path::PathBuf>,
    baseline: bool,
    noise: f64,
    seed: u64,
    mpc: &Bound<'_, PyDict>,
) -> PyResult<(String, Vec<String>, Arrays)> {
    let settings = mpc_settings(mpc)?;
    mpc::deploy::validate_run(start, days, noise, &settings).map_err(|e| setting_error(&e))?;
    let ran = py.allow_threads(|| -> PyResult<_> {
        let m = read_model(&model)?;
        let aggregate = mpc::deploy::controllable(&m, "the model").map_err(deploy_error)?;
        let size = fsid_app::memory::RunSize::of(&aggregate.state_space, &settings);
        fsid_app::memory::check_memory(&settings, days, size)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let source = EmulatorSource {
            building: plants::defaults::load_building(building.as_deref()).map_err(load_error)?,
            weather: plants::defaults::load_weather(weather.as_deref()).map_err(load_error)?,
        };
        let deployment = Deployment {
            aggregate,
            mpc: settings,
            start,
            days,
            noise,
            seed,
            zones: source
                .building
                .zones
                .iter()
                .map(|z| z.name.clone())
                .collect(),
            floor_area: source.building.floor_area(),
            forecast: Forecast::Perfect(source.weather.clone()),
            setpoints: false,
            gains: mpc::deploy::gains_inputs(&m, None)
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("{model}: {e}")))?,
        };
        covers(
            &source.weather,
            (start - mpc::deploy::WARM_UP, deployment.end_with_horizon()),
        )?;
        let ran = deployment
            .run(&source as &dyn PlantSource, baseline, &mut || {})
            .map_err(deploy_error)?;
        mpc::deploy::finished(&ran.mpc, "the MPC").map_err(deploy_error)?;
        let kpis = serde_json::json!({
            "mpc": ran.mpc.kpis,
            "baseline": ran.baseline.as_ref().map(|b| &b.kpis),
        });
        Ok((kpis.to_string(), ran.mpc.record))
    })?;
    let (kpis, record) = ran;
    let arrays = columns(py, record.columns.len(), &record.rows);
    Ok((kpis, record.columns, arrays))
}

/// The controller's settings from `fsid.deploy_mpc`'s keywords (the rest default).
fn mpc_settings(d: &Bound<'_, PyDict>) -> PyResult<MpcSettings> {
    let mut s = MpcSettings::default();
    for (k, v) in d.iter() {
        let k: String = k.extract()?;
        match k.as_str() {
            "step" => s.step = v.extract()?,
            "horizon" => s.horizon = v.extract()?,
            "checkpoints" => s.checkpoints = v.extract()?,
            "u_max" => s.u_max = v.extract()?,
            "weight" => s.weight = v.extract()?,
            "margin" => s.margin = v.extract()?,
            "comfort_probability" => s.comfort_probability = v.extract()?,
            "observe_every" => s.observe_every = v.extract()?,
            "observer_noise" => s.observer_noise = v.extract()?,
            "p0" => s.p0 = v.extract()?,
            "disturbance_noise" => s.disturbance_noise = v.extract()?,
            "disturbance_sigma0" => s.disturbance_sigma0 = v.extract()?,
            "disturbance" => {
                let name: String = v.extract()?;
                s.disturbance = [
                    mpc::disturbance::Disturbance::None,
                    mpc::disturbance::Disturbance::Integrating,
                ]
                .into_iter()
                .find(|d| d.name() == name)
                .ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "disturbance `{name}`: expected none or integrating"
                    ))
                })?;
            }
            "formulation" => {
                let name: String = v.extract()?;
                s.formulation = mpc::optimizer::Formulation::ALL
                    .into_iter()
                    .find(|f| f.name() == name)
                    .ok_or_else(|| {
                        let names: Vec<&str> = mpc::optimizer::Formulation::ALL
                            .iter()
                            .map(|f| f.name())
                            .collect();
                        PyValueError::new_err(format!(
                            "formulation `{name}`: expected one of {}",
                            names.join(", ")
                        ))
                    })?;
            }
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown MPC setting `{other}`"
                )))
            }
        }
    }
    s.validate().map_err(|e| setting_error(&e))?;
    Ok(s)
}

/// Every keyword default of the package's functions, from the Rust
/// settings' `Default`s (their only source), as `{stage: {keyword: value}}`.
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let (settings, options) = (identify::Settings::default(), FitOptions::default());
    let fit = PyDict::new(py);
    fit.set_item("starts", settings.starts)?;
    fit.set_item("seed", settings.seed)?;
    fit.set_item("alpha", options.alpha)?;
    fit.set_item("x0_sigma", options.x0_sigma)?;
    fit.set_item("gains", options.gains.name())?;
    let e = ExciteSettings::default();
    let excite = PyDict::new(py);
    excite.set_item("days", e.days)?;
    excite.set_item("step", e.step)?;
    excite.set_item("seed", e.seed)?;
    excite.set_item("start_day", e.start_day)?;
    excite.set_item("noise", e.noise)?;
    excite.set_item("band", e.band)?;
    excite.set_item("power", e.power)?;
    let f = FleetExcite::default();
    let fleet_excite = PyDict::new(py);
    fleet_excite.set_item("seed", f.seed)?;
    fleet_excite.set_item("start_day", f.start_day)?;
    fleet_excite.set_item("days", f.days)?;
    fleet_excite.set_item("step", f.step)?;
    fleet_excite.set_item("noise", f.noise)?;
    let r = RunSettings::default();
    let deploy = PyDict::new(py);
    deploy.set_item("start_day", r.start / 86_400.0 + 1.0)?;
    deploy.set_item("days", r.days)?;
    deploy.set_item("noise", r.noise)?;
    deploy.set_item("seed", r.seed)?;
    let m = MpcSettings::default();
    let mpc = PyDict::new(py);
    mpc.set_item("step", m.step)?;
    mpc.set_item("horizon", m.horizon)?;
    mpc.set_item("checkpoints", m.checkpoints)?;
    mpc.set_item("u_max", m.u_max)?;
    mpc.set_item("weight", m.weight)?;
    mpc.set_item("comfort_probability", m.comfort_probability)?;
    mpc.set_item("observe_every", m.observe_every)?;
    mpc.set_item("observer_noise", m.observer_noise)?;
    mpc.set_item("p0", m.p0)?;
    mpc.set_item("formulation", m.formulation.name())?;
    mpc.set_item("disturbance", m.disturbance.name())?;
    mpc.set_item("disturbance_noise", m.disturbance_noise)?;
    mpc.set_item("disturbance_sigma0", m.disturbance_sigma0)?;
    let all = PyDict::new(py);
    all.set_item("fit", fit)?;
    all.set_item("excite", excite)?;
    all.set_item("fleet_excite", fleet_excite)?;
    all.set_item("deploy", deploy)?;
    all.set_item("mpc", mpc)?;
    Ok(all)
}

/// `MM-DD` or a day of the year as seconds after 1 January (the CLI's `--start`).
#[pyfunction]
fn start_seconds(start: &str) -> PyResult<f64> {
    fsid_app::days::start_seconds(start)
        .map_err(|e| PyValueError::new_err(format!("start '{start}': {e}")))
}

/// The structures fsid knows, by name.
#[pyfunction]
fn structures() -> Vec<String> {
    identify::structures::names()
        .into_iter()
        .map(String::from)
        .collect()
}

#[pymodule]
fn _fsid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(check_model, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(fleet_fit, m)?)?;
    m.add_function(wrap_pyfunction!(fleet_fit_files, m)?)?;
    m.add_function(wrap_pyfunction!(structures, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(start_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(excite, m)?)?;
    m.add_function(wrap_pyfunction!(fleet_excite, m)?)?;
    m.add_function(wrap_pyfunction!(deploy_mpc, m)?)?;
    m.add("FORMAT", identify::controller_model::FORMAT)?;
    Ok(())
}
