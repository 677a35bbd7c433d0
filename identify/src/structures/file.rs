//! A user's own RC network, written in TOML (`fsid fit --structure-file`):
//! nodes with a capacity each, resistances between nodes or from a node to a
//! boundary temperature, inputs entering nodes with a fixed gain, an estimated
//! gain or through a solar aperture, the measured node, the node the zone's
//! heating enters and, per node, the process noise held or estimated.
//! [`parse`] checks the network and compiles it into a [`Structure`] that the
//! estimator takes as it takes the built-ins, which are written in this format
//! too (`ti.toml`, `titeth.toml`, ... beside this file), with the same exact
//! gradients (the builder's dual numbers).
//!
//! ```toml
//! name = "TiTe"
//! measured = "Ti"
//! heated = "Ti"              # optional: the zone's heating, as the data say
//! boundaries = ["Ta"]
//! [[node]]
//! name = "Ti"
//! capacity = "Ci"
//! [[node]]
//! name = "Te"
//! capacity = "Ce"
//! process_noise = 0.0        # K/sqrt(s), held; estimated when absent
//! [[resistance]]
//! name = "Rie"
//! between = ["Ti", "Te"]
//! [[resistance]]
//! name = "Rea"
//! between = ["Te", "Ta"]     # a node and a boundary
//! [[input]]
//! name = "Q"                 # W, gain 1 unless `gain` says otherwise
//! node = "Ti"
//! [[input]]
//! name = "Isol"              # W/m2 through the estimated aperture Aw
//! node = "Ti"
//! aperture = "Aw"
//! [[input]]
//! name = "Isol"
//! node = "Te"
//! aperture = "Ae"
//! optional = true            # drawn only under `--envelope-aperture`
//! ```
//!
//! `heated` names the node the zone's heating enters, in the form the data
//! give it ([`super::Heating`]): a heat flow `Q` (W, gain 1), a heating-medium
//! temperature `Thm` behind a resistance `Rhm`, or a signal `U` through an
//! estimated gain `Gh`. A network without `heated` takes exactly the inputs
//! it lists, whatever the data's heating column.
//!
//! A parameter's kind is its first letter, as in the built-ins, because its
//! bounds and starts come from the data by kind ([`crate::scales`]):
//! capacities `C...`, resistances `R...`, apertures `A...`, gains `G...`.
//! A name used twice is one parameter (two equal resistances).

use serde::Deserialize;

use super::{Heating, Options, Structure};
use crate::rc::{Gain, RcNetwork};

/// A network file that cannot be used: one line naming the node or key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct NetworkError(pub String);

fn bad<T>(message: String) -> Result<T, NetworkError> {
    Err(NetworkError(message))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: Option<String>,
    measured: Option<String>,
    heated: Option<String>,
    #[serde(default)]
    boundaries: Vec<String>,
    #[serde(default)]
    node: Vec<RawNode>,
    #[serde(default)]
    resistance: Vec<RawResistance>,
    #[serde(default)]
    input: Vec<RawInput>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNode {
    name: String,
    capacity: Option<String>,
    process_noise: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawResistance {
    name: String,
    between: Vec<String>,
    value: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInput {
    name: String,
    node: Option<String>,
    gain: Option<RawGain>,
    aperture: Option<String>,
    #[serde(default)]
    optional: bool,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawGain {
    Fixed(f64),
    Param(String),
}

/// A checked network; see the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkStructure {
    name: String,
    /// Every node, resistance and listed input but the optional ones, measured.
    network: RcNetwork,
    /// The optional inputs, `(node, input, aperture)`, drawn under `--envelope-aperture`.
    optional: Vec<(String, String, String)>,
    /// The node the zone's heating enters, where the file names one.
    heated: Option<String>,
    fixed: Vec<(String, f64)>,
    fixed_noise: Vec<(String, f64)>,
}

impl Structure for NetworkStructure {
    fn name(&self) -> &str {
        &self.name
    }
    /// The network as written, with its optional inputs if `options` ask for
    /// the envelope aperture, the internal gains into the air node `Ti` (where
    /// the network has one) and the zone's heating at the `heated` node.
    fn network(&self, options: Options) -> RcNetwork {
        let mut net = self.network.clone();
        if options.envelope_aperture {
            for (node, input, aperture) in &self.optional {
                net = net.heat(node, input, Gain::Param(aperture.clone()));
            }
        }
        if options.internal_gains && net.states().iter().any(|s| s == "Ti") {
            net = net.heat("Ti", "Qg", Gain::Fixed(1.0));
        }
        match &self.heated {
            Some(node) => heat(net, node, options.heating),
            None => net,
        }
    }
    fn fixed(&self) -> Vec<(String, f64)> {
        self.fixed.clone()
    }
    fn fixed_noise(&self) -> Vec<(String, f64)> {
        self.fixed_noise.clone()
    }
}

/// The network of a TOML text, checked.
pub fn parse(text: &str) -> Result<NetworkStructure, NetworkError> {
    let raw: Raw = toml::from_str(text)
        .map_err(|e| NetworkError(format!("{}{}", e.message(), line_of(text, e.span()))))?;
    let name = raw.name.clone().ok_or_else(|| {
        NetworkError(
            "key `name` missing: the structure's name, as the table and model.json show it".into(),
        )
    })?;
    check_nodes(&raw)?;
    let measured = check_measured(&raw)?;
    check_resistances(&raw)?;
    check_inputs(&raw)?;
    check_heated(&raw)?;
    check_connected(&raw, &measured)?;
    Ok(NetworkStructure {
        name,
        network: build(&raw, &measured),
        optional: raw
            .input
            .iter()
            .filter(|i| i.optional)
            .map(|i| {
                let node = i.node.clone().expect("checked");
                let aperture = i.aperture.clone().expect("checked");
                (node, i.name.clone(), aperture)
            })
            .collect(),
        heated: raw.heated.clone(),
        fixed: fixed_values(&raw)?,
        fixed_noise: raw
            .node
            .iter()
            .filter_map(|n| n.process_noise.map(|s| (n.name.clone(), s)))
            .collect(),
    })
}

/// ` at line L` of a TOML error.
fn line_of(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    span.map(|s| {
        let line = text[..s.start.min(text.len())].matches('\n').count() + 1;
        format!(" (line {line})")
    })
    .unwrap_or_default()
}

/// `name` must start with `letter`, the kind its bounds come from.
fn kind(what: &str, name: &str, letter: char, kind: &str) -> Result<(), NetworkError> {
    if name.starts_with(letter) {
        Ok(())
    } else {
        bad(format!(
            "{what}: parameter `{name}` must start with {letter} ({kind}): its bounds come from its kind"
        ))
    }
}

fn check_nodes(raw: &Raw) -> Result<(), NetworkError> {
    if raw.node.is_empty() {
        return bad("no [[node]]: a network needs at least one node with a capacity".into());
    }
    for (i, n) in raw.node.iter().enumerate() {
        let what = format!("node `{}`", n.name);
        if raw.node[..i].iter().any(|m| m.name == n.name) {
            return bad(format!("{what} defined twice"));
        }
        if raw.boundaries.contains(&n.name) {
            return bad(format!("{what} is also a boundary"));
        }
        let Some(c) = &n.capacity else {
            return bad(format!(
                "{what}: no capacity (capacity = \"C...\", J/K); a node without one is no state"
            ));
        };
        kind(&what, c, 'C', "a capacity, J/K")?;
        if let Some(s) = n.process_noise {
            if !(s.is_finite() && s >= 0.0) {
                return bad(format!(
                    "{what}: process_noise = {s}: expected a number at least 0 (K/sqrt(s))"
                ));
            }
        }
    }
    Ok(())
}

fn check_measured(raw: &Raw) -> Result<String, NetworkError> {
    let Some(m) = &raw.measured else {
        return bad("key `measured` missing: the node the zone's temperature measures".into());
    };
    if !raw.node.iter().any(|n| &n.name == m) {
        return bad(format!(
            "measured = \"{m}\": no such node (nodes: {})",
            node_names(raw)
        ));
    }
    Ok(m.clone())
}

fn node_names(raw: &Raw) -> String {
    raw.node
        .iter()
        .map(|n| n.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn is_node(raw: &Raw, name: &str) -> bool {
    raw.node.iter().any(|n| n.name == name)
}

fn check_resistances(raw: &Raw) -> Result<(), NetworkError> {
    for r in &raw.resistance {
        let what = format!("resistance `{}`", r.name);
        kind(&what, &r.name, 'R', "a resistance, K/W")?;
        let [a, b] = r.between.as_slice() else {
            return bad(format!(
                "{what}: between = {:?}: expected two names, a node and a node or boundary",
                r.between
            ));
        };
        for end in [a, b] {
            if !is_node(raw, end) && !raw.boundaries.contains(end) {
                return bad(format!(
                    "{what}: `{end}` is no node and no boundary (nodes: {}; boundaries: {})",
                    node_names(raw),
                    raw.boundaries.join(", ")
                ));
            }
        }
        if !is_node(raw, a) && !is_node(raw, b) {
            return bad(format!(
                "{what}: joins two boundaries ({a}, {b}); one end must be a node"
            ));
        }
        if a == b {
            return bad(format!(
                "{what}: joins node `{a}` to itself, a cycle of zero length that carries no heat"
            ));
        }
        if let Some(v) = r.value {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!(
                    "{what} between {a} and {b}: value = {v}: expected a resistance above 0 K/W (a zero resistance shorts its nodes, a cycle of them has no solution: make them one node)"
                ));
            }
        }
    }
    for b in &raw.boundaries {
        if !raw.resistance.iter().any(|r| r.between.contains(b)) {
            return bad(format!(
                "boundary `{b}` is connected to no node by a resistance"
            ));
        }
    }
    if !raw
        .resistance
        .iter()
        .any(|r| r.between.iter().any(|e| raw.boundaries.contains(e)))
    {
        return bad("no resistance to a boundary (such as Ta in boundaries = [\"Ta\"]): the zone could lose no heat".into());
    }
    Ok(())
}

fn check_inputs(raw: &Raw) -> Result<(), NetworkError> {
    for (i, input) in raw.input.iter().enumerate() {
        let what = format!("input `{}`", input.name);
        let Some(node) = &input.node else {
            return bad(format!("{what} enters no node (node = \"...\")"));
        };
        if !is_node(raw, node) {
            return bad(format!(
                "{what}: node `{node}` is no node (nodes: {})",
                node_names(raw)
            ));
        }
        if raw.boundaries.contains(&input.name) {
            return bad(format!(
                "{what} is also a boundary: a column is a temperature behind a resistance or a heat flow, not both"
            ));
        }
        if raw.input[..i]
            .iter()
            .any(|o| o.name == input.name && o.node.as_ref() == Some(node))
        {
            return bad(format!("{what} enters node `{node}` twice"));
        }
        match (&input.gain, &input.aperture) {
            (Some(_), Some(_)) => {
                return bad(format!(
                    "{what}: both gain and aperture; an aperture is the gain of irradiance"
                ))
            }
            (Some(RawGain::Param(g)), None) => kind(&what, g, 'G', "a gain")?,
            (Some(RawGain::Fixed(g)), None) if !g.is_finite() => {
                return bad(format!("{what}: gain = {g}: expected a finite number"))
            }
            (None, Some(a)) => kind(&what, a, 'A', "a solar aperture, m2")?,
            _ => {}
        }
        if input.optional && input.aperture.is_none() {
            return bad(format!(
                "{what}: optional = true is for a solar aperture (aperture = \"A...\"), drawn under --envelope-aperture"
            ));
        }
    }
    Ok(())
}

/// The inputs `heated` draws, by the zone's heating: a flow, a medium temperature, a signal.
const HEATING_INPUTS: [&str; 3] = ["Q", "Thm", "U"];

/// `heated` must name a node, and the file must not draw the heating inputs itself too.
fn check_heated(raw: &Raw) -> Result<(), NetworkError> {
    let Some(h) = &raw.heated else {
        return Ok(());
    };
    if !is_node(raw, h) {
        return bad(format!(
            "heated = \"{h}\": no such node (nodes: {})",
            node_names(raw)
        ));
    }
    let listed = raw
        .input
        .iter()
        .map(|i| &i.name)
        .chain(&raw.boundaries)
        .find(|n| HEATING_INPUTS.contains(&n.as_str()));
    match listed {
        Some(n) => bad(format!(
            "input `{n}`: heated = \"{h}\" draws the heating (Q, Thm or U, as the data give it); list it as an input without `heated`, or drop it"
        )),
        None => Ok(()),
    }
}

/// The zone's heating into `node`, as [`Heating`] says.
fn heat(net: RcNetwork, node: &str, heating: Heating) -> RcNetwork {
    match heating {
        Heating::Power => net.heat(node, "Q", Gain::Fixed(1.0)),
        Heating::Medium => net.boundary(node, "Thm", "Rhm"),
        Heating::Gain => net.heat(node, "U", Gain::Param("Gh".into())),
    }
}

/// Every node reached from the measured one through resistances: a node that
/// is not would be a state the measurements never see.
fn check_connected(raw: &Raw, measured: &str) -> Result<(), NetworkError> {
    let mut reached = vec![measured.to_string()];
    let mut grew = true;
    while grew {
        grew = false;
        for r in &raw.resistance {
            let (a, b) = (&r.between[0], &r.between[1]);
            for (x, y) in [(a, b), (b, a)] {
                if reached.contains(x) && is_node(raw, y) && !reached.contains(y) {
                    reached.push(y.clone());
                    grew = true;
                }
            }
        }
    }
    match raw.node.iter().find(|n| !reached.contains(&n.name)) {
        Some(n) => bad(format!(
            "node `{}` is not connected to the measured node `{measured}` by resistances",
            n.name
        )),
        None => Ok(()),
    }
}

/// Resistances held at a value; a name used twice must say one value.
fn fixed_values(raw: &Raw) -> Result<Vec<(String, f64)>, NetworkError> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for r in &raw.resistance {
        let same: Vec<Option<f64>> = raw
            .resistance
            .iter()
            .filter(|o| o.name == r.name)
            .map(|o| o.value)
            .collect();
        if same.iter().any(|v| *v != same[0]) {
            return bad(format!(
                "resistance `{}`: used twice with different values (one name is one parameter)",
                r.name
            ));
        }
        if let Some(v) = r.value {
            if !out.iter().any(|(n, _)| n == &r.name) {
                out.push((r.name.clone(), v));
            }
        }
    }
    Ok(out)
}

/// The checked network drawn with the builder.
fn build(raw: &Raw, measured: &str) -> RcNetwork {
    let mut net = RcNetwork::new();
    for n in &raw.node {
        net = net.node(&n.name, n.capacity.as_deref().expect("checked"));
    }
    for r in &raw.resistance {
        let (a, b) = (&r.between[0], &r.between[1]);
        net = match (is_node(raw, a), is_node(raw, b)) {
            (true, true) => net.resistor(a, b, &r.name),
            (true, false) => net.boundary(a, b, &r.name),
            _ => net.boundary(b, a, &r.name),
        };
    }
    for i in raw.input.iter().filter(|i| !i.optional) {
        let gain = match (&i.gain, &i.aperture) {
            (Some(RawGain::Fixed(g)), _) => Gain::Fixed(*g),
            (Some(RawGain::Param(g)), _) => Gain::Param(g.clone()),
            (None, Some(a)) => Gain::Param(a.clone()),
            (None, None) => Gain::Fixed(1.0),
        };
        net = net.heat(i.node.as_deref().expect("checked"), &i.name, gain);
    }
    net.measure(measured)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TITE: &str = r#"
name = "MyTiTe"
measured = "Ti"
boundaries = ["Ta"]
[[node]]
name = "Ti"
capacity = "Ci"
[[node]]
name = "Te"
capacity = "Ce"
process_noise = 0.0
[[resistance]]
name = "Rie"
between = ["Ti", "Te"]
[[resistance]]
name = "Rea"
between = ["Ta", "Te"]
value = 0.01
[[input]]
name = "Q"
node = "Ti"
[[input]]
name = "Isol"
node = "Ti"
aperture = "Aw"
"#;

    #[test]
    fn the_example_draws_the_built_in_tite() {
        let s = parse(TITE).unwrap();
        let built_in = super::super::by_name("TiTe").unwrap();
        let p = [2e6, 1e7, 5e-3, 2e-2, 3.0];
        let mine = s.network(Options::default());
        assert_eq!(mine.parameters(), ["Ci", "Ce", "Rie", "Rea", "Aw"]);
        let theirs = built_in.network(Options::default());
        assert_eq!(theirs.parameters(), mine.parameters());
        let (a, b) = (mine.state_space(&p), theirs.state_space(&p));
        assert_eq!(a.a, b.a);
        // The inputs in another order: compare column by column.
        for (k, input) in a.inputs.iter().enumerate() {
            let j = b.inputs.iter().position(|x| x == input).unwrap();
            assert_eq!(a.b.column(k), b.b.column(j), "{input}");
        }
        assert_eq!(s.fixed(), [("Rea".to_string(), 0.01)]);
        assert_eq!(s.fixed_noise(), [("Te".to_string(), 0.0)]);
    }

    fn error(text: &str) -> String {
        parse(text).unwrap_err().0
    }

    #[test]
    fn a_bad_network_is_one_line_naming_its_node_or_key() {
        let cases = [
            (
                TITE.replace("capacity = \"Ce\"", ""),
                "node `Te`: no capacity",
            ),
            (
                TITE.replace("measured = \"Ti\"", ""),
                "key `measured` missing",
            ),
            (
                TITE.replace("measured = \"Ti\"", "measured = \"Tx\""),
                "measured = \"Tx\": no such node",
            ),
            (
                TITE.replace("between = [\"Ti\", \"Te\"]", "between = [\"Ti\", \"Ti\"]"),
                "resistance `Rie`: joins node `Ti` to itself",
            ),
            (
                TITE.replace("value = 0.01", "value = 0.0"),
                "resistance `Rea` between Ta and Te: value = 0",
            ),
            (
                TITE.replace("name = \"Q\"\nnode = \"Ti\"", "name = \"Q\""),
                "input `Q` enters no node",
            ),
            (
                TITE.replace("name = \"Q\"\nnode = \"Ti\"", "name = \"Q\"\nnode = \"Th\""),
                "input `Q`: node `Th` is no node",
            ),
            (
                TITE.replace("capacity = \"Ce\"", "capacity = \"Xe\""),
                "node `Te`: parameter `Xe` must start with C",
            ),
            (
                TITE.replace("capacity = \"Ce\"", "capacity = \"Ce\"\nsize = 3"),
                "unknown field `size`",
            ),
            (
                TITE.replace("measured = \"Ti\"", "measured = \"Ti\"\nheated = \"Th\""),
                "heated = \"Th\": no such node",
            ),
            (
                TITE.replace("measured = \"Ti\"", "measured = \"Ti\"\nheated = \"Ti\""),
                "input `Q`: heated = \"Ti\" draws the heating",
            ),
            (
                TITE.replace(
                    "name = \"Q\"\nnode = \"Ti\"",
                    "name = \"Q\"\nnode = \"Ti\"\noptional = true",
                ),
                "input `Q`: optional = true is for a solar aperture",
            ),
        ];
        for (text, expected) in cases {
            let e = error(&text);
            assert!(e.contains(expected), "`{e}` should say `{expected}`");
            assert!(!e.contains('\n'), "`{e}`: one line");
        }
    }

    /// A network with `heated` takes the zone's heating as the data give it,
    /// and its optional aperture under `--envelope-aperture`, as the built-ins do.
    #[test]
    fn heated_and_optional_follow_the_options() {
        let text = TITE
            .replace("measured = \"Ti\"", "measured = \"Ti\"\nheated = \"Ti\"")
            .replace(
                "name = \"Q\"\nnode = \"Ti\"",
                "name = \"Isol\"\nnode = \"Te\"\naperture = \"Ae\"\noptional = true",
            );
        let s = parse(&text).unwrap();
        let plain = s.network(Options::default());
        assert_eq!(plain.inputs(), ["Ta", "Isol", "Q"]);
        assert_eq!(plain.parameters(), ["Ci", "Ce", "Rie", "Rea", "Aw"]);
        let medium = s.network(Options {
            heating: Heating::Medium,
            envelope_aperture: true,
            internal_gains: false,
        });
        assert_eq!(medium.inputs(), ["Ta", "Isol", "Thm"]);
        assert_eq!(
            medium.parameters(),
            ["Ci", "Ce", "Rie", "Rea", "Aw", "Ae", "Rhm"]
        );
        let gain = s.network(Options {
            heating: Heating::Gain,
            envelope_aperture: false,
            internal_gains: false,
        });
        assert_eq!(gain.parameters(), ["Ci", "Ce", "Rie", "Rea", "Aw", "Gh"]);
    }

    #[test]
    fn a_node_off_the_measured_one_is_refused() {
        let text = TITE.replace("between = [\"Ti\", \"Te\"]", "between = [\"Te\", \"Ta\"]");
        assert_eq!(
            error(&text),
            "node `Te` is not connected to the measured node `Ti` by resistances"
        );
    }
}
