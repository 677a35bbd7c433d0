//! The MPC's settings, one plain struct with the paper's defaults (and
//! issue 12's observer and chance constraints), built as Clarabel builds
//! its `DefaultSettings`: `MpcSettings::builder().horizon(48).build()?`,
//! which checks every value. `deploy-mpc`'s flags, the demo and the bench
//! all fill this one struct; [`crate::controllers::mpc::Mpc::from_model`]
//! turns it and an identified model into a controller.

use serde::Serialize;

use crate::comfort::ComfortSchedule;
pub use crate::disturbance::Disturbance;
use crate::optimizer::{Formulation, LpSettings};
use crate::price::Price;

/// How an MPC runs. The defaults are `deploy-mpc`'s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MpcSettings {
    /// Control step, s. Default 3600 (the paper's hour).
    pub step: f64,
    /// Steps in the horizon. Default 24.
    pub horizon: usize,
    /// Comfort checkpoints per step: the bounds hold every step/N inside it,
    /// not only at its end. Default 1 (the paper's).
    pub checkpoints: usize,
    /// Heat per zone at most, W. Default 2000 (the paper's 2 kW).
    pub u_max: f64,
    /// Weight of a kelvin hour of discomfort, in price units. Default 10.
    pub weight: f64,
    /// How the LP is solved. Default [`Formulation::Simplex`].
    pub formulation: Formulation,
    /// A fixed distance inside the comfort bounds, K; `None` (the default):
    /// chance constraints at [`MpcSettings::comfort_probability`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// The probability each comfort bound holds under the observer's
    /// uncertainty, in (0.5, 1). Default 0.9.
    pub comfort_probability: f64,
    /// Time between the readings the observer assimilates, s: a divisor of
    /// the step. Default 60 (the sensors' minute).
    pub observe_every: f64,
    /// Process noise added to every observer state, K per step (standard
    /// deviation). Default 0.1: identification may drive a state's noise to
    /// zero, and a filter that trusts its model fully stops listening.
    pub observer_noise: f64,
    /// Initial variance of every observer state, K^2. Default 4.
    pub p0: f64,
    /// The unmeasured heat the observer estimates and the plan holds over
    /// the horizon ([`crate::disturbance`]). Default [`Disturbance::None`].
    pub disturbance: Disturbance,
    /// How fast that heat may wander: the standard deviation of its random
    /// walk, W per sqrt(hour). Default 20: of 10, 20 and 50 on the
    /// built-in house's four winter months, the least heat at the least
    /// discomfort (docs/benchmarks/2026-12-21-disturbances.md); a constant
    /// 300 W is still found within a day.
    pub disturbance_noise: f64,
    /// Its initial standard deviation, W. Default 300: a room's people and
    /// appliances.
    pub disturbance_sigma0: f64,
    /// The observer's initial state, degC. Default 20 (the paper's).
    pub initial_state: f64,
    /// Comfort bounds over time. Default: [`ComfortSchedule::default`].
    #[serde(skip)]
    pub comfort: ComfortSchedule,
    /// Price of heat per kWh. Default 1 (the paper's).
    #[serde(skip)]
    pub price: Price,
}

impl Default for MpcSettings {
    fn default() -> Self {
        let lp = LpSettings::default();
        Self {
            step: lp.step,
            horizon: lp.horizon,
            checkpoints: 1,
            u_max: lp.u_max,
            weight: lp.weight,
            formulation: lp.formulation,
            margin: None,
            comfort_probability: 0.9,
            observe_every: 60.0,
            observer_noise: 0.1,
            p0: 4.0,
            disturbance: Disturbance::None,
            disturbance_noise: 20.0,
            disturbance_sigma0: 300.0,
            initial_state: 20.0,
            comfort: ComfortSchedule::default(),
            price: Price::default(),
        }
    }
}

pub use identify::settings::SettingsError;

pub use fsid_base::settings::{MAX_SPREAD, MAX_U};

impl MpcSettings {
    /// A builder from the defaults, checking each setting on `build`.
    pub fn builder() -> MpcSettingsBuilder {
        MpcSettingsBuilder(Self::default())
    }

    /// The LP's share of the settings.
    pub fn lp(&self) -> LpSettings {
        LpSettings {
            horizon: self.horizon,
            step: self.step,
            u_max: self.u_max,
            weight: self.weight,
            formulation: self.formulation,
        }
    }

    /// Every value in its range, or the first that is not, by field.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let fail = |field, value: String, expected: &str| {
            Err(SettingsError {
                field,
                value,
                expected: expected.into(),
            })
        };
        let positive = [
            ("step", self.step),
            ("weight", self.weight),
            ("p0", self.p0),
            ("observe_every", self.observe_every),
            ("disturbance_sigma0", self.disturbance_sigma0),
        ];
        for (field, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return fail(field, v.to_string(), "a positive number");
            }
        }
        if self.horizon == 0 {
            return fail("horizon", "0".into(), "at least one step");
        }
        if self.checkpoints == 0 {
            return fail("checkpoints", "0".into(), "at least one per step");
        }
        identify::settings::within("u_max", self.u_max, 0.0, MAX_U, " W")?;
        identify::settings::within("observer_noise", self.observer_noise, 0.0, MAX_SPREAD, " K")?;
        identify::settings::positive_to("p0", self.p0, MAX_SPREAD * MAX_SPREAD, " K^2")?;
        identify::settings::within(
            "disturbance_noise",
            self.disturbance_noise,
            0.0,
            MAX_U,
            " W/sqrt(h)",
        )?;
        if let Some(m) = self.margin {
            identify::settings::within("margin", m, 0.0, MAX_SPREAD, " K")?;
        }
        let p = self.comfort_probability;
        if !(p > 0.5 && p < 1.0) {
            return fail(
                "comfort_probability",
                p.to_string(),
                "a probability in (0.5, 1)",
            );
        }
        identify::settings::within(
            "initial_state",
            self.initial_state,
            crate::comfort::MIN_COMFORT,
            crate::comfort::MAX_COMFORT,
            " degC",
        )?;
        let substep = 60.0_f64.min(self.step);
        let whole = |x: f64| x >= 1.0 - 1e-9 && (x - x.round()).abs() < 1e-9;
        if !(whole(self.step / self.observe_every) && whole(self.observe_every / substep)) {
            return fail(
                "observe_every",
                self.observe_every.to_string(),
                "a divisor of the step that is a multiple of the plant's substep (60 s, or the step if shorter)",
            );
        }
        Ok(())
    }
}

/// Builds [`MpcSettings`] from the defaults, one setting at a time.
#[derive(Debug, Clone)]
pub struct MpcSettingsBuilder(MpcSettings);

macro_rules! setters {
    ($($(#[$doc:meta])* $field:ident: $t:ty),* $(,)?) => {
        impl MpcSettingsBuilder {
            $(
                $(#[$doc])*
                pub fn $field(mut self, value: $t) -> Self {
                    self.0.$field = value;
                    self
                }
            )*
        }
    };
}

setters! {
    /// See [`MpcSettings::step`].
    step: f64,
    /// See [`MpcSettings::horizon`].
    horizon: usize,
    /// See [`MpcSettings::checkpoints`].
    checkpoints: usize,
    /// See [`MpcSettings::u_max`].
    u_max: f64,
    /// See [`MpcSettings::weight`].
    weight: f64,
    /// See [`MpcSettings::formulation`].
    formulation: Formulation,
    /// See [`MpcSettings::margin`].
    margin: Option<f64>,
    /// See [`MpcSettings::comfort_probability`].
    comfort_probability: f64,
    /// See [`MpcSettings::observe_every`].
    observe_every: f64,
    /// See [`MpcSettings::observer_noise`].
    observer_noise: f64,
    /// See [`MpcSettings::p0`].
    p0: f64,
    /// See [`MpcSettings::disturbance`].
    disturbance: Disturbance,
    /// See [`MpcSettings::disturbance_noise`].
    disturbance_noise: f64,
    /// See [`MpcSettings::disturbance_sigma0`].
    disturbance_sigma0: f64,
    /// See [`MpcSettings::initial_state`].
    initial_state: f64,
    /// See [`MpcSettings::comfort`].
    comfort: ComfortSchedule,
    /// See [`MpcSettings::price`].
    price: Price,
}

impl MpcSettingsBuilder {
    /// The settings, checked.
    pub fn build(self) -> Result<MpcSettings, SettingsError> {
        self.0.validate()?;
        Ok(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builder_starts_from_the_defaults_and_checks() {
        let s = MpcSettings::builder()
            .horizon(48)
            .step(1800.0)
            .build()
            .unwrap();
        assert_eq!((s.horizon, s.step, s.u_max), (48, 1800.0, 2000.0));
        assert_eq!(s.formulation, Formulation::Simplex);
        let e = MpcSettings::builder()
            .comfort_probability(1.0)
            .build()
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "comfort_probability = 1: expected a probability in (0.5, 1)"
        );
        let e = MpcSettings::builder()
            .observe_every(70.0)
            .build()
            .unwrap_err();
        assert_eq!(e.field, "observe_every");
    }
}
