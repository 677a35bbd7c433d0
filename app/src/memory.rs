//! What a deploy-mpc run would take in memory (its LP as the solver holds
//! it, its record), and the refusal of one that would not fit, before
//! anything is allocated: the CLI's `deploy-mpc` and its probability sweep
//! (how many runs go side by side) cost runs the same way.

use mpc::optimizer::Formulation;
use mpc::settings::MpcSettings;

/// The most memory a deploy-mpc run may plan to take, bytes (docs/guide/errors-and-outputs.md).
pub const MEMORY_LIMIT: f64 = 4.0 * (1u64 << 30) as f64;

/// A run's size: the controller's states, the model's inputs and outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSize {
    /// The controller's states (the model's, and a disturbance per output where asked).
    pub states: usize,
    pub inputs: usize,
    pub outputs: usize,
}

impl RunSize {
    /// The size of an MPC of `mpc` on the model `ss`.
    pub fn of(ss: &identify::statespace::StateSpace, mpc: &MpcSettings) -> Self {
        let states = match mpc.disturbance {
            mpc::disturbance::Disturbance::None => ss.n_states(),
            mpc::disturbance::Disturbance::Integrating => ss.n_states() + ss.n_outputs(),
        };
        Self {
            states,
            inputs: ss.n_inputs(),
            outputs: ss.n_outputs(),
        }
    }
}

/// Bytes of a run, by what holds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Memory {
    /// The LP as the solver holds it.
    pub lp: f64,
    /// The record, one row of numbers per step.
    pub record: f64,
}

/// A run too large for [`MEMORY_LIMIT`], by the setting that makes it so.
#[derive(Debug, Clone, PartialEq)]
pub enum TooLarge {
    /// The LP: `horizon` (or `checkpoints`) too long.
    Lp { horizon: usize, gib: f64 },
    /// The record: `days` at `step` too many steps.
    Record { days: f64, step: f64, gib: f64 },
}

impl TooLarge {
    /// The one line a user reads, each field as `name` spells it (a flag, a keyword).
    pub fn line(&self, name: impl Fn(&str) -> String) -> String {
        let limit = gib(MEMORY_LIMIT);
        match self {
            TooLarge::Lp { horizon, gib } => format!(
                "{} {horizon}: the LP would need about {gib:.1} GiB, more than the {limit:.0} GiB limit; shorten the horizon (or {})",
                name("horizon"),
                name("checkpoints")
            ),
            TooLarge::Record { days, step, gib } => format!(
                "{} {days} at {} {step} s: the record would need about {gib:.1} GiB, more than the {limit:.0} GiB limit; run fewer days or a longer step",
                name("days"),
                name("step")
            ),
        }
    }
}

impl std::fmt::Display for TooLarge {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.line(str::to_string))
    }
}

impl std::error::Error for TooLarge {}

fn gib(bytes: f64) -> f64 {
    bytes / (1u64 << 30) as f64
}

/// The bytes of the LP and of the record of `days` of a run under `mpc`.
/// The LP is costed as the solver holds it (about six copies of its
/// nonzeros: matrix, KKT system and factor), the record as one row of
/// numbers per step.
pub fn memory(mpc: &MpcSettings, days: f64, size: RunSize) -> Memory {
    let RunSize {
        states: n,
        inputs: m,
        outputs: p,
    } = size;
    let rows = (mpc.horizon * mpc.checkpoints) as f64;
    let nonzeros = match mpc.formulation {
        // Every input's effect on every checkpoint of the horizon before it.
        Formulation::Condensed => rows * mpc.horizon as f64 * m as f64,
        Formulation::Sparse => rows * (n * n + n * m + p * n + m) as f64,
        // The dense tableau of the largest block, at worst the whole model:
        // a row per output and checkpoint (two with several), a column per
        // heat, slack and row, 8 bytes each (1/12 of the 96 bytes above).
        Formulation::Simplex => {
            let rows = 2.0 * rows * p as f64;
            let columns = rows + (mpc.horizon * (m + 2 * p)) as f64;
            rows * columns / 12.0
        }
        // Per stage P, K~, L and the slacks' coupling, 8 bytes each.
        Formulation::Riccati => (mpc.horizon * (n * n + n * m + m * m + p * (n + m))) as f64 / 12.0,
    };
    let steps = days * 86_400.0 / mpc.step;
    Memory {
        lp: 6.0 * 16.0 * nonzeros,
        record: 8.0 * steps * (3 * n + 2 * m + 8) as f64,
    }
}

/// Refuse a run whose LP or record would not fit in [`MEMORY_LIMIT`].
pub fn check_memory(mpc: &MpcSettings, days: f64, size: RunSize) -> Result<(), TooLarge> {
    let need = memory(mpc, days, size);
    if need.lp > MEMORY_LIMIT {
        return Err(TooLarge::Lp {
            horizon: mpc.horizon,
            gib: gib(need.lp),
        });
    }
    if need.record > MEMORY_LIMIT {
        return Err(TooLarge::Record {
            days,
            step: mpc.step,
            gib: gib(need.record),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(formulation: Formulation) -> MpcSettings {
        MpcSettings {
            horizon: 48,
            checkpoints: 2,
            step: 900.0,
            formulation,
            ..MpcSettings::default()
        }
    }

    /// The costs worked by hand for a 3-state, 1-input, 1-output model, 2 days at 900 s.
    #[test]
    fn the_costs_are_the_documented_counts() {
        let size = RunSize {
            states: 3,
            inputs: 1,
            outputs: 1,
        };
        // 48 x 2 checkpoint rows, 48 heat columns each: 4608 nonzeros, 96 bytes each.
        let m = memory(&settings(Formulation::Condensed), 2.0, size);
        assert_eq!(m.lp, 442_368.0);
        // 192 steps of 3 x 3 + 2 x 1 + 8 = 19 numbers.
        assert_eq!(m.record, 29_184.0);
        // 96 rows of 9 + 3 + 3 + 1 = 16 nonzeros.
        assert_eq!(
            memory(&settings(Formulation::Sparse), 2.0, size).lp,
            147_456.0
        );
        // 48 stages of 9 + 3 + 1 + 4 = 17 numbers, 8 bytes each.
        assert_eq!(
            memory(&settings(Formulation::Riccati), 2.0, size).lp,
            6_528.0
        );
    }

    #[test]
    fn a_run_too_large_names_the_setting_that_makes_it() {
        let size = RunSize {
            states: 3,
            inputs: 1,
            outputs: 1,
        };
        let long = MpcSettings {
            horizon: 100_000,
            ..settings(Formulation::Condensed)
        };
        let e = check_memory(&long, 1.0, size).unwrap_err();
        assert!(matches!(
            e,
            TooLarge::Lp {
                horizon: 100_000,
                ..
            }
        ));
        let line = e.line(|f| format!("--{f}"));
        assert!(
            line.starts_with("--horizon 100000: the LP would need about "),
            "{line}"
        );
        assert!(line.ends_with("(or --checkpoints)"), "{line}");
        let e = check_memory(&settings(Formulation::Condensed), 1e6, size).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("days 1000000 at step 900 s: the record"),
            "{e}"
        );
        assert!(check_memory(&settings(Formulation::Condensed), 2.0, size).is_ok());
    }
}
