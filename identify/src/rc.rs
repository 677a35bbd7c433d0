//! The RC network builder (paper eq. 1-2): thermal nodes with capacities,
//! resistances between nodes or to boundary temperatures, heat flows into
//! nodes, measured nodes. It yields the continuous [`StateSpace`] and, for the
//! estimator, the exact derivatives of `A` and `B` with respect to every
//! parameter.
//!
//! A network refers to its parameters by name (`Ci`, `Rea`, `Aw`); their values
//! come in later, in the order of [`RcNetwork::parameters`]. Node `i` obeys
//! `C_i dT_i/dt = sum_j (T_j - T_i) / R_ij + sum_b (T_b - T_i) / R_ib + sum_k g_k Q_k`.

use std::ops::{Add, Div, Mul, Neg, Sub};

use nalgebra::DMatrix;

use crate::statespace::StateSpace;

/// How strongly an input heat flow enters a node.
#[derive(Debug, Clone, PartialEq)]
pub enum Gain {
    /// A fixed factor: 1 for a heater's own power, a share for a split.
    Fixed(f64),
    /// An estimated factor, such as a solar aperture `Aw` in m2.
    Param(String),
}

#[derive(Debug, Clone, PartialEq)]
enum End {
    Node(usize),
    Boundary(usize),
}

#[derive(Debug, Clone, PartialEq)]
struct Resistor {
    from: usize,
    to: End,
    param: usize,
}

#[derive(Debug, Clone, PartialEq)]
struct HeatFlow {
    node: usize,
    input: usize,
    gain: GainRef,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum GainRef {
    Fixed(f64),
    Param(usize),
}

/// A thermal RC network; see the module documentation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RcNetwork {
    nodes: Vec<String>,
    capacities: Vec<usize>,
    resistors: Vec<Resistor>,
    flows: Vec<HeatFlow>,
    inputs: Vec<String>,
    parameters: Vec<String>,
    measured: Vec<usize>,
}

impl RcNetwork {
    /// An empty network, to be built node by node.
    pub fn new() -> Self {
        Self::default()
    }

    /// A state node `name` with heat capacity parameter `capacity` (J/K).
    pub fn node(mut self, name: &str, capacity: &str) -> Self {
        assert!(self.node_index(name).is_none(), "node {name} defined twice");
        self.nodes.push(name.to_string());
        let p = self.param_index(capacity);
        self.capacities.push(p);
        self
    }

    /// A resistance `r` (K/W) between two nodes.
    pub fn resistor(mut self, a: &str, b: &str, r: &str) -> Self {
        let from = self.expect_node(a);
        let to = End::Node(self.expect_node(b));
        let param = self.param_index(r);
        self.resistors.push(Resistor { from, to, param });
        self
    }

    /// A resistance `r` (K/W) from a node to a boundary temperature input (degC).
    pub fn boundary(mut self, node: &str, input: &str, r: &str) -> Self {
        let from = self.expect_node(node);
        let to = End::Boundary(self.input_index(input));
        let param = self.param_index(r);
        self.resistors.push(Resistor { from, to, param });
        self
    }

    /// A heat-flow input (W, or W/m2 with an aperture gain) into a node.
    pub fn heat(mut self, node: &str, input: &str, gain: Gain) -> Self {
        let node = self.expect_node(node);
        let input = self.input_index(input);
        let gain = match gain {
            Gain::Fixed(g) => GainRef::Fixed(g),
            Gain::Param(p) => GainRef::Param(self.param_index(&p)),
        };
        self.flows.push(HeatFlow { node, input, gain });
        self
    }

    /// Declare a node as measured: it becomes an output.
    pub fn measure(mut self, node: &str) -> Self {
        let i = self.expect_node(node);
        self.measured.push(i);
        self
    }

    /// The network's parameter names (resistances, capacities, apertures,
    /// gains), in the order `state_space` takes their values.
    pub fn parameters(&self) -> &[String] {
        &self.parameters
    }
    /// The state nodes' names (`Ti`, `Te`, ...), the states' order.
    pub fn states(&self) -> &[String] {
        &self.nodes
    }
    /// The boundary inputs' names (`Ta`, `Isol`, `Q`, ...), the inputs' order.
    pub fn inputs(&self) -> &[String] {
        &self.inputs
    }
    /// The capacity parameter of node `i`.
    pub fn capacity(&self, i: usize) -> &str {
        &self.parameters[self.capacities[i]]
    }

    /// Whether some heat flow enters with a fixed gain (a heater's power in W),
    /// which fixes the scale of the capacities and resistances.
    pub fn has_known_heat_flow(&self) -> bool {
        self.flows
            .iter()
            .any(|f| matches!(f.gain, GainRef::Fixed(g) if g != 0.0))
    }

    /// The indices of the measured states, in output order.
    pub fn measured(&self) -> &[usize] {
        &self.measured
    }

    /// The continuous state space for parameter values in the order of [`Self::parameters`].
    pub fn state_space(&self, values: &[f64]) -> StateSpace {
        let (a, b) = self.build(values);
        let n = self.nodes.len();
        let mut c = DMatrix::zeros(self.measured.len(), n);
        for (row, &i) in self.measured.iter().enumerate() {
            c[(row, i)] = 1.0;
        }
        StateSpace {
            a,
            b,
            d: DMatrix::zeros(self.measured.len(), self.inputs.len()),
            c,
            states: self.nodes.clone(),
            inputs: self.inputs.clone(),
            outputs: self
                .measured
                .iter()
                .map(|&i| self.nodes[i].clone())
                .collect(),
        }
    }

    /// `(dA/dp, dB/dp)` for every parameter `p`, exact (forward-mode dual numbers
    /// through the same code that builds `A` and `B`).
    pub fn jacobian(&self, values: &[f64]) -> Vec<(DMatrix<f64>, DMatrix<f64>)> {
        (0..values.len())
            .map(|j| {
                let duals: Vec<Dual> = values
                    .iter()
                    .enumerate()
                    .map(|(i, &v)| Dual {
                        v,
                        d: if i == j { 1.0 } else { 0.0 },
                    })
                    .collect();
                let (a, b) = self.build(&duals);
                (a.map(|x| x.d), b.map(|x| x.d))
            })
            .collect()
    }

    fn build<T: Real>(&self, p: &[T]) -> (DMatrix<T>, DMatrix<T>) {
        assert_eq!(p.len(), self.parameters.len(), "parameter count");
        let (n, m) = (self.nodes.len(), self.inputs.len());
        let zero = T::from(0.0);
        let mut a = DMatrix::from_element(n, n, zero);
        let mut b = DMatrix::from_element(n, m, zero);
        for r in &self.resistors {
            let g = T::from(1.0) / p[r.param];
            let i = r.from;
            a[(i, i)] = a[(i, i)] - g / p[self.capacities[i]];
            match r.to {
                End::Node(j) => {
                    a[(i, j)] = a[(i, j)] + g / p[self.capacities[i]];
                    a[(j, j)] = a[(j, j)] - g / p[self.capacities[j]];
                    a[(j, i)] = a[(j, i)] + g / p[self.capacities[j]];
                }
                End::Boundary(k) => b[(i, k)] = b[(i, k)] + g / p[self.capacities[i]],
            }
        }
        for f in &self.flows {
            let g = match f.gain {
                GainRef::Fixed(g) => T::from(g),
                GainRef::Param(q) => p[q],
            };
            b[(f.node, f.input)] = b[(f.node, f.input)] + g / p[self.capacities[f.node]];
        }
        (a, b)
    }

    fn node_index(&self, name: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n == name)
    }
    fn expect_node(&self, name: &str) -> usize {
        self.node_index(name)
            .unwrap_or_else(|| panic!("node {name} used before it was defined"))
    }
    fn param_index(&mut self, name: &str) -> usize {
        index_or_push(&mut self.parameters, name)
    }
    fn input_index(&mut self, name: &str) -> usize {
        index_or_push(&mut self.inputs, name)
    }
}

fn index_or_push(list: &mut Vec<String>, name: &str) -> usize {
    list.iter().position(|x| x == name).unwrap_or_else(|| {
        list.push(name.to_string());
        list.len() - 1
    })
}

/// The arithmetic the builder needs: plain numbers for values, duals for derivatives.
trait Real:
    Copy
    + PartialEq
    + std::fmt::Debug
    + 'static
    + From<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
}
impl Real for f64 {}

/// A forward-mode dual number `v + d eps`, `eps^2 = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dual {
    v: f64,
    d: f64,
}
impl Real for Dual {}
impl From<f64> for Dual {
    fn from(v: f64) -> Self {
        Dual { v, d: 0.0 }
    }
}
impl Add for Dual {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}
impl Sub for Dual {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}
impl Mul for Dual {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}
impl Div for Dual {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        Dual {
            v: self.v / o.v,
            d: (self.d * o.v - self.v * o.d) / (o.v * o.v),
        }
    }
}
impl Neg for Dual {
    type Output = Self;
    fn neg(self) -> Self {
        Dual {
            v: -self.v,
            d: -self.d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn two_state() -> RcNetwork {
        RcNetwork::new()
            .node("Ti", "Ci")
            .node("Te", "Ce")
            .resistor("Ti", "Te", "Rie")
            .boundary("Te", "Ta", "Rea")
            .heat("Ti", "Q", Gain::Fixed(1.0))
            .heat("Ti", "Isol", Gain::Param("Aw".into()))
            .measure("Ti")
    }

    /// The 2R2C model written out by hand (Bacher & Madsen's TiTe).
    #[test]
    fn builds_the_hand_written_tite_matrices() {
        let net = two_state();
        assert_eq!(net.parameters(), ["Ci", "Ce", "Rie", "Rea", "Aw"]);
        assert_eq!(net.inputs(), ["Ta", "Q", "Isol"]);
        let (ci, ce, rie, rea, aw) = (2e6, 1e7, 5e-3, 2e-2, 3.0);
        let ss = net.state_space(&[ci, ce, rie, rea, aw]);
        let a = DMatrix::from_row_slice(
            2,
            2,
            &[
                -1.0 / (rie * ci),
                1.0 / (rie * ci),
                1.0 / (rie * ce),
                -1.0 / (rie * ce) - 1.0 / (rea * ce),
            ],
        );
        let b =
            DMatrix::from_row_slice(2, 3, &[0.0, 1.0 / ci, aw / ci, 1.0 / (rea * ce), 0.0, 0.0]);
        assert_relative_eq!(ss.a, a, max_relative = 1e-15);
        assert_relative_eq!(ss.b, b, max_relative = 1e-15);
        assert_eq!(ss.c, DMatrix::from_row_slice(1, 2, &[1.0, 0.0]));
        assert_eq!(ss.outputs, ["Ti"]);
    }

    #[test]
    fn jacobian_matches_a_central_difference() {
        let net = two_state();
        let p = [2e6, 1e7, 5e-3, 2e-2, 3.0];
        for (j, (da, db)) in net.jacobian(&p).iter().enumerate() {
            let h = p[j] * 1e-5;
            let (mut hi, mut lo) = (p, p);
            hi[j] += h;
            lo[j] -= h;
            let (sh, sl) = (net.state_space(&hi), net.state_space(&lo));
            let fa = (sh.a - sl.a) / (2.0 * h);
            let fb = (sh.b - sl.b) / (2.0 * h);
            assert_relative_eq!(*da, fa, max_relative = 1e-7, epsilon = 1e-30);
            assert_relative_eq!(*db, fb, max_relative = 1e-7, epsilon = 1e-30);
        }
    }
}
