//! The validate loop both front ends run: every zone of a model scored on
//! the data's validation rows (the paper's figure 4: pure simulation on the
//! training and validation windows, the one-step prediction, the
//! Kalman-updated output), the residual diagnostics (autocorrelation,
//! Ljung-Box, nCPBES) and, where the data hold a zone's noise-free
//! temperature, the scores against it. The data's sampling time must be
//! the model's. `fsid validate` prints and writes the result, the Python
//! package's `Model.validate` returns it as a DataFrame.

use fsid_base::signals::Kind;
use std::ops::Range;

use identify::building::Columns;
use identify::controller_model::ControllerModel;
use identify::data::{DataError, ZoneData};
use identify::diagnostics;
use identify::validation::{self, AgainstTruth, Validation};
use nalgebra::DMatrix;
use serde::Serialize;

use crate::windows::{ACF_LAGS, MIN_VALIDATION_SAMPLES};
use crate::AppError;

/// Lags of the Ljung-Box test.
pub const LJUNG_BOX_LAGS: usize = 24;

/// What to score.
pub struct ValidateRequest<'a, C: Columns> {
    /// The model, read and checked.
    pub model: &'a ControllerModel,
    /// The model as messages name it (its file, or "the model").
    pub model_name: &'a str,
    /// The data's columns.
    pub data: &'a C,
    /// The data's sampling time, s.
    pub ts: f64,
    /// The rows of the model's training window in the data.
    pub train: Range<usize>,
    /// The rows scored (the validation window, or `train` in-sample).
    pub validate: Range<usize>,
}

/// One zone scored.
pub struct ZoneScored {
    /// What `validate.json` holds for it.
    pub report: ZoneReport,
    /// The measurement over the validation rows.
    pub measured: Vec<f64>,
    /// The scores and the runs behind them.
    pub validation: Validation,
}

/// What `validate.json` holds for one zone.
#[derive(Debug, Clone, Serialize)]
pub struct ZoneReport {
    /// The chosen structure.
    pub structure: String,
    /// RMSE of a pure simulation of the training window, K.
    pub rmse_sim_train: f64,
    /// RMSE of a pure simulation of the validation window, K.
    pub rmse_sim_validation: f64,
    /// RMSE of the one-step prediction, K.
    pub rmse_one_step: f64,
    /// RMSE of the Kalman-updated output, K.
    pub rmse_kalman_updated: f64,
    /// Autocorrelation of the one-step residuals at lags 0..=48, and the 95 % band half-width.
    pub acf: Vec<f64>,
    /// The 95 % band's half-width.
    pub acf_band: f64,
    /// The Ljung-Box test of the one-step residuals.
    pub ljung_box: LjungBox,
    /// Normalised cumulated-periodogram boundary excess sum (Leprince et al. 2022); 0 for white residuals.
    pub ncpbes: f64,
    /// Where the data hold the zone's noise-free temperature (`fsid excite`'s
    /// `Ttrue_<zone>`): how far the Kalman-updated output and the measurement
    /// are from it over the validation window.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub against_truth: Option<Truth>,
}

/// The observer's error against the true temperature, beside the sensor's.
#[derive(Debug, Clone, Serialize)]
pub struct Truth {
    /// The noise-free column, `Ttrue_<zone>`.
    pub column: String,
    /// The two RMSEs against it.
    #[serde(flatten)]
    pub scores: AgainstTruth,
}

/// The Ljung-Box test's lags, statistic and p-value.
#[derive(Debug, Clone, Serialize)]
pub struct LjungBox {
    /// Lags tested.
    pub lags: usize,
    /// The statistic.
    pub statistic: f64,
    /// Its p-value (small: not white).
    pub p_value: f64,
}

/// Every zone of the model scored, in the model's order.
pub fn run<C: Columns>(r: &ValidateRequest<C>) -> Result<Vec<(String, ZoneScored)>, AppError> {
    // A learned gains profile's signals are inputs: made from the time column.
    let data = identify::gains::WithBasis::new(r.data, r.model.gains.as_ref());
    let r = &ValidateRequest {
        model: r.model,
        model_name: r.model_name,
        data: &data,
        ts: r.ts,
        train: r.train.clone(),
        validate: r.validate.clone(),
    };
    check_sampling(r)?;
    let mut out = Vec::new();
    for (zone, z) in &r.model.zones {
        out.push((zone.clone(), zone_scored(r, zone, z)?));
    }
    Ok(out)
}

/// The data sampled as the model was fitted.
fn check_sampling<C: Columns>(r: &ValidateRequest<C>) -> Result<(), AppError> {
    let (ts, fitted) = (r.ts, r.model.sampling_time);
    if (ts - fitted).abs() > 1e-6 * ts {
        return Err(AppError::Data(format!(
            "sampled every {ts} s, but {} was fitted on data sampled every {fitted} s: a model from another data set",
            r.model_name
        )));
    }
    Ok(())
}

fn zone_scored<C: Columns>(
    r: &ValidateRequest<C>,
    zone: &str,
    z: &identify::controller_model::Zone,
) -> Result<ZoneScored, AppError> {
    let attempt = z.chosen_attempt();
    let ss = &attempt.state_space;
    let u = inputs(r, zone, &ss.inputs)?;
    if !r.data.has(&z.measured) {
        return Err(AppError::Data(format!(
            "no column `{}`, which zone `{zone}` of {} measures: a model from another data set",
            z.measured, r.model_name
        )));
    }
    let y = r.data.column(&z.measured).map_err(AppError::Column)?;
    let measured = y[r.validate.clone()].to_vec();
    check_measured(&z.measured, &measured)?;
    let v = validation::scores(
        ss,
        &attempt.noise.identified(),
        &attempt.holds(),
        r.ts,
        &u,
        &y,
        r.train.clone(),
        r.validate.clone(),
    )
    .map_err(|e| AppError::Model(format!("zone `{zone}`: {e}")))?;
    let mut report = report(&attempt.structure, &v);
    report.against_truth = against_truth(r, zone, &measured, &v)?;
    Ok(ZoneScored {
        report,
        measured,
        validation: v,
    })
}

/// Enough measurements in the validation window for the scores to mean something.
fn check_measured(column: &str, window: &[f64]) -> Result<(), AppError> {
    let measured = window.iter().filter(|v| v.is_finite()).count();
    if measured < MIN_VALIDATION_SAMPLES {
        return Err(AppError::Data(format!(
            "column `{column}`: {measured} measured samples in the validation window ({} rows), at least {MIN_VALIDATION_SAMPLES} needed; give a longer window",
            window.len()
        )));
    }
    Ok(())
}

/// The inputs a zone model takes, as columns of the data, through
/// identify's one input-matrix builder (and its one gap check).
fn inputs<C: Columns>(
    r: &ValidateRequest<C>,
    zone: &str,
    names: &[String],
) -> Result<DMatrix<f64>, AppError> {
    let mut data = ZoneData {
        ts: 0.0,
        y: vec![f64::NAN; r.data.time().len()],
        inputs: Vec::with_capacity(names.len()),
    };
    for name in names {
        if !r.data.has(name) {
            return Err(AppError::Data(format!(
                "no column `{name}`, which zone `{zone}` of {} takes as input: a model from another data set",
                r.model_name
            )));
        }
        let column = r.data.column(name).map_err(AppError::Column)?;
        data.inputs.push((name.clone(), column));
    }
    data.input_matrix(names).map_err(|e| match e {
        DataError::InputGap { name, index } => AppError::Data(format!(
            "column `{name}`, row {}: missing value in an input; inputs must be complete",
            index + 1
        )),
        other => AppError::Data(format!("zone `{zone}`: {other}")),
    })
}

/// The updated output and the measurement against the zone's noise-free
/// temperature, where the data hold it (`Ttrue_<zone>`, which `fsid excite`
/// writes).
fn against_truth<C: Columns>(
    r: &ValidateRequest<C>,
    zone: &str,
    measured: &[f64],
    v: &Validation,
) -> Result<Option<Truth>, AppError> {
    let column = Kind::TrueTemperature.of(zone);
    if !r.data.has(&column) {
        return Ok(None);
    }
    let truth = r.data.column(&column).map_err(AppError::Column)?;
    let scores = validation::against_truth(v, measured, &truth[r.validate.clone()]);
    Ok(Some(Truth { column, scores }))
}

fn report(structure: &str, v: &Validation) -> ZoneReport {
    let e = &v.one_step_residuals;
    let (statistic, p_value) = diagnostics::ljung_box_test(e, LJUNG_BOX_LAGS);
    ZoneReport {
        structure: structure.to_string(),
        rmse_sim_train: v.scores.rmse_sim_train,
        rmse_sim_validation: v.scores.rmse_sim_validation,
        rmse_one_step: v.scores.rmse_one_step,
        rmse_kalman_updated: v.scores.rmse_kalman_updated,
        acf: diagnostics::autocorrelation(e, ACF_LAGS),
        acf_band: diagnostics::acf_band(e.iter().filter(|x| x.is_finite()).count()),
        ljung_box: LjungBox {
            lags: LJUNG_BOX_LAGS,
            statistic,
            p_value,
        },
        ncpbes: diagnostics::cumulated_periodogram(e).ncpbes,
        against_truth: None,
    }
}
