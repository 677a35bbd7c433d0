//! The stochastic grey-box model of one zone, the object that estimation works
//! on: an RC network plus its noise, `dx = (A x + B u) dt + sigma dw`,
//! `y_k = Ti_k + e_k`, `x_0 ~ N(x0, P0)`, all under one parameter vector.
//!
//! The vector is laid out as the network's parameters (`Ci`, `Rea`, ...), then
//! one process-noise intensity per state (`sigma_Ti`, ... in K/sqrt(s)), the
//! measurement noise `sigma_y` (K), and the initial states (`x0_Ti`, ... degC).

use nalgebra::{DMatrix, DVector};

use crate::data::{DataError, ZoneData};
use crate::discretize::{self, Hold};
use crate::kalman::{self, FilterRun, KalmanFilter};
use crate::likelihood::{self, Observations, Sensitivity};
use crate::params::ParamSpec;
use crate::rc::{Gain, RcNetwork};
use crate::scales::Scales;
use crate::statespace::StateSpace;
use crate::structures::{Options, Structure};

/// The initial state covariance, K^2: the initial states are estimated, so this
/// only has to let the first measurements pull them. It is part of the lnL
/// convention: the measured state's can be set ([`ZoneModel::x0_sigma`]).
pub const P0: f64 = 1.0;

/// One zone's grey-box model: an RC network and its noise under one
/// parameter vector `theta` (the network's parameters, then one process-noise
/// standard deviation per state, the measurement's, and the initial states),
/// with each parameter's bounds and transform.
#[derive(Debug, Clone)]
pub struct ZoneModel {
    /// The structure's name (`TiTeTh`, or a user network's).
    pub structure: String,
    /// The thermal network: nodes, capacities, resistances, inputs.
    pub network: RcNetwork,
    /// Every parameter of `theta`, in order: name, bounds, transform, start range.
    pub specs: Vec<ParamSpec>,
    n_network: usize,
    /// Initial variance of the measured state, K^2. Default [`P0`].
    p0_measured: f64,
    /// How each network input is held between samples, in the order of its inputs.
    holds: Vec<Hold>,
}

/// The capacity held to fix the scale of a network without a heat flow of
/// known gain: `Ci` where there is one, else the measured node's.
fn scale_capacity(network: &RcNetwork) -> String {
    if network.parameters().iter().any(|p| p == "Ci") {
        return "Ci".into();
    }
    let measured = network.measured().first().copied().unwrap_or(0);
    network.capacity(measured).to_string()
}

/// The noise part of a parameter vector, as the Kalman filter takes it:
/// process and measurement noise and the initial state with its covariance.
/// (model.json stores the same under its own field names:
/// [`crate::controller_model::Noise`].)
#[derive(Debug, Clone, PartialEq)]
pub struct FilterNoise {
    /// Continuous process-noise covariance `sigma sigma'` (K^2/s), diagonal.
    pub qc: DMatrix<f64>,
    /// Measurement-noise variance (K^2).
    pub r: f64,
    /// Initial state, degC.
    pub x0: Vec<f64>,
    /// Initial state covariance, K^2.
    pub p0: DMatrix<f64>,
}

impl ZoneModel {
    /// The model of `structure` with bounds and start ranges scaled to the data.
    pub fn new(structure: &dyn Structure, options: Options, scales: &Scales) -> Self {
        Self::coupled(structure, options, &[], scales)
    }

    /// The same, with the indoor air also coupled to neighbouring zones'
    /// temperatures: each name in `neighbours` becomes a boundary input behind a
    /// resistance `R_<name>` (the paper's coupled variant).
    pub fn coupled(
        structure: &dyn Structure,
        options: Options,
        neighbours: &[String],
        scales: &Scales,
    ) -> Self {
        Self::with_gains(structure, options, neighbours, &[], scales)
    }

    /// The same, with a learned gains profile: each signal of `gains`
    /// ([`crate::gains`]) a heat input into the air node `Ti` behind an
    /// estimated coefficient `qp_<signal>` (W per unit of the signal).
    pub fn with_gains(
        structure: &dyn Structure,
        options: Options,
        neighbours: &[String],
        gains: &[String],
        scales: &Scales,
    ) -> Self {
        let mut network = neighbours
            .iter()
            .fold(structure.network(options), |net, n| {
                net.boundary("Ti", n, &format!("R_{n}"))
            });
        if network.states().iter().any(|s| s == "Ti") {
            for g in gains {
                network = network.heat("Ti", g, Gain::Param(crate::gains::parameter(g)));
            }
        }
        let mut specs: Vec<ParamSpec> = network
            .parameters()
            .iter()
            .map(|name| scales.network_spec(name))
            .collect();
        for (name, value) in structure.fixed() {
            if let Some(s) = specs.iter_mut().find(|s| s.name == name) {
                s.fixed = Some(value);
            }
        }
        // Without a heat-flow input of known scale, scaling every C, Aw and Gh by
        // k and every R by 1/k leaves the model unchanged: hold Ci (or the
        // measured node's capacity) to fix that scale.
        if !network.has_known_heat_flow()
            && !structure.fixed().iter().any(|(n, _)| n.starts_with('R'))
        {
            let held = scale_capacity(&network);
            if let Some(c) = specs.iter_mut().find(|s| s.name == held) {
                c.fixed = Some(scales.capacity);
            }
        }
        let n_network = specs.len();
        let held_noise = structure.fixed_noise();
        for state in network.states() {
            let mut spec = scales.process_noise_spec(state);
            spec.fixed = held_noise.iter().find(|(s, _)| s == state).map(|(_, v)| *v);
            specs.push(spec);
        }
        specs.push(scales.measurement_noise_spec());
        for state in network.states() {
            specs.push(scales.initial_state_spec(state));
        }
        Self {
            structure: structure.name().to_string(),
            holds: vec![Hold::Zoh; network.inputs().len()],
            network,
            specs,
            n_network,
            p0_measured: P0,
        }
    }

    /// Hold every input as `hold` says (by its name in the network: `Ta`, `Isol`, `Q`, ...).
    pub fn held(mut self, hold: impl Fn(&str) -> Hold) -> Self {
        self.holds = self.network.inputs().iter().map(|i| hold(i)).collect();
        self
    }

    /// How each network input is held between samples, in input order.
    pub fn holds(&self) -> &[Hold] {
        &self.holds
    }

    /// The inputs the likelihood takes: the network's, then every first-order-held one a sample ahead.
    pub fn input_matrix(&self, data: &ZoneData) -> Result<DMatrix<f64>, DataError> {
        let u = data.input_matrix(self.network.inputs())?;
        Ok(discretize::held_inputs(&u, &self.holds))
    }

    /// The standard deviation (K) of the measured state's initial value in the
    /// likelihood; the other states keep [`P0`]. pySIP's convention is 0.1.
    pub fn x0_sigma(mut self, sigma: f64) -> Self {
        self.p0_measured = sigma * sigma;
        self
    }

    /// The number of states (thermal capacities).
    pub fn n_states(&self) -> usize {
        self.network.states().len()
    }

    /// The names of `theta`'s entries, in order.
    pub fn names(&self) -> Vec<String> {
        self.specs.iter().map(|s| s.name.clone()).collect()
    }

    /// The continuous state space of the network's part of `theta`.
    pub fn state_space(&self, theta: &[f64]) -> StateSpace {
        self.network.state_space(&theta[..self.n_network])
    }

    /// The noise part of `theta`: diagonal `Qc` from the states' sigmas,
    /// `R` from the measurement's, `x0` and the convention's `P0`.
    pub fn noise(&self, theta: &[f64]) -> FilterNoise {
        let n = self.n_states();
        let sig = &theta[self.n_network..self.n_network + n];
        let sy = theta[self.n_network + n];
        FilterNoise {
            qc: DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
                n,
                sig.iter().map(|s| s * s),
            )),
            r: sy * sy,
            x0: theta[self.n_network + n + 1..].to_vec(),
            p0: self.p0(),
        }
    }

    fn p0(&self) -> DMatrix<f64> {
        let measured = self.network.measured();
        DMatrix::from_fn(self.n_states(), self.n_states(), |i, j| match i == j {
            false => 0.0,
            true if measured.contains(&i) => self.p0_measured,
            true => P0,
        })
    }

    /// `Ad`, `Bd` and `Qd` of `theta` over the sampling time `ts`.
    pub fn discretized(&self, theta: &[f64], ts: f64) -> discretize::Discretized {
        let ss = self.state_space(theta);
        let noise = self.noise(theta);
        discretize::discretize_held(&ss.a, &ss.b, &noise.qc, ts, &self.holds)
    }

    /// `-ln L` of the data under parameters `theta`.
    pub fn negative_log_likelihood(&self, theta: &[f64], data: &ZoneData, u: &DMatrix<f64>) -> f64 {
        let discrete = self.discretized(theta, data.ts);
        self.negative_log_likelihood_at(theta, &discrete, data, u)
    }

    /// [`ZoneModel::negative_log_likelihood`] with `theta`'s discretization
    /// ([`ZoneModel::discretized`]) already at hand.
    pub fn negative_log_likelihood_at(
        &self,
        theta: &[f64],
        discrete: &discretize::Discretized,
        data: &ZoneData,
        u: &DMatrix<f64>,
    ) -> f64 {
        let ss = self.state_space(theta);
        let noise = self.noise(theta);
        let model = likelihood::Model {
            discrete,
            c: ss.c.as_slice(),
            r: noise.r,
            x0: &noise.x0,
            p0: &noise.p0,
        };
        likelihood::negative_log_likelihood(&model, Observations { y: &data.y, u })
    }

    /// `-ln L` and its exact gradient with respect to `theta`.
    pub fn with_gradient(
        &self,
        theta: &[f64],
        data: &ZoneData,
        u: &DMatrix<f64>,
    ) -> (f64, Vec<f64>) {
        let e = self.evaluate(theta, data, u, false);
        (e.value, e.gradient)
    }

    /// `-ln L`, its gradient and, if `information`, the Fisher information, all with respect to `theta`.
    pub fn evaluate(
        &self,
        theta: &[f64],
        data: &ZoneData,
        u: &DMatrix<f64>,
        information: bool,
    ) -> likelihood::Evaluation {
        let all: Vec<usize> = (0..theta.len()).collect();
        self.evaluate_for(theta, data, u, &all, information)
    }

    /// [`ZoneModel::evaluate`] with the gradient and information over the
    /// entries `which` of `theta` alone (in that order): the estimator asks for
    /// the free ones, and a fixed parameter's sensitivity (a block exponential,
    /// a Lyapunov solve and its share of every filter step) is work thrown away.
    pub fn evaluate_for(
        &self,
        theta: &[f64],
        data: &ZoneData,
        u: &DMatrix<f64>,
        which: &[usize],
        information: bool,
    ) -> likelihood::Evaluation {
        let discrete = self.discretized(theta, data.ts);
        self.evaluate_at(theta, &discrete, data, u, which, information)
    }

    /// [`ZoneModel::evaluate_for`] with `theta`'s discretization
    /// ([`ZoneModel::discretized`]) already at hand: the estimator's trial
    /// point, whose value it took, is where it next asks for the gradient.
    pub fn evaluate_at(
        &self,
        theta: &[f64],
        discrete: &discretize::Discretized,
        data: &ZoneData,
        u: &DMatrix<f64>,
        which: &[usize],
        information: bool,
    ) -> likelihood::Evaluation {
        let ss = self.state_space(theta);
        let noise = self.noise(theta);
        let sens = self.sensitivities(theta, &ss, &noise, discrete, data.ts, which);
        let model = likelihood::Model {
            discrete,
            c: ss.c.as_slice(),
            r: noise.r,
            x0: &noise.x0,
            p0: &noise.p0,
        };
        likelihood::evaluate(&model, &sens, Observations { y: &data.y, u }, information)
    }

    /// The derivative of the discrete model with respect to the entries `which` of `theta`.
    fn sensitivities(
        &self,
        theta: &[f64],
        ss: &StateSpace,
        noise: &FilterNoise,
        discrete: &discretize::Discretized,
        ts: f64,
        which: &[usize],
    ) -> Vec<Sensitivity> {
        let mut all =
            self.every_sensitivity(theta, ss, noise, discrete, ts, |i| which.contains(&i));
        which
            .iter()
            .map(|&i| all[i].take().expect("computed for every wanted entry"))
            .collect()
    }

    /// The derivative of the discrete model with respect to every entry `i` of
    /// `theta` for which `wanted(i)`, `None` for the others.
    fn every_sensitivity(
        &self,
        theta: &[f64],
        ss: &StateSpace,
        noise: &FilterNoise,
        discrete: &discretize::Discretized,
        ts: f64,
        wanted: impl Fn(usize) -> bool,
    ) -> Vec<Option<Sensitivity>> {
        let n = self.n_states();
        let mut out = Vec::with_capacity(theta.len());
        let first_order = self.holds.contains(&Hold::Foh);
        let gamma = discretize::input_integral(&ss.a, ts);
        // Bd0 = G0 B and Bd1 = G1 B under a first-order hold, as Bd = Gamma B under a zero-order one.
        let ramp = first_order.then(|| {
            let (_, g0, g1) = discretize::foh(&ss.a, &DMatrix::identity(n, n), ts);
            (g0, g1)
        });
        let zero_q = DMatrix::zeros(n, n);
        let noise_derivative =
            discretize::NoiseDerivative::new(&ss.a, &noise.qc, ts, &discrete.ad, &discrete.qd);
        for (i, (da, db)) in self
            .network
            .jacobian(&theta[..self.n_network])
            .into_iter()
            .enumerate()
        {
            if !wanted(i) {
                out.push(None);
                continue;
            }
            let s = if da.iter().any(|&v| v != 0.0) {
                let d = discretize::input_derivative_zoh(&ss.a, &ss.b, ts, &da, &db);
                let bd = if first_order {
                    let (d0, d1) = discretize::foh_derivative(&ss.a, &ss.b, ts, &da, &db);
                    discretize::held_columns(&d.bd, &d0, &d1, &self.holds)
                } else {
                    d.bd
                };
                Sensitivity {
                    qd: Some(noise_derivative.of(&da, &d.ad, &zero_q)),
                    ad: Some(d.ad),
                    bd: Some(bd),
                    ..Default::default()
                }
            } else {
                let bd = match &ramp {
                    Some((g0, g1)) => discretize::held_columns(
                        &(&gamma * &db),
                        &(g0 * &db),
                        &(g1 * &db),
                        &self.holds,
                    ),
                    None => &gamma * db,
                };
                Sensitivity {
                    bd: Some(bd),
                    ..Default::default()
                }
            };
            out.push(Some(s));
        }
        for i in 0..n {
            let sigma = theta[self.n_network + i];
            let mut dqc = DMatrix::zeros(n, n);
            dqc[(i, i)] = 2.0 * sigma;
            out.push(wanted(out.len()).then(|| Sensitivity {
                qd: Some(noise_derivative.of(&zero_q, &zero_q, &dqc)),
                ..Default::default()
            }));
        }
        out.push(wanted(out.len()).then(|| Sensitivity {
            r: 2.0 * theta[self.n_network + n],
            ..Default::default()
        }));
        for i in 0..n {
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            out.push(wanted(out.len()).then(|| Sensitivity {
                x0: Some(e),
                ..Default::default()
            }));
        }
        out
    }

    /// The general Kalman filter run over `data` under `theta`: one-step
    /// predictions, updated outputs and innovations, for reports.
    pub fn filter_run(&self, theta: &[f64], data: &ZoneData) -> Result<FilterRun, DataError> {
        let u = self.input_matrix(data)?;
        let noise = self.noise(theta);
        let (model, qd) = self
            .state_space(theta)
            .c2d_held(&noise.qc, data.ts, &self.holds);
        let filter = KalmanFilter::new(
            model,
            qd,
            DMatrix::from_element(1, 1, noise.r),
            DVector::from_column_slice(&noise.x0),
            noise.p0,
        );
        let y = DMatrix::from_row_slice(1, data.len(), &data.y);
        Ok(kalman::run(filter, &u, &y)?)
    }

    /// Parameter values from free coordinates (fixed ones at their value).
    pub fn from_free(&self, eta: &[f64]) -> Vec<f64> {
        self.specs
            .iter()
            .zip(eta)
            .map(|(s, &e)| s.fixed.unwrap_or_else(|| s.from_free(e)))
            .collect()
    }

    /// Whether a parameter is estimated.
    pub fn is_free(&self, i: usize) -> bool {
        self.specs[i].fixed.is_none()
    }
}
