//! The bench's house: nine zones, 23 states, a plausible RC chain per zone
//! (five of three states, four of two), with inputs Q_z for every zone,
//! then Ta and Isol, and the MPC on it as `deploy-mpc` builds it. Shared by
//! the bench, `examples/crossover.rs` and `tests/formulations.rs`, with the
//! plant they close it on ([`MinutePlant`]).

use identify::statespace::{DiscreteStateSpace, StateSpace};
use mpc::controllers::from_model::Identified;
use mpc::controllers::mpc::Mpc;
use mpc::optimizer::Formulation;
use mpc::predictor::PerfectForecast;
use mpc::settings::MpcSettings;
use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use weather::Weather;

/// The MPC on `ss` with `formulation` and horizon `n`, deploy-mpc's defaults
/// otherwise, a perfect forecast from `weather`, no observer noise added.
pub fn controller(ss: &StateSpace, weather: &Weather, formulation: Formulation, n: usize) -> Mpc {
    let nx = ss.n_states();
    let qc = DMatrix::identity(nx, nx) * 1e-6;
    let r = DMatrix::identity(9, 9) * 0.09;
    let model = Identified {
        state_space: ss,
        process_covariance: &qc,
        measurement_covariance: &r,
        air_nodes: &[],
    };
    let settings = MpcSettings::builder()
        .formulation(formulation)
        .horizon(n)
        .observer_noise(0.0)
        .build()
        .unwrap();
    let forecast = Box::new(PerfectForecast {
        weather: weather.clone(),
    });
    Mpc::from_model(model, &ss.inputs[..9], &ss.outputs, forecast, settings).unwrap()
}

/// Nine zones: air, mass and (for the first five) envelope, with inputs
/// Q_z for every zone, then Ta and Isol.
pub fn house() -> StateSpace {
    coupled(0.0)
}

/// The same with a wall of `ua` W/K between the air of each zone and the next
/// (0: block-diagonal, one block per zone).
pub fn coupled(ua: f64) -> StateSpace {
    let sizes = [3, 3, 3, 3, 3, 2, 2, 2, 2];
    let n: usize = sizes.iter().sum();
    let (mut a, mut b) = (DMatrix::zeros(n, n), DMatrix::zeros(n, 11));
    let (mut states, mut outputs) = (vec![], vec![]);
    let mut i = 0;
    for (z, &s) in sizes.iter().enumerate() {
        let f = 1.0 + 0.1 * z as f64;
        let (ci, cm, ce) = (2e6 * f, 2e7 * f, 1e7 * f);
        let (rim, rie, rea) = (2e-3, 5e-3 * f, 8e-3);
        // Air: to mass, to envelope (or straight outside), heat and sun.
        let rout = if s == 3 { rie } else { rie + rea };
        a[(i, i)] = -(1.0 / rim + 1.0 / rout) / ci;
        a[(i, i + 1)] = 1.0 / (rim * ci);
        a[(i + 1, i)] = 1.0 / (rim * cm);
        a[(i + 1, i + 1)] = -1.0 / (rim * cm);
        b[(i, z)] = 1.0 / ci;
        b[(i, 10)] = 3.0 / ci;
        if s == 3 {
            a[(i, i + 2)] = 1.0 / (rie * ci);
            a[(i + 2, i)] = 1.0 / (rie * ce);
            a[(i + 2, i + 2)] = -(1.0 / rie + 1.0 / rea) / ce;
            b[(i + 2, 9)] = 1.0 / (rea * ce);
        } else {
            b[(i, 9)] = 1.0 / (rout * ci);
        }
        states.extend((0..s).map(|k| format!("x{k}_z{z}")));
        outputs.push(format!("T_z{z}"));
        i += s;
    }
    let air: Vec<usize> = sizes
        .iter()
        .scan(0, |i, &s| {
            let at = *i;
            *i += s;
            Some(at)
        })
        .collect();
    for z in 0..8 {
        let (p, q) = (air[z], air[z + 1]);
        let (cp, cq) = (1.0 / b[(p, z)], 1.0 / b[(q, z + 1)]);
        a[(p, p)] -= ua / cp;
        a[(p, q)] += ua / cp;
        a[(q, q)] -= ua / cq;
        a[(q, p)] += ua / cq;
    }
    let mut c = DMatrix::zeros(9, n);
    let mut i = 0;
    for (z, &s) in sizes.iter().enumerate() {
        c[(z, i)] = 1.0;
        i += s;
    }
    let mut inputs: Vec<String> = (0..9).map(|z| format!("Q_z{z}")).collect();
    inputs.extend(["Ta".into(), "Isol".into()]);
    StateSpace::new(a, b, c, DMatrix::zeros(9, 11), states, inputs, outputs).unwrap()
}

/// The model itself as the plant, at minute steps from 19 degC everywhere,
/// read with 0.3 degC of seeded noise: the same draws in the same order for
/// every loop closed on it.
pub struct MinutePlant {
    truth: DiscreteStateSpace,
    x: DVector<f64>,
    rng: ChaCha8Rng,
    noise: Normal<f64>,
}

impl MinutePlant {
    pub fn new(ss: &StateSpace) -> Self {
        MinutePlant {
            truth: ss.c2d(60.0),
            x: DVector::from_element(ss.n_states(), 19.0),
            rng: ChaCha8Rng::seed_from_u64(3),
            noise: Normal::new(0.0, 0.3).unwrap(),
        }
    }

    /// The zones' noisy readings now.
    pub fn read(&mut self) -> Vec<f64> {
        (&self.truth.c * &self.x)
            .iter()
            .map(|v| v + self.noise.sample(&mut self.rng))
            .collect()
    }

    /// One minute under `u`: the heat of every zone, then Ta and Isol.
    pub fn step(&mut self, u: &DVector<f64>) {
        self.x = &self.truth.a * &self.x + &self.truth.b * u;
    }
}
