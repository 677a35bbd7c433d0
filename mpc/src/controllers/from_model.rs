//! [`Mpc::from_model`]: an identified model (identify's continuous
//! `StateSpace` and its noise covariances) and [`MpcSettings`] made into a
//! controller, the one way `deploy-mpc`, the demo and the bench build it.
//! The model is discretized here for the control step (the LP and the
//! chance constraints), for each comfort checkpoint's part of a step, and
//! for the readings' interval (the observer). With a disturbance model
//! ([`crate::disturbance`]) every one of them is the augmented model: the
//! observer and the LP see the same states.

use identify::controller_model::AirNode;
use identify::kalman::KalmanFilter;
use identify::statespace::StateSpace;
use nalgebra::DMatrix;

use crate::controllers::mpc::{Mpc, Names, Parts, Wiring};
use crate::disturbance::Augmented;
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
    /// Where each zone's unmeasured heat enters (a disturbance model needs them).
    pub air_nodes: &'a [AirNode],
}

impl<'a> From<&'a identify::controller_model::Aggregate> for Identified<'a> {
    /// model.json's aggregate, as `fsid fit` writes it.
    fn from(a: &'a identify::controller_model::Aggregate) -> Self {
        Self {
            state_space: &a.state_space,
            process_covariance: &a.process_covariance,
            measurement_covariance: &a.measurement_covariance,
            air_nodes: &a.air_nodes,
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
    /// The model cannot carry the disturbance states asked for.
    #[error("the disturbance model: {0}")]
    Disturbance(String),
    /// The model has a direct feedthrough.
    #[error("the model has a direct feedthrough (D != 0); the MPC needs a strictly proper model")]
    Feedthrough,
    /// The LP cannot be set up.
    #[error(transparent)]
    Optimizer(#[from] OptimizerError),
}

impl Mpc {
    /// The MPC of `model` on a plant with these heat inputs and outputs.
    ///
    /// One room, `C dT/dt = (Ta - T)/R + Q + Aw Isol`, written out as its
    /// state space, at 08:00 on a Monday, when the default comfort asks for
    /// 21 to 24 degC, on a cold overcast day (0 degC, no sun). At 18 degC the
    /// plan heats at the most the heater gives; at 23 degC, hours of cooling
    /// (0.3 K/h) above its lower bound, it waits (heat given later is lost
    /// less):
    ///
    /// ```
    /// use identify::controller_model::AirNode;
    /// use identify::statespace::StateSpace;
    /// use mpc::controller::Controller;
    /// use mpc::controllers::from_model::Identified;
    /// use mpc::controllers::mpc::Mpc;
    /// use mpc::predictor::Tabulated;
    /// use mpc::settings::MpcSettings;
    /// use nalgebra::DMatrix;
    ///
    /// let (c, r, aw) = (5.0e6, 0.05, 2.0); // J/K, K/W, m2: a time constant of 69 h
    /// let room = StateSpace::new(
    ///     DMatrix::from_element(1, 1, -1.0 / (r * c)),
    ///     DMatrix::from_row_slice(1, 3, &[1.0 / c, 1.0 / (r * c), aw / c]),
    ///     DMatrix::from_element(1, 1, 1.0),
    ///     DMatrix::zeros(1, 3),
    ///     vec!["Ti_room".into()],
    ///     vec!["Q_room".into(), "Ta".into(), "Isol".into()],
    ///     vec!["T_room".into()],
    /// )
    /// .unwrap();
    /// let process = DMatrix::from_element(1, 1, 1e-7); // K^2/s
    /// let sensor = DMatrix::from_element(1, 1, 0.01); // K^2
    /// let air = [AirNode { zone: "room".into(), state: "Ti_room".into(), capacity: c }];
    /// let model = Identified {
    ///     state_space: &room,
    ///     process_covariance: &process,
    ///     measurement_covariance: &sensor,
    ///     air_nodes: &air,
    /// };
    /// let plan_at = |temperature: f64| {
    ///     let days = (0..=4).map(|d| d as f64 * 86_400.0).collect::<Vec<_>>();
    ///     let weather = Tabulated { ta: vec![0.0; 5], isol: vec![0.0; 5], time: days };
    ///     let (q, t) = (vec!["Q_room".to_string()], vec!["T_room".to_string()]);
    ///     let settings = MpcSettings::default();
    ///     let mut mpc = Mpc::from_model(model, &q, &t, Box::new(weather), settings).unwrap();
    ///     mpc.control(8.0 * 3600.0, &[temperature]).unwrap()[0] // W over the next hour
    /// };
    /// let u_max = MpcSettings::default().u_max;
    /// assert!((plan_at(18.0) - u_max).abs() < 1e-6 * u_max);
    /// assert!(plan_at(23.0).abs() < 1e-6 * u_max);
    /// ```
    pub fn from_model(
        model: Identified,
        plant_inputs: &[String],
        plant_outputs: &[String],
        predictor: Box<dyn Predictor>,
        settings: MpcSettings,
    ) -> Result<Mpc, BuildError> {
        settings.validate()?;
        if model.state_space.d.iter().any(|v| *v != 0.0) {
            return Err(BuildError::Feedthrough);
        }
        let s = &settings;
        let augmented = Augmented::new(
            model.state_space,
            model.process_covariance,
            model.air_nodes,
            s,
        )
        .map_err(BuildError::Disturbance)?;
        let ss = &augmented.state_space;
        let wiring = Wiring::with_disturbances(
            &ss.inputs,
            &ss.outputs,
            plant_inputs,
            plant_outputs,
            &predictor.names(),
        )
        .map_err(BuildError::Wiring)?;
        let (discrete, _) = ss.c2d_with_noise(&augmented.process_covariance, s.step);
        let (bu, bd) = wiring.split(&discrete.b);
        let mut lp_model = LpModel::sampled(discrete.a.clone(), bu, bd, discrete.c.clone());
        lp_model.checkpoints = checkpoints(ss, &wiring, s);
        let lp = optimizer(lp_model, s.lp())?;
        let (_, held) = ss.c2d_with_noise(&augmented.held_covariance(), s.step);
        let qd = held + augmented.on_model_states(s.observer_noise.powi(2));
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
        let observer = observer(&augmented, model.measurement_covariance, s);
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
fn observer(model: &Augmented, r: &DMatrix<f64>, s: &MpcSettings) -> KalmanObserver {
    let ss = &model.state_space;
    let (fine, q_fine) = ss.c2d_with_noise(&model.process_covariance, s.observe_every);
    let added = s.observer_noise.powi(2) * s.observe_every / s.step;
    KalmanObserver::new(KalmanFilter::new(
        fine,
        q_fine + model.on_model_states(added),
        r.clone(),
        model.x0(s.initial_state),
        model.p0(s.p0, s.disturbance_sigma0),
    ))
}
