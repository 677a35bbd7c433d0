//! The model predictive controller of the paper's figure 2: at each step the
//! observer turns the measurements into a state, the predictor gives the
//! weather ahead, the optimizer plans the heat over the horizon, and the
//! first step of the plan is applied. When the LP fails the loop goes on:
//! the previous plan, shifted by the steps since it was made, or, when
//! there is none left, the thermostat on the comfort schedule; each such
//! step is logged and counted.
//!
//! Each step of the plan keeps the most restrictive bound in force over that
//! step (the hour 21:00-22:00 keeps the day's 21 degC to its end, though the
//! night's 17 starts at 22:00), and each comfort checkpoint inside a step the
//! most restrictive over its own part of the step. Between decisions the
//! controller may take further readings ([`Controller::measure`]): the
//! observer assimilates each.

use fsid_base::signals::Kind;
use nalgebra::{DMatrix, DVector};

use crate::comfort::ComfortSchedule;
use crate::controller::{Controller, ControllerError};
use crate::controllers::thermostat::Thermostat;
use crate::margin::Margin;
use crate::observer::{Observer, StateEstimate};
use crate::optimizer::{Horizon, Optimizer, Plan};
use crate::predictor::{Predictor, DISTURBANCES};
use crate::price::Price;

/// Where each model signal comes from: model inputs are plant heat inputs
/// or forecast disturbances; model outputs are plant outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Wiring {
    /// For each plant input, its model input.
    pub controls: Vec<usize>,
    /// For each disturbance of the predictor, its model input.
    pub disturbances: Vec<usize>,
    /// For each model output, its plant output.
    pub outputs: Vec<usize>,
}

impl Wiring {
    /// Matches the model's signals to the plant's by name, or says which does not match.
    pub fn new(
        model_inputs: &[String],
        model_outputs: &[String],
        plant_inputs: &[String],
        plant_outputs: &[String],
    ) -> Result<Self, String> {
        let weather: Vec<String> = DISTURBANCES.iter().map(|d| d.to_string()).collect();
        Self::with_disturbances(
            model_inputs,
            model_outputs,
            plant_inputs,
            plant_outputs,
            &weather,
        )
    }

    /// The same, with the forecast's rows named `disturbances` (the weather's
    /// `Ta` and `Isol`, then any gains inputs: [`crate::predictor::WithGains`]).
    pub fn with_disturbances(
        model_inputs: &[String],
        model_outputs: &[String],
        plant_inputs: &[String],
        plant_outputs: &[String],
        disturbances: &[String],
    ) -> Result<Self, String> {
        let find = |names: &[String], n: &str| names.iter().position(|x| x == n);
        for m in model_inputs {
            if find(plant_inputs, m).is_none() && find(disturbances, m).is_none() {
                let why = if fsid_base::signals::Kind::Gains.zone(m).is_some() {
                    ": measured gains need a forecast (deploy-mpc --gains FILE, or a model fitted with their profile)"
                } else {
                    ""
                };
                return Err(format!(
                    "the model's input {m} is neither a plant input ({}) nor a forecast disturbance ({}){why}",
                    plant_inputs.join(", "),
                    disturbances.join(", ")
                ));
            }
        }
        let controls = plant_inputs
            .iter()
            .map(|p| {
                find(model_inputs, p).ok_or_else(|| {
                    format!("the plant's input {p} is not an input of the model: fit a model of every heated zone")
                })
            })
            .collect::<Result<_, _>>()?;
        let disturbances = disturbances
            .iter()
            .map(|d| {
                find(model_inputs, d).ok_or_else(|| {
                    format!("the model has no input {d}: expected Q_<zone>, Ta and Isol")
                })
            })
            .collect::<Result<_, _>>()?;
        let outputs = model_outputs
            .iter()
            .map(|o| {
                find(plant_outputs, o).ok_or_else(|| {
                    format!(
                        "the model's output {o} is not a plant output ({})",
                        plant_outputs.join(", ")
                    )
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            controls,
            disturbances,
            outputs,
        })
    }

    /// The model's input matrix split into heat (in the plant's input order,
    /// the LP's `u`) and disturbances (in the predictor's order).
    pub fn split(&self, b: &DMatrix<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        (
            b.select_columns(&self.controls),
            b.select_columns(&self.disturbances),
        )
    }
}

/// The names of the model the controller runs, for its recorded signals.
#[derive(Debug, Clone)]
pub struct Names {
    /// The model's state names (`Ti`, `Te`, ...).
    pub states: Vec<String>,
    /// The model's output names (`T_<zone>`).
    pub outputs: Vec<String>,
}

/// What the controller hands the plant each step: the plan's first heat,
/// or (for a plant that takes air temperature setpoints) the temperature the
/// plan expects at the end of the step, degC. With the `clap` feature a
/// `clap::ValueEnum`: `--mpc-output`'s values are its variants' names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Output {
    /// The plan's first heat, W.
    #[default]
    Heat,
    /// The planned air temperature at the step's end, degC.
    Setpoint,
}

/// Planned heat above which a zone counts as heated over a step, W (half a
/// watt: what the formulations agree on, `tests/formulations.rs`).
const HEATING: f64 = 0.5;

/// The model predictive controller: forecast, observe, plan, apply the first step; the thermostat when the LP fails.
pub struct Mpc {
    /// Heat or setpoints; setpoints name, for each plant input, its zone's model output.
    output: Output,
    setpoint_rows: Vec<usize>,
    /// The disturbances' forecast.
    pub predictor: Box<dyn Predictor>,
    /// The Kalman filter of the model.
    pub observer: Box<dyn Observer>,
    /// The LP over the horizon.
    pub optimizer: Box<dyn Optimizer>,
    /// The bounds it keeps.
    pub comfort: ComfortSchedule,
    /// The price it minimizes the cost at.
    pub price: Price,
    /// The control step, s.
    pub step: f64,
    /// The horizon, in control steps.
    pub horizon: usize,
    /// How far inside the comfort bounds the plan aims: the model is not
    /// the house, and a plan on the bound is below it half the time.
    pub margin: Margin,
    wiring: Wiring,
    names: Names,
    n_model_inputs: usize,
    fallback: Thermostat,
    /// The model inputs applied over the last interval.
    previous: Option<DVector<f64>>,
    /// The last plan the LP found, and the steps since.
    plan: Option<(Plan, usize)>,
    last: Option<StepRecord>,
    fallbacks: usize,
    /// Whether the plan has had to use the comfort slack yet (said once).
    slack_said: bool,
}

/// What one step leaves to record.
struct StepRecord {
    estimate: StateEstimate,
    forecast: DVector<f64>,
    bounds: (f64, f64),
    /// The margin of each output over the first step, K.
    margin: Vec<f64>,
    price: f64,
    objective: f64,
    iterations: f64,
    slack: f64,
    fell_back: bool,
}

/// The pieces of an [`Mpc`] (see [`Mpc::from_model`] for the usual way of
/// making them from an identified model and [`crate::settings::MpcSettings`]).
pub struct Parts {
    /// The disturbances' forecast.
    pub predictor: Box<dyn Predictor>,
    /// The Kalman filter of the model.
    pub observer: Box<dyn Observer>,
    /// The LP over the horizon.
    pub optimizer: Box<dyn Optimizer>,
    /// Which model signal is which plant signal.
    pub wiring: Wiring,
    /// The model's state and output names, for the record.
    pub names: Names,
    /// Inputs of the model (heat and disturbances).
    pub n_model_inputs: usize,
    /// The bounds it keeps.
    pub comfort: ComfortSchedule,
    /// The price it minimizes the cost at.
    pub price: Price,
    /// The control step, s.
    pub step: f64,
    /// The horizon, in control steps.
    pub horizon: usize,
    /// The fallback thermostat's heat per zone, W.
    pub u_max: f64,
    /// How far inside the comfort bounds the plan aims.
    pub margin: Margin,
}

impl Mpc {
    /// The controller of `parts`.
    pub fn new(parts: Parts) -> Self {
        let Parts {
            predictor,
            observer,
            optimizer,
            wiring,
            names,
            n_model_inputs,
            comfort,
            price,
            step,
            horizon,
            u_max,
            margin,
        } = parts;
        let fallback = Thermostat::new(comfort.clone(), wiring.controls.len(), u_max);
        Self {
            output: Output::Heat,
            setpoint_rows: Vec::new(),
            predictor,
            observer,
            optimizer,
            comfort,
            price,
            step,
            horizon,
            margin,
            wiring,
            names,
            n_model_inputs,
            fallback,
            previous: None,
            plan: None,
            last: None,
            fallbacks: 0,
            slack_said: false,
        }
    }

    /// Hand the plant setpoints: the planned `T_<zone>` for each input
    /// `Q_<zone>` (in the plant's input order), or say which has none.
    pub fn output_setpoints(&mut self, plant_inputs: &[String]) -> Result<(), String> {
        self.setpoint_rows = plant_inputs
            .iter()
            .map(|q| {
                let zone = Kind::Heat.zone(q).unwrap_or(q);
                let t = Kind::Temperature.of(zone);
                self.names.outputs.iter().position(|o| *o == t).ok_or_else(|| {
                    format!("--mpc-output setpoint: the plant's input {q} has no model output {t} to plan a setpoint by")
                })
            })
            .collect::<Result<_, _>>()?;
        self.output = Output::Setpoint;
        Ok(())
    }

    /// The setpoints of this step: where the plan heats a zone, the
    /// temperature it plans for the step's end; where it gives the zone no
    /// heat (or the LP failed), the comfort's lower bound in force at the
    /// step's start, so that the zone floats as planned and the plant's
    /// local controller heats only to keep the bound. A setpoint on the
    /// plan's free-floating temperature would have the plant heat wherever
    /// the model cools a little slower than the house; one on the bound that
    /// comes into force at the step's end (the day's 21 degC at 6:00 for the
    /// step before) would have it pre-heat a whole step early, where the
    /// plan saw no need.
    fn setpoints(&self, t: f64, fell_back: bool) -> Vec<f64> {
        let planned = self.plan.as_ref().filter(|_| !fell_back);
        let bound = self.comfort.at(t).0;
        self.setpoint_rows
            .iter()
            .enumerate()
            .map(|(p, &o)| match planned {
                Some((plan, _)) if plan.u[(p, 0)] > HEATING => plan.outputs[(o, 0)],
                // A plan that gives up comfort here (its slack cheaper than
                // the heat) lets the zone fall to what it planned.
                Some((plan, _)) => bound.min(plan.outputs[(o, 0)]),
                None => bound,
            })
            .collect()
    }

    /// Comfort bounds at the checkpoints of steps 0..N-1, with the margins
    /// taken in, and the price over each step.
    fn schedule(&self, t: f64, covariance: &DMatrix<f64>) -> Schedule {
        let ny = self.wiring.outputs.len();
        let fractions = self.optimizer.checkpoints();
        let m = fractions.len();
        let margin = self.margin.over(covariance, ny, self.horizon);
        let (mut low, mut high) = (
            DMatrix::zeros(ny, self.horizon * m),
            DMatrix::zeros(ny, self.horizon * m),
        );
        for k in 0..self.horizon {
            let start = t + k as f64 * self.step;
            let mut from = start;
            for (j, f) in fractions.iter().enumerate() {
                let to = start + f * self.step;
                let (l, h) = self.comfort.strictest(from, to);
                from = to;
                for o in 0..ny {
                    // The margin never crosses the bounds over: at most half the band.
                    let mg = margin[(o, k)].min(0.5 * (h - l));
                    low[(o, k * m + j)] = l + mg;
                    high[(o, k * m + j)] = h - mg;
                }
            }
        }
        let price = (0..self.horizon)
            .map(|k| self.price.at(t + k as f64 * self.step))
            .collect();
        Schedule {
            low,
            high,
            price,
            margin: margin.column(0).iter().copied().collect(),
        }
    }

    /// Says once that the plan needed the comfort slack: bounds out of the
    /// heaters' reach are no error, the LP then minimises the discomfort.
    fn note_slack(&mut self, t: f64, slack: f64) {
        if slack > 1e-6 && !self.slack_said {
            self.slack_said = true;
            tracing::warn!(
                "at t = {t} s the plan cannot keep the comfort bounds (margin included) and runs on \
                 its slack, the discomfort weighed by --weight; said once: closed_loop.csv's `slack` has every step"
            );
        }
    }

    /// The heat per plant input when the LP has no answer.
    fn fall_back(&mut self, t: f64, measured: &[f64]) -> Result<Vec<f64>, ControllerError> {
        self.fallbacks += 1;
        if let Some((plan, age)) = &self.plan {
            if *age < plan.u.ncols() {
                let column = plan.u.column(*age);
                tracing::warn!(t, age, "the LP failed: applying the previous plan, shifted");
                return Ok(column.iter().copied().collect());
            }
        }
        tracing::warn!(
            t,
            "the LP failed and no plan is left: the thermostat takes over"
        );
        self.fallback.control(t, measured)
    }
}

impl Mpc {
    /// The model's outputs among the plant's.
    fn outputs(&self, measured: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.wiring.outputs.len(),
            self.wiring.outputs.iter().map(|&i| measured[i]),
        )
    }
}

impl Controller for Mpc {
    fn control(&mut self, t: f64, measured: &[f64]) -> Result<Vec<f64>, ControllerError> {
        let y = self.outputs(measured);
        let estimate = self.observer.observe(&y, self.previous.as_ref());
        let d = self
            .predictor
            .forecast(t, self.step, self.horizon)
            .map_err(|e| ControllerError(e.to_string()))?;
        let Schedule {
            low,
            high,
            price,
            margin,
        } = self.schedule(t, &estimate.covariance);
        let horizon = Horizon {
            x0: &estimate.x,
            disturbances: &d,
            low: &low,
            high: &high,
            price: &price,
        };
        let (heat, objective, iterations, slack, fell_back) = match self.optimizer.plan(&horizon) {
            Ok(plan) => {
                let heat = plan.u.column(0).iter().copied().collect();
                let stats = (
                    plan.objective,
                    plan.iterations as f64,
                    plan.delta.column(0).sum(),
                );
                self.plan = Some((plan, 0));
                (heat, stats.0, stats.1, stats.2, false)
            }
            Err(e) => {
                tracing::debug!(t, error = %e, "LP");
                let heat = self.fall_back(t, measured)?;
                (heat, f64::NAN, f64::NAN, f64::NAN, true)
            }
        };
        self.note_slack(t, slack);
        if let Some((_, age)) = &mut self.plan {
            *age += 1;
        }
        let mut inputs = DVector::zeros(self.n_model_inputs);
        for (p, &m) in self.wiring.controls.iter().enumerate() {
            inputs[m] = heat[p];
        }
        for (r, &m) in self.wiring.disturbances.iter().enumerate() {
            inputs[m] = d[(r, 0)];
        }
        self.previous = Some(inputs);
        self.last = Some(StepRecord {
            estimate,
            forecast: d.column(0).into_owned(),
            bounds: self.comfort.at(t),
            margin,
            price: price[0],
            objective,
            iterations,
            slack,
            fell_back,
        });
        if self.output == Output::Setpoint {
            return Ok(self.setpoints(t, fell_back));
        }
        Ok(heat)
    }

    fn signal_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.predictor.names();
        names.extend(
            [
                "T_low",
                "T_high",
                "price",
                "objective",
                "iterations",
                "slack",
                "fallback",
            ]
            .map(String::from),
        );
        for o in &self.names.outputs {
            names.push(format!("{o}_predicted"));
            names.push(format!("{o}_updated"));
            names.push(format!("{o}_margin"));
        }
        for s in &self.names.states {
            names.push(format!("x_{s}"));
            names.push(format!("sigma_{s}"));
        }
        for s in &self.names.states {
            for o in &self.names.outputs {
                names.push(format!("K_{s}_{o}"));
            }
        }
        // P is symmetric: its upper triangle.
        for (i, a) in self.names.states.iter().enumerate() {
            for b in &self.names.states[i..] {
                names.push(format!("P_{a}_{b}"));
            }
        }
        names
    }

    fn signals(&self, out: &mut Vec<f64>) {
        let Some(r) = &self.last else { return };
        out.extend(r.forecast.iter());
        out.extend([
            r.bounds.0,
            r.bounds.1,
            r.price,
            r.objective,
            r.iterations,
            r.slack,
            r.fell_back as u8 as f64,
        ]);
        for o in 0..self.names.outputs.len() {
            out.push(r.estimate.predicted[o]);
            out.push(r.estimate.updated[o]);
            out.push(r.margin[o]);
        }
        for s in 0..self.names.states.len() {
            out.push(r.estimate.x[s]);
            out.push(r.estimate.sigma(s));
        }
        for s in 0..self.names.states.len() {
            for o in 0..self.names.outputs.len() {
                out.push(r.estimate.gain[(s, o)]);
            }
        }
        let n = self.names.states.len();
        for i in 0..n {
            for j in i..n {
                out.push(r.estimate.covariance[(i, j)]);
            }
        }
    }

    fn fallbacks(&self) -> usize {
        self.fallbacks
    }

    fn measure(&mut self, _t: f64, measured: &[f64]) {
        let y = self.outputs(measured);
        self.observer.assimilate(&y, self.previous.as_ref());
    }

    /// The heat the plant delivered (under setpoints) replaces the planned
    /// heat as the observer's input over the interval just ended.
    fn applied(&mut self, inputs: &[f64]) {
        if let Some(previous) = &mut self.previous {
            for (p, &m) in self.wiring.controls.iter().enumerate() {
                if let Some(q) = inputs.get(p) {
                    previous[m] = *q;
                }
            }
        }
    }
}

/// The bounds and prices of one step's LP.
struct Schedule {
    low: DMatrix<f64>,
    high: DMatrix<f64>,
    price: Vec<f64>,
    margin: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn wiring_matches_by_name_and_says_what_is_missing() {
        let model_in = names(&["Q_b", "Q_a", "Ta", "Isol"]);
        let w = Wiring::new(
            &model_in,
            &names(&["T_b", "T_a"]),
            &names(&["Q_a", "Q_b"]),
            &names(&["T_a", "T_b"]),
        )
        .unwrap();
        assert_eq!(w.controls, [1, 0]);
        assert_eq!(w.disturbances, [2, 3]);
        assert_eq!(w.outputs, [1, 0]);
        let e = Wiring::new(
            &model_in,
            &names(&["T_a"]),
            &names(&["Q_a", "Q_c"]),
            &names(&["T_a"]),
        )
        .unwrap_err();
        assert_eq!(e, "the model's input Q_b is neither a plant input (Q_a, Q_c) nor a forecast disturbance (Ta, Isol)");
        let e = Wiring::new(
            &names(&["Q_a", "Ta"]),
            &names(&["T_a"]),
            &names(&["Q_a"]),
            &names(&["T_a"]),
        )
        .unwrap_err();
        assert_eq!(
            e,
            "the model has no input Isol: expected Q_<zone>, Ta and Isol"
        );
    }

    /// An optimizer that answers twice, then never again.
    struct Flaky {
        calls: usize,
    }

    impl Optimizer for Flaky {
        fn plan(&mut self, h: &Horizon) -> Result<Plan, crate::optimizer::OptimizerError> {
            self.calls += 1;
            if self.calls > 2 {
                return Err(crate::optimizer::OptimizerError::Failed(
                    "NumericalError".into(),
                ));
            }
            let n = h.price.len();
            Ok(Plan {
                u: DMatrix::from_fn(1, n, |_, k| 100.0 * (k + 1) as f64),
                delta: DMatrix::zeros(1, n),
                outputs: DMatrix::zeros(1, n),
                objective: 0.0,
                iterations: 1,
            })
        }
    }

    /// One room, T+ = 0.9 T + 0.1 Ta + 0.002 K/W u per hour, at 21 degC with
    /// Ta = 0, planned at Monday 21:00 under the default schedule.
    fn room(checkpoints: Vec<crate::optimizer::Checkpoint>) -> Mpc {
        room_at(checkpoints, 21.0)
    }

    /// [`room`] with its observer sure the air is at `x0` degC.
    fn room_at(checkpoints: Vec<crate::optimizer::Checkpoint>, x0: f64) -> Mpc {
        use crate::observer::KalmanObserver;
        use crate::optimizer::{LinearMpc, LpModel, LpSettings};
        use crate::predictor::Tabulated;
        use identify::kalman::KalmanFilter;
        use identify::statespace::DiscreteStateSpace;
        let m = |r: usize, c: usize, v: f64| DMatrix::from_element(r, c, v);
        let b = DMatrix::from_row_slice(1, 3, &[0.002, 0.1, 0.0]);
        let model = DiscreteStateSpace {
            a: m(1, 1, 0.9),
            b: b.clone(),
            c: m(1, 1, 1.0),
            d: m(1, 3, 0.0),
            ts: 3600.0,
            states: names(&["Ti_a"]),
            inputs: names(&["Q_a", "Ta", "Isol"]),
            outputs: names(&["T_a"]),
        };
        let filter = KalmanFilter::new(
            model,
            m(1, 1, 1e-4),
            m(1, 1, 0.09),
            DVector::from_element(1, x0),
            m(1, 1, 1e-6),
        );
        let wiring = Wiring::new(
            &names(&["Q_a", "Ta", "Isol"]),
            &names(&["T_a"]),
            &names(&["Q_a"]),
            &names(&["T_a"]),
        )
        .unwrap();
        let (bu, bd) = wiring.split(&b);
        let mut lp_model = LpModel::sampled(m(1, 1, 0.9), bu, bd, m(1, 1, 1.0));
        if !checkpoints.is_empty() {
            lp_model.checkpoints = checkpoints;
        }
        let lp = LinearMpc::new(
            lp_model,
            LpSettings {
                horizon: 3,
                ..LpSettings::default()
            },
        )
        .unwrap();
        Mpc::new(Parts {
            predictor: Box::new(Tabulated {
                time: vec![0.0, 1e6],
                ta: vec![0.0; 2],
                isol: vec![0.0; 2],
            }),
            observer: Box::new(KalmanObserver::new(filter)),
            optimizer: Box::new(lp),
            wiring,
            names: Names {
                states: names(&["Ti_a"]),
                outputs: names(&["T_a"]),
            },
            n_model_inputs: 3,
            comfort: ComfortSchedule::default(),
            price: Price::default(),
            step: 3600.0,
            horizon: 3,
            u_max: 2000.0,
            margin: Margin::default(),
        })
    }

    /// The night's 17 degC starts at 22:00, but the hour before it is
    /// occupied: the plan holds 21 to its end, (21 - 0.9 * 21) / 0.002 W.
    #[test]
    fn the_last_occupied_hour_keeps_its_bound_to_its_end() {
        let mut mpc = room(vec![]);
        let heat = mpc.control(21.0 * 3600.0, &[21.0]).unwrap()[0];
        assert!((heat - 1050.0).abs() < 1e-3, "{heat} W");
        // And the hour before 7:00 reaches the day's bound by 7:00.
        let mut mpc = room(vec![]);
        let heat = mpc.control(6.0 * 3600.0, &[21.0]).unwrap()[0];
        assert!((heat - 1050.0).abs() < 1e-3, "{heat} W");
    }

    /// A warm room coasts through the hour before 7:00 to the day's bound:
    /// the plan gives no heat, and the setpoint is the night's 17 degC in
    /// force over that hour, not the 21 that starts at its end.
    #[test]
    fn a_setpoint_where_the_plan_gives_no_heat_is_the_bound_in_force() {
        let mut mpc = room_at(vec![], 25.0);
        mpc.output_setpoints(&names(&["Q_a"])).unwrap();
        let set = mpc.control(6.0 * 3600.0, &[25.0]).unwrap();
        assert_eq!(set, vec![17.0]);
        // Where it heats, the temperature it plans for the step's end.
        let mut mpc = room(vec![]);
        mpc.output_setpoints(&names(&["Q_a"])).unwrap();
        let set = mpc.control(6.0 * 3600.0, &[21.0]).unwrap();
        assert!((set[0] - 21.0).abs() < 1e-6, "{set:?}");
    }

    /// Checkpoints at 6:30 and 7:00 in the step from 6:00: the first keeps
    /// the night's bound of (6:00, 6:30], the second the day's from 7:00.
    #[test]
    fn checkpoints_keep_the_bound_over_their_own_part_of_the_step() {
        use crate::optimizer::Checkpoint;
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let half = |fraction: f64, a: f64, bu: f64, bd: f64| Checkpoint {
            fraction,
            a: m(a),
            bu: m(bu),
            bd: m(bd),
        };
        let mpc = room(vec![
            half(0.5, 0.95, 0.001, 0.05),
            half(1.0, 0.9, 0.002, 0.1),
        ]);
        let s = mpc.schedule(6.0 * 3600.0, &m(0.0));
        assert_eq!(s.low.shape(), (1, 6));
        assert_eq!(
            s.low.iter().copied().collect::<Vec<_>>(),
            [17.0, 21.0, 21.0, 21.0, 21.0, 21.0]
        );
        assert_eq!(s.high[(0, 0)], 26.0);
        assert_eq!(s.high[(0, 1)], 24.0);
    }

    #[test]
    fn a_failing_lp_falls_back_to_the_shifted_plan_then_the_thermostat() {
        use crate::observer::KalmanObserver;
        use crate::predictor::Tabulated;
        use identify::kalman::KalmanFilter;
        use identify::statespace::DiscreteStateSpace;
        let m = |r: usize, c: usize, v: f64| DMatrix::from_element(r, c, v);
        let model = DiscreteStateSpace {
            a: m(1, 1, 0.9),
            b: m(1, 3, 0.01),
            c: m(1, 1, 1.0),
            d: m(1, 3, 0.0),
            ts: 3600.0,
            states: names(&["Ti_a"]),
            inputs: names(&["Q_a", "Ta", "Isol"]),
            outputs: names(&["T_a"]),
        };
        let filter = KalmanFilter::new(
            model,
            m(1, 1, 0.01),
            m(1, 1, 0.09),
            DVector::from_element(1, 20.0),
            m(1, 1, 1.0),
        );
        let wiring = Wiring::new(
            &names(&["Q_a", "Ta", "Isol"]),
            &names(&["T_a"]),
            &names(&["Q_a"]),
            &names(&["T_a"]),
        )
        .unwrap();
        let forecast = Tabulated {
            time: vec![0.0, 1e6],
            ta: vec![0.0; 2],
            isol: vec![0.0; 2],
        };
        let mut mpc = Mpc::new(Parts {
            predictor: Box::new(forecast),
            observer: Box::new(KalmanObserver::new(filter)),
            optimizer: Box::new(Flaky { calls: 0 }),
            wiring,
            names: Names {
                states: names(&["Ti_a"]),
                outputs: names(&["T_a"]),
            },
            n_model_inputs: 3,
            comfort: ComfortSchedule::default(),
            price: Price::default(),
            step: 3600.0,
            horizon: 3,
            u_max: 2000.0,
            margin: Margin::default(),
        });
        let eight = 8.0 * 3600.0; // Monday 8:00: the lower bound is 21
        let heat: Vec<f64> = (0..6)
            .map(|k| mpc.control(eight + k as f64 * 3600.0, &[20.0]).unwrap()[0])
            .collect();
        // Two plans, then the second plan's steps 1 and 2, then the thermostat (20 < 21: on).
        assert_eq!(heat, [100.0, 100.0, 200.0, 300.0, 2000.0, 2000.0]);
        assert_eq!(mpc.fallbacks(), 4);
        let mut signals = Vec::new();
        mpc.signals(&mut signals);
        assert_eq!(signals.len(), mpc.signal_names().len());
    }
}
