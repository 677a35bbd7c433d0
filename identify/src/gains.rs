//! Learned gains profiles (`fsid fit --gains daily|weekly`): the heat into a
//! zone's air node that no column measures (people, appliances, lighting),
//! as a time-of-week profile estimated with the RC parameters.
//!
//! The design, and why. A profile is a few known signals of time, the
//! [`fsid_base::signals::GAINS_BASIS`]: a constant and two harmonics of the
//! day (`daily`, 5 signals), and for `weekly` a weekend indicator and the
//! weekend's first daily harmonic (8 signals). Each enters the air node `Ti`
//! as a heat input with an estimated coefficient (W per unit of the signal,
//! parameters `qp_<signal>`), so the zone model stays linear in its inputs:
//! the likelihood, its exact gradient and the nesting of the structures are
//! those of any other input, and the MPC's observer and LP see the same
//! signals as named columns of `B`. A small Fourier basis rather than 24 or
//! 168 hourly steps because a household's day is smooth at the scale of the
//! building's time constants: two harmonics reproduce the shipped house's
//! residential schedule with a correlation of 0.91 (three: 0.92, one: 0.54),
//! for 5 parameters, where hourly steps would add 24 to 168 badly determined
//! ones, each correlated with its neighbours through the air's capacity.
//!
//! The calendar. A data file's numeric time counts seconds from 1 January
//! 00:00 of its year (the weather files', `fsid excite`'s and deploy-mpc's
//! clock), its timestamps from the Unix epoch; both origins are midnights,
//! so the time of day is `t mod 86 400` in either. The weekday of day 0 is
//! [`Calendar::first_weekday`]: Thursday for the epoch (1970-01-01), Monday
//! for a year's seconds (as deploy-mpc's comfort schedule's default
//! `first_weekday`). model.json records both ([`GainsSpec::calendar`]).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use fsid_base::signals::GAINS_BASIS;

use crate::building::Columns;
use crate::controller_model::Attempt;

/// Which profile a fit learns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Profile {
    /// No profile: the unmeasured heat is left to the noise (the paper's model).
    #[default]
    None,
    /// The same day every day: a constant and two daily harmonics.
    Daily,
    /// The daily profile with a weekend offset and weekend first harmonic.
    Weekly,
}

impl Profile {
    /// Every profile, as `--gains` and Python's `gains=` name them.
    pub const ALL: [Profile; 3] = [Profile::None, Profile::Daily, Profile::Weekly];

    /// Its name: `none`, `daily`, `weekly`.
    pub fn name(self) -> &'static str {
        match self {
            Profile::None => "none",
            Profile::Daily => "daily",
            Profile::Weekly => "weekly",
        }
    }

    /// The profile named `s`.
    pub fn parse(s: &str) -> Option<Profile> {
        Profile::ALL.into_iter().find(|p| p.name() == s)
    }

    /// The signals of the profile, in the order of [`GAINS_BASIS`].
    pub fn basis(self) -> &'static [&'static str] {
        match self {
            Profile::None => &[],
            Profile::Daily => &GAINS_BASIS[..5],
            Profile::Weekly => &GAINS_BASIS[..],
        }
    }

    /// The hours a profile table spans: a day or a week.
    pub fn hours(self) -> usize {
        match self {
            Profile::Weekly => 168,
            _ => 24,
        }
    }
}

/// What time zero of a data file is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// 1 January 00:00 of the data's year: numeric time columns.
    YearStart,
    /// 1970-01-01 00:00 in the time the timestamps were written in.
    UnixEpoch,
}

/// The calendar a profile's time of week is read on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Calendar {
    /// What time zero is.
    pub origin: Origin,
    /// The weekday of the day starting at time zero, 0 = Monday.
    pub first_weekday: u32,
}

impl Calendar {
    /// The calendar of a data file's time column: timestamps or seconds of a year.
    pub fn of(timestamps: bool) -> Self {
        if timestamps {
            Self {
                origin: Origin::UnixEpoch,
                first_weekday: 3,
            }
        } else {
            Self::default()
        }
    }

    /// The weekday of time `t`, 0 = Monday.
    pub fn weekday(&self, t: f64) -> u32 {
        let day = (t / 86_400.0).floor() as i64 + i64::from(self.first_weekday);
        day.rem_euclid(7) as u32
    }

    /// The first time at or after zero whose weekday is `weekday`, at midnight.
    fn midnight_of(&self, weekday: u32) -> f64 {
        let day = (i64::from(weekday) - i64::from(self.first_weekday)).rem_euclid(7);
        day as f64 * 86_400.0
    }
}

impl Default for Calendar {
    fn default() -> Self {
        Self {
            origin: Origin::YearStart,
            first_weekday: 0,
        }
    }
}

/// A fit's profile: which, and on what calendar. model.json's `gains`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainsSpec {
    /// Daily or weekly.
    pub profile: Profile,
    /// How the data's time reads as a time of week.
    pub calendar: Calendar,
    /// The profile's signals, inputs of every zone's model.
    pub basis: Vec<String>,
}

/// The prefix of a profile's coefficients among a zone's parameters.
pub const PARAMETER_PREFIX: &str = "qp_";

/// The coefficient of `signal` among a zone's parameters (`qp_gains_cos1d`).
pub fn parameter(signal: &str) -> String {
    format!("{PARAMETER_PREFIX}{signal}")
}

/// Whether `name` is one of a profile's signals.
pub fn is_basis(name: &str) -> bool {
    GAINS_BASIS.contains(&name)
}

impl GainsSpec {
    /// The spec of `profile` on `calendar`; `None` for [`Profile::None`].
    pub fn new(profile: Profile, calendar: Calendar) -> Option<Self> {
        (profile != Profile::None).then(|| Self {
            profile,
            calendar,
            basis: profile.basis().iter().map(|s| s.to_string()).collect(),
        })
    }

    /// Signal `name` at time `t`, s.
    pub fn value(&self, name: &str, t: f64) -> f64 {
        let w = std::f64::consts::TAU * (t.rem_euclid(86_400.0) / 86_400.0);
        let weekend = f64::from(u8::from(self.calendar.weekday(t) >= 5));
        match name {
            "gains_one" => 1.0,
            "gains_cos1d" => w.cos(),
            "gains_sin1d" => w.sin(),
            "gains_cos2d" => (2.0 * w).cos(),
            "gains_sin2d" => (2.0 * w).sin(),
            "gains_weekend" => weekend,
            "gains_weekend_cos1d" => weekend * w.cos(),
            "gains_weekend_sin1d" => weekend * w.sin(),
            _ => f64::NAN,
        }
    }

    /// Every signal of the profile at `t`, in [`GainsSpec::basis`]'s order.
    pub fn values(&self, t: f64) -> Vec<f64> {
        self.basis.iter().map(|b| self.value(b, t)).collect()
    }

    /// The mean of every signal over hour `h` of the profile's table (from
    /// Monday 00:00 for a week) as a model sampled every `ts` seconds holds
    /// it: the samples that start in the hour, each held over its interval.
    pub fn hour_mean(&self, h: usize, ts: f64) -> Vec<f64> {
        let start = match self.profile {
            Profile::Weekly => self.calendar.midnight_of((h / 24) as u32),
            _ => 0.0,
        } + (h % 24) as f64 * 3600.0;
        let n = ((3600.0 / ts).round() as usize).max(1);
        let mut mean = vec![0.0; self.basis.len()];
        for j in 0..n {
            let t = start + j as f64 * 3600.0 / n as f64;
            for (m, v) in mean.iter_mut().zip(self.values(t)) {
                *m += v / n as f64;
            }
        }
        mean
    }
}

/// One coefficient of a zone's profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    /// The signal it multiplies.
    pub signal: String,
    /// W per unit of the signal.
    pub value: f64,
    /// Its standard error, W; `null` where the Hessian gave none.
    pub std_err: Option<f64>,
}

/// Where a zone's profile comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    /// Estimated with the RC parameters: heat no column measures.
    Fitted,
    /// A least-squares fit of the measured `Qg_<zone>` column on the
    /// signals: the forecast of measured gains where no file gives one.
    Measured,
}

/// A zone's profile: its coefficients and the hourly table they make.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ZoneProfile {
    /// Fitted (unmeasured heat) or a regression of the measured gains.
    pub source: Source,
    /// One per signal of [`GainsSpec::basis`].
    pub coefficients: Vec<Coefficient>,
    /// W into the air node, hour by hour (24, or 168 from Monday 00:00).
    pub hourly: Vec<f64>,
    /// The hourly values' standard errors, W, where the coefficients' covariance is known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hourly_std_err: Option<Vec<f64>>,
}

impl ZoneProfile {
    /// The profile's heat at time `t`, W.
    pub fn at(&self, spec: &GainsSpec, t: f64) -> f64 {
        self.coefficients
            .iter()
            .map(|c| c.value * spec.value(&c.signal, t))
            .sum()
    }

    /// The profile an attempt estimated, with the hourly standard errors from
    /// its parameters' correlation; `None` if it has no coefficients.
    pub fn of_attempt(spec: &GainsSpec, attempt: &Attempt, ts: f64) -> Option<Self> {
        let coefficients = spec
            .basis
            .iter()
            .map(|b| {
                let p = attempt.parameters.get(&parameter(b))?;
                Some(Coefficient {
                    signal: b.clone(),
                    value: p.value,
                    std_err: p.std_err,
                })
            })
            .collect::<Option<Vec<_>>>()?;
        let covariance = attempt.correlation.as_ref().and_then(|corr| {
            let index: Vec<usize> = spec
                .basis
                .iter()
                .map(|b| corr.names.iter().position(|n| *n == parameter(b)))
                .collect::<Option<_>>()?;
            let se: Vec<f64> = coefficients
                .iter()
                .map(|c| c.std_err)
                .collect::<Option<_>>()?;
            let k = se.len();
            Some(DMatrix::from_fn(k, k, |i, j| {
                corr.matrix[(index[i], index[j])] * se[i] * se[j]
            }))
        });
        Some(Self::tabulated(
            spec,
            Source::Fitted,
            coefficients,
            covariance,
            ts,
        ))
    }

    /// The least-squares profile of measured gains `q` (W) at times `time`:
    /// a measured `Qg_<zone>` column's forecast. `None` if the signals do not
    /// span the record (too short, gaps everywhere).
    pub fn regression(spec: &GainsSpec, time: &[f64], q: &[f64], ts: f64) -> Option<Self> {
        let rows: Vec<(Vec<f64>, f64)> = time
            .iter()
            .zip(q)
            .filter(|(_, q)| q.is_finite())
            .map(|(t, q)| (spec.values(*t), *q))
            .collect();
        let k = spec.basis.len();
        if rows.len() <= k {
            return None;
        }
        let m = DMatrix::from_fn(rows.len(), k, |i, j| rows[i].0[j]);
        let v = DVector::from_iterator(rows.len(), rows.iter().map(|r| r.1));
        let normal = (m.transpose() * &m).try_inverse()?;
        let c = &normal * m.transpose() * &v;
        let residual = &v - &m * &c;
        let s2 = residual.norm_squared() / (rows.len() - k) as f64;
        let covariance = normal * s2;
        let coefficients = spec
            .basis
            .iter()
            .enumerate()
            .map(|(i, b)| Coefficient {
                signal: b.clone(),
                value: c[i],
                std_err: Some(covariance[(i, i)].sqrt()),
            })
            .collect();
        Some(Self::tabulated(
            spec,
            Source::Measured,
            coefficients,
            Some(covariance),
            ts,
        ))
    }

    fn tabulated(
        spec: &GainsSpec,
        source: Source,
        coefficients: Vec<Coefficient>,
        covariance: Option<DMatrix<f64>>,
        ts: f64,
    ) -> Self {
        let c = DVector::from_iterator(coefficients.len(), coefficients.iter().map(|c| c.value));
        let hours: Vec<DVector<f64>> = (0..spec.profile.hours())
            .map(|h| DVector::from_vec(spec.hour_mean(h, ts)))
            .collect();
        let hourly = hours.iter().map(|a| a.dot(&c)).collect();
        let hourly_std_err = covariance.map(|s| {
            hours
                .iter()
                .map(|a| (a.transpose() * &s * a)[0].max(0.0).sqrt())
                .collect()
        });
        Self {
            source,
            coefficients,
            hourly,
            hourly_std_err,
        }
    }
}

/// A building's data with a profile's signals as columns beside its own, so
/// that the fit and validation read them as any input.
pub struct WithBasis<'a, C: Columns> {
    inner: &'a C,
    spec: Option<&'a GainsSpec>,
}

impl<'a, C: Columns> WithBasis<'a, C> {
    /// `inner`'s columns, and `spec`'s signals where there is one.
    pub fn new(inner: &'a C, spec: Option<&'a GainsSpec>) -> Self {
        Self { inner, spec }
    }

    fn signal(&self, name: &str) -> Option<&GainsSpec> {
        self.spec.filter(|s| s.basis.iter().any(|b| b == name))
    }
}

impl<C: Columns> Columns for WithBasis<'_, C> {
    fn time(&self) -> &[f64] {
        self.inner.time()
    }
    fn names(&self) -> Vec<String> {
        let mut names = self.inner.names();
        if let Some(s) = self.spec {
            names.extend(s.basis.iter().cloned());
        }
        names
    }
    fn column(&self, name: &str) -> Result<Vec<f64>, String> {
        match self.signal(name) {
            Some(s) => Ok(self.time().iter().map(|t| s.value(name, *t)).collect()),
            None => self.inner.column(name),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_calendar_reads_weekdays_from_its_origin() {
        let epoch = Calendar::of(true);
        // 1970-01-01 was a Thursday; 1970-01-03 a Saturday.
        assert_eq!(epoch.weekday(0.0), 3);
        assert_eq!(epoch.weekday(2.0 * 86_400.0 + 5.0), 5);
        let year = Calendar::of(false);
        assert_eq!(year.weekday(6.0 * 86_400.0), 6);
        assert_eq!(year.weekday(-1.0), 6);
        let w = GainsSpec::new(Profile::Weekly, epoch).unwrap();
        // Hour 5 * 24 of the table is Saturday 00:00: the weekend signal is on.
        assert_eq!(w.hour_mean(5 * 24, 3600.0)[5], 1.0);
        assert_eq!(w.hour_mean(4 * 24, 3600.0)[5], 0.0);
    }

    /// A regression of a signal made of the basis recovers its coefficients
    /// (the truth is the sum written out), and its hourly table is that sum.
    #[test]
    fn a_regression_recovers_a_profile_made_of_its_signals() {
        let spec = GainsSpec::new(Profile::Daily, Calendar::default()).unwrap();
        let time: Vec<f64> = (0..24 * 14).map(|k| k as f64 * 3600.0).collect();
        let truth = |t: f64| {
            let w = std::f64::consts::TAU * t / 86_400.0;
            80.0 + 30.0 * w.cos() - 10.0 * (2.0 * w).sin()
        };
        let q: Vec<f64> = time.iter().map(|t| truth(*t)).collect();
        let p = ZoneProfile::regression(&spec, &time, &q, 3600.0).unwrap();
        let values: Vec<f64> = p.coefficients.iter().map(|c| c.value).collect();
        for (v, want) in values.iter().zip([80.0, 30.0, 0.0, 0.0, -10.0]) {
            assert!((v - want).abs() < 1e-9, "{values:?}");
        }
        assert!((p.hourly[6] - truth(6.0 * 3600.0)).abs() < 1e-9);
        assert!((p.at(&spec, 7.0 * 86_400.0 + 3600.0) - truth(3600.0)).abs() < 1e-9);
    }
}
