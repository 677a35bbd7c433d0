//! Linear state spaces, continuous and discrete, with named signals.
//!
//! `StateSpace` is the currency between the crates: the RC builder makes one,
//! estimation fills its numbers, the MPC discretizes and predicts with it.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::discretize;

/// Continuous-time `dx/dt = A x + B u`, `y = C x + D u`, with the names of
/// states, inputs and outputs (`T_living`, `Q_living`, ...).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpace {
    /// State matrix `A`, 1/s.
    #[serde(with = "crate::rows")]
    pub a: DMatrix<f64>,
    /// Input matrix `B` (K/s per unit of each input: per W for heat).
    #[serde(with = "crate::rows")]
    pub b: DMatrix<f64>,
    /// Output matrix `C`.
    #[serde(with = "crate::rows")]
    pub c: DMatrix<f64>,
    /// Feedthrough `D`.
    #[serde(with = "crate::rows")]
    pub d: DMatrix<f64>,
    /// State names (`Ti_living`, ...), the rows of `A`.
    pub states: Vec<String>,
    /// Input names (`Q_living`, `Ta`, `Isol`), the columns of `B`.
    pub inputs: Vec<String>,
    /// Output names (`T_living`), the rows of `C`.
    pub outputs: Vec<String>,
}

/// Discrete-time `x[k+1] = A x[k] + B u[k]`, `y[k] = C x[k] + D u[k]` for a
/// zero-order hold over `ts` seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscreteStateSpace {
    /// `Ad = exp(A ts)`.
    #[serde(with = "crate::rows")]
    pub a: DMatrix<f64>,
    /// `Bd`, the zero-order-hold input matrix.
    #[serde(with = "crate::rows")]
    pub b: DMatrix<f64>,
    /// Output matrix `C`, as the continuous model's.
    #[serde(with = "crate::rows")]
    pub c: DMatrix<f64>,
    /// Feedthrough `D`, as the continuous model's.
    #[serde(with = "crate::rows")]
    pub d: DMatrix<f64>,
    /// The sampling time, s.
    pub ts: f64,
    /// State names, as the continuous model's.
    pub states: Vec<String>,
    /// Input names, as the continuous model's.
    pub inputs: Vec<String>,
    /// Output names, as the continuous model's.
    pub outputs: Vec<String>,
}

/// What is wrong with matrices given directly.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// A matrix of the wrong shape for the others.
    #[error("matrix {matrix} is {got_rows}x{got_cols}, expected {rows}x{cols}")]
    Mismatch {
        /// Which matrix (`A`, `B`, `C`, `D`).
        matrix: &'static str,
        /// Its rows.
        got_rows: usize,
        /// Its columns.
        got_cols: usize,
        /// The rows the other matrices ask for.
        rows: usize,
        /// The columns they ask for.
        cols: usize,
    },
    /// A list of names not as long as its matrix dimension.
    #[error("{what} has {got} names for {expected} entries")]
    Names {
        /// Which names (`states`, `inputs`, `outputs`).
        what: &'static str,
        /// How many were given.
        got: usize,
        /// How many the matrices have.
        expected: usize,
    },
}

fn check(
    matrix: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ShapeError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(ShapeError::Mismatch {
            matrix,
            got_rows: m.nrows(),
            got_cols: m.ncols(),
            rows,
            cols,
        });
    }
    Ok(())
}

fn check_names(what: &'static str, names: &[String], expected: usize) -> Result<(), ShapeError> {
    if names.len() != expected {
        return Err(ShapeError::Names {
            what,
            got: names.len(),
            expected,
        });
    }
    Ok(())
}

impl StateSpace {
    /// A state space given directly (white- or black-box), its shapes checked.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        states: Vec<String>,
        inputs: Vec<String>,
        outputs: Vec<String>,
    ) -> Result<Self, ShapeError> {
        let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
        check("A", &a, n, n)?;
        check("B", &b, n, m)?;
        check("C", &c, p, n)?;
        check("D", &d, p, m)?;
        check_names("states", &states, n)?;
        check_names("inputs", &inputs, m)?;
        check_names("outputs", &outputs, p)?;
        Ok(Self {
            a,
            b,
            c,
            d,
            states,
            inputs,
            outputs,
        })
    }

    /// The number of states.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// The number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }
    /// The number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }

    /// Zero-order-hold discretization over `ts` seconds (python-control's `c2d(sys, Ts, 'zoh')`).
    pub fn c2d(&self, ts: f64) -> DiscreteStateSpace {
        let (ad, bd) = discretize::zoh(&self.a, &self.b, ts);
        self.discrete(ad, bd, ts)
    }

    /// The same with the discrete process-noise covariance `Qd` of a continuous
    /// one `qc` (Van Loan), for a Kalman filter on the model.
    pub fn c2d_with_noise(&self, qc: &DMatrix<f64>, ts: f64) -> (DiscreteStateSpace, DMatrix<f64>) {
        let d = discretize::discretize(&self.a, &self.b, qc, ts);
        (self.discrete(d.ad, d.bd, ts), d.qd)
    }

    /// [`Self::c2d_with_noise`] with the inputs held as `holds` says: the
    /// discrete model then takes [`discretize::held_inputs`], every
    /// first-order-held input once more one sample ahead (named `<input>[k+1]`).
    pub fn c2d_held(
        &self,
        qc: &DMatrix<f64>,
        ts: f64,
        holds: &[discretize::Hold],
    ) -> (DiscreteStateSpace, DMatrix<f64>) {
        let d = discretize::discretize_held(&self.a, &self.b, qc, ts, holds);
        let mut model = self.discrete(d.ad, d.bd, ts);
        for (input, hold) in self.inputs.iter().zip(holds) {
            if *hold == discretize::Hold::Foh {
                model.inputs.push(format!("{input}[k+1]"));
            }
        }
        model.d = DMatrix::zeros(self.c.nrows(), model.b.ncols());
        (model, d.qd)
    }

    fn discrete(&self, ad: DMatrix<f64>, bd: DMatrix<f64>, ts: f64) -> DiscreteStateSpace {
        DiscreteStateSpace {
            a: ad,
            b: bd,
            c: self.c.clone(),
            d: self.d.clone(),
            ts,
            states: self.states.clone(),
            inputs: self.inputs.clone(),
            outputs: self.outputs.clone(),
        }
    }
}

impl DiscreteStateSpace {
    /// Pure simulation from `x0`: the outputs for inputs `u` (one column per sample).
    pub fn simulate(&self, x0: &[f64], u: &DMatrix<f64>) -> DMatrix<f64> {
        let mut x = nalgebra::DVector::from_column_slice(x0);
        let mut y = DMatrix::zeros(self.c.nrows(), u.ncols());
        for k in 0..u.ncols() {
            let uk = u.column(k);
            y.set_column(k, &(&self.c * &x + &self.d * uk));
            x = &self.a * &x + &self.b * uk;
        }
        y
    }
}
