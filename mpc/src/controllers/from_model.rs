//! [`Mpc::from_model`]: an identified model (identify's continuous
//! `StateSpace` and its noise covariances) and [`MpcSettings`] made into a
//! controller, the one way `deploy-mpc`, the demo and the bench build it.
//! The model is discretized here for the control step (the LP and the
//! chance constraints), for each comfort checkpoint's part of a step, and
//! for the readings' interval (the observer).

use identify::kalman::KalmanFilter;
use identify::statespace::StateSpace;
use nalgebra::{DMatrix, DVector};

use crate::controllers::mpc::{Mpc, Names, Parts, Wiring};
use crate::margin::{ChanceConstraint, Margin};
use crate::observer::KalmanObserver;
use crate::optimizer::{optimizer, Checkpoint, LpModel, OptimizerError};
use crate::predictor::Predictor;
use crate::settings::{MpcSettings, SettingsError};

/// The identified model as the MPC takes it.
#[derive(Debug, Clone, Copy)]
pub struct Identified<'a> {
    /// Continuous; inputs the plant's heat inputs and the forecast's
    /// disturbances (by name), outputs the plant's temperatures.
    pub state_space: &'a StateSpace,
    /// Continuous process-noise covariance, K^2/s.
    pub process_covariance: &'a DMatrix<f64>,
    /// Measurement-noise covariance of the outputs, K^2.
    pub measurement_covariance: &'a DMatrix<f64>,
}

impl<'a> From<&'a identify::controller_model::Aggregate> for Identified<'a> {
    /// model.json's aggregate, as `fsid fit` writes it.
    fn from(a: &'a identify::controller_model::Aggregate) -> Self {
        Self {
            state_space: &a.state_space,
            process_covariance: &a.process_covariance,
            measurement_covariance: &a.measurement_covariance,
        }
    }
}

/// Why a model and settings make no controller.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A setting out of its range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The model's signals do not match the plant's.
    #[error("{0}")]
    Wiring(String),
    /// The model has a direct feedthrough.
    #[error("the model has a direct feedthrough (D != 0); the MPC needs a strictly proper model")]
    Feedthrough,
    /// The LP cannot be set up.
    #[error(transparent)]
    Optimizer(#[from] OptimizerError),
}

impl Mpc {
    /// The MPC of `model` on a plant with these heat inputs and outputs.
    pub fn from_model(
        model: Identified,
        plant_inputs: &[String],
        plant_outputs: &[String],
        predictor: Box<dyn Predictor>,
        settings: MpcSettings,
    ) -> Result<Mpc, BuildError> {
        settings.validate()?;
        let ss = model.state_space;
        if ss.d.iter().any(|v| *v != 0.0) {
            return Err(BuildError::Feedthrough);
        }
        let wiring = Wiring::new(&ss.inputs, &ss.outputs, plant_inputs, plant_outputs)
            .map_err(BuildError::Wiring)?;
        let s = &settings;
        let (discrete, qd) = ss.c2d_with_noise(model.process_covariance, s.step);
        let (bu, bd) = wiring.split(&discrete.b);
        let mut lp_model = LpModel::sampled(discrete.a.clone(), bu, bd, discrete.c.clone());
        lp_model.checkpoints = checkpoints(ss, &wiring, s);
        let lp = optimizer(lp_model, s.lp())?;
        let n = ss.n_states();
        let qd = qd + DMatrix::identity(n, n) * s.observer_noise.powi(2);
        let margin = match s.margin {
            Some(m) => Margin::Fixed(m),
            None => Margin::Chance(ChanceConstraint::new(
                s.comfort_probability,
                &discrete.a,
                &discrete.c,
                &qd,
                s.horizon,
            )),
        };
        let observer = observer(model, s);
        let names = Names {
            states: ss.states.clone(),
            outputs: ss.outputs.clone(),
        };
        Ok(Mpc::new(Parts {
            predictor,
            observer: Box::new(observer),
            optimizer: lp,
            wiring,
            names,
            n_model_inputs: ss.inputs.len(),
            comfort: settings.comfort.clone(),
            price: settings.price.clone(),
            step: s.step,
            horizon: s.horizon,
            u_max: s.u_max,
            margin,
        }))
    }
}

/// The model over each checkpoint's part of a step, the last the whole step.
fn checkpoints(ss: &StateSpace, wiring: &Wiring, s: &MpcSettings) -> Vec<Checkpoint> {
    (1..=s.checkpoints)
        .map(|j| {
            let fraction = j as f64 / s.checkpoints as f64;
            let part = ss.c2d(s.step * fraction);
            let (bu, bd) = wiring.split(&part.b);
            Checkpoint {
                fraction,
                a: part.a,
                bu,
                bd,
            }
        })
        .collect()
}

/// The Kalman filter at the readings' interval, with the same process
/// noise per control step as the LP's model.
fn observer(model: Identified, s: &MpcSettings) -> KalmanObserver {
    let ss = model.state_space;
    let n = ss.n_states();
    let (fine, q_fine) = ss.c2d_with_noise(model.process_covariance, s.observe_every);
    let q_fine =
        q_fine + DMatrix::identity(n, n) * (s.observer_noise.powi(2) * s.observe_every / s.step);
    KalmanObserver::new(KalmanFilter::new(
        fine,
        q_fine,
        model.measurement_covariance.clone(),
        DVector::from_element(n, s.initial_state),
        DMatrix::identity(n, n) * s.p0,
    ))
}
