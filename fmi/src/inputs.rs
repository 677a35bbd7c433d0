//! Input tables for an FMU: each input's values by time, held from row to
//! row or interpolated linearly between rows, and set into a running FMU
//! at each communication point.

use crate::{FmiError, Simulator};

/// How inputs move between the rows of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Each row's value until the next row (zero-order hold): what a
    /// controller's output does, and fsid's default.
    #[default]
    Hold,
    /// A straight line from row to row, FMPy's default for continuous
    /// inputs: what a measured boundary condition does. Two rows at one
    /// time make a step.
    Linear,
}

/// Input values by time, one column per value reference.
#[derive(Debug, Clone)]
pub struct InputTable {
    /// The value references the columns set.
    pub refs: Vec<u32>,
    time: Vec<f64>,
    columns: Vec<Vec<f64>>,
    /// Held or linear between rows.
    pub interpolation: Interpolation,
}

impl InputTable {
    /// `time` ascending (repeated times allowed: a step), one column per
    /// reference, each as long as `time`.
    pub fn new(
        refs: Vec<u32>,
        time: Vec<f64>,
        columns: Vec<Vec<f64>>,
        interpolation: Interpolation,
    ) -> Self {
        debug_assert!(columns.iter().all(|c| c.len() == time.len()));
        Self {
            refs,
            time,
            columns,
            interpolation,
        }
    }

    /// The values at `t`, after a step there; the first row's before the
    /// table starts and the last row's after it ends.
    pub fn at(&self, t: f64) -> Vec<f64> {
        // The last row at or before t.
        let i = self.time.partition_point(|&x| x <= t).saturating_sub(1);
        self.between(i, t)
    }

    /// The values just before `t`: before a step there.
    pub fn before(&self, t: f64) -> Vec<f64> {
        let i = self.time.partition_point(|&x| x < t).saturating_sub(1);
        self.between(i, t)
    }

    /// Row `i`'s values, or the line from row `i` to the next at `t`.
    fn between(&self, i: usize, t: f64) -> Vec<f64> {
        let line = self.interpolation == Interpolation::Linear
            && i + 1 < self.time.len()
            && t > self.time[i];
        self.columns
            .iter()
            .map(|c| {
                if !line {
                    return c[i];
                }
                let (t0, t1) = (self.time[i], self.time[i + 1]);
                c[i] + (c[i + 1] - c[i]) * ((t - t0) / (t1 - t0)).min(1.0)
            })
            .collect()
    }

    /// Sets the values at `t` and, for linear interpolation, the rates that
    /// take them to their values just before `next`, the next communication
    /// point (a line over the step: rows between communication points are
    /// passed over, as co-simulation samples them).
    pub fn apply(
        &self,
        fmu: &mut dyn Simulator,
        t: f64,
        next: Option<f64>,
    ) -> Result<(), FmiError> {
        let now = self.at(t);
        fmu.set_real(&self.refs, &now)?;
        match (self.interpolation, next) {
            (Interpolation::Linear, Some(next)) if next > t => {
                let rates: Vec<f64> = self
                    .before(next)
                    .iter()
                    .zip(&now)
                    .map(|(b, a)| (b - a) / (next - t))
                    .collect();
                fmu.set_real_input_derivatives(&self.refs, &rates)
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(interpolation: Interpolation) -> InputTable {
        // 0 until 10 s, a ramp to 4 at 20 s, a step to 8 there, held.
        InputTable::new(
            vec![7],
            vec![0.0, 10.0, 20.0, 20.0],
            vec![vec![0.0, 0.0, 4.0, 8.0]],
            interpolation,
        )
    }

    #[test]
    fn held_values_change_at_the_rows() {
        let t = table(Interpolation::Hold);
        assert_eq!(t.at(-5.0), [0.0]);
        assert_eq!(t.at(15.0), [0.0]);
        assert_eq!(t.before(20.0), [0.0]);
        assert_eq!(t.at(20.0), [8.0]);
        assert_eq!(t.at(99.0), [8.0]);
    }

    #[test]
    fn linear_values_follow_the_line_and_step_where_a_time_repeats() {
        let t = table(Interpolation::Linear);
        assert_eq!(t.at(15.0), [2.0]);
        assert_eq!(t.before(20.0), [4.0]);
        assert_eq!(t.at(20.0), [8.0]);
        assert_eq!(t.at(99.0), [8.0]);
    }
}
