//! The library of zone structures with 1 to 4 states, named as in Bacher &
//! Madsen (2011), "Identifying suitable models for the heat dynamics of
//! buildings". Each structure is one small file that draws its RC network;
//! [`file`] reads a user's own network from TOML.
//!
//! States: `Ti` indoor air, `Te` building envelope, `Th` heater, `Tm` interior
//! thermal mass, `Ts` the sensor (measured instead of `Ti` where there is one).
//! Parameters: capacities `Ci`, `Ce`, `Ch`, `Cm`, `Cs` (J/K), resistances
//! `Ria`, `Rie`, `Rea`, `Rih`, `Rim`, `Ris` (K/W), solar apertures `Aw` (onto
//! the indoor air) and optionally `Ae` (onto the envelope), in m2.
//! Inputs: `Ta` ambient temperature (degC), `Isol` global horizontal
//! irradiance (W/m2) and the zone's heating: a heat flow `Q` (W), a heating
//! medium temperature `Thm` (degC) behind a resistance `Rhm`, or a heating
//! signal `U` of unknown scale behind an estimated gain `Gh`.

pub mod file;
mod ti;
mod tite;
mod titeth;
mod titeths;
mod titethtsae;
mod tith;
mod titm;
mod titmte;
mod titmtets;
mod titmth;
mod tits;

use crate::rc::{Gain, RcNetwork};

/// How the zone's heating enters its model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Heating {
    /// A heat flow `Q` in W into the heater node (`Th` where there is one, else `Ti`).
    #[default]
    Power,
    /// A heating medium temperature `Thm` in degC, coupled to the heater node through `Rhm`.
    Medium,
    /// A heating signal of unknown scale `U` (a supply temperature while the
    /// boiler runs and 0 when it is off, a run time per interval) entering the
    /// heater node as a heat flow `Gh U` with an estimated gain `Gh` (W per
    /// unit of the signal), as `Rh*Thm/Ci` in Leprince et al.'s CTSM-R models.
    Gain,
}

/// The choices that change a structure's network beyond its name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    pub heating: Heating,
    /// A second solar aperture `Ae` onto the envelope node `Te`, where there is one.
    pub envelope_aperture: bool,
}

/// A zone structure: a name and the network it draws.
pub trait Structure: Send + Sync {
    /// The Bacher & Madsen name, such as `TiTeTh`.
    fn name(&self) -> &str;
    fn network(&self, options: Options) -> RcNetwork;
    /// Network parameters held at a value (K/W, J/K, ...) rather than estimated.
    fn fixed(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
    /// Process-noise intensities held at a value (K/sqrt(s)), by state.
    fn fixed_noise(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
}

/// The structures fitted by default, from one state to three: those of the
/// paper, whose nine-zone identification has a time budget (BENCHMARKS.md).
pub fn all() -> Vec<&'static dyn Structure> {
    vec![
        &ti::Ti,
        &tite::TiTe,
        &tith::TiTh,
        &titm::TiTm,
        &titeth::TiTeTh,
        &titmte::TiTmTe,
    ]
}

/// Every built-in structure: the defaults ([`all`]) and the sensor, 3- and
/// 4-state structures of the reference studies, which are fitted when named.
pub fn library() -> Vec<&'static dyn Structure> {
    let mut out = all();
    out.extend([
        &tits::TiTs as &dyn Structure,
        &titmth::TiTmTh,
        &titeths::TiTeThTs,
        &titmtets::TiTmTeTs,
        &titethtsae::TiTeThTsAe,
    ]);
    out
}

/// The structure called `name` (case-insensitive).
pub fn by_name(name: &str) -> Option<&'static dyn Structure> {
    library()
        .into_iter()
        .find(|s| s.name().eq_ignore_ascii_case(name))
}

/// The names of every structure, for help texts and errors.
pub fn names() -> Vec<&'static str> {
    library().into_iter().map(|s| s.name()).collect()
}

/// The heating of `node` as `options` say.
fn heated(net: RcNetwork, node: &str, options: Options) -> RcNetwork {
    match options.heating {
        Heating::Power => net.heat(node, "Q", Gain::Fixed(1.0)),
        Heating::Medium => net.boundary(node, "Thm", "Rhm"),
        Heating::Gain => net.heat(node, "U", Gain::Param("Gh".into())),
    }
}

/// The sensor `Ts` behind `Ris` from the air, with a capacity `Cs` of its own, measured.
fn sensed(net: RcNetwork) -> RcNetwork {
    net.node("Ts", "Cs")
        .resistor("Ti", "Ts", "Ris")
        .measure("Ts")
}

/// The solar aperture `Aw` onto the indoor air, and `Ae` onto the envelope if asked.
fn sunlit(net: RcNetwork, options: Options) -> RcNetwork {
    let net = net.heat("Ti", "Isol", Gain::Param("Aw".into()));
    if options.envelope_aperture && net.states().iter().any(|s| s == "Te") {
        net.heat("Te", "Isol", Gain::Param("Ae".into()))
    } else {
        net
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_structure_is_measured_on_its_sensor_and_takes_the_three_inputs() {
        for s in library() {
            let net = s.network(Options::default());
            let ss = net.state_space(&vec![1.0; net.parameters().len()]);
            let sensor = if s.name().contains("Ts") { "Ts" } else { "Ti" };
            assert_eq!(ss.outputs, [sensor], "{}", s.name());
            let mut inputs = ss.inputs.clone();
            inputs.sort();
            assert_eq!(inputs, ["Isol", "Q", "Ta"], "{}", s.name());
            assert_eq!(
                s.name().trim_end_matches("Ae").matches('T').count(),
                ss.n_states(),
                "{} names its states",
                s.name()
            );
        }
    }

    #[test]
    fn medium_heating_replaces_q_by_thm() {
        let net = by_name("titeth").unwrap().network(Options {
            heating: Heating::Medium,
            envelope_aperture: true,
        });
        assert!(net.inputs().contains(&"Thm".to_string()));
        assert!(!net.inputs().contains(&"Q".to_string()));
        assert!(net.parameters().contains(&"Rhm".to_string()));
        assert!(net.parameters().contains(&"Ae".to_string()));
    }
}
