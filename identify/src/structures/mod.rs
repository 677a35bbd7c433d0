//! The library of zone structures with 1 to 4 states, named as in Bacher &
//! Madsen (2011), "Identifying suitable models for the heat dynamics of
//! buildings". Each structure is one small TOML file of this folder (`ti.toml`,
//! `titeth.toml`, ...) in the network format of [`file`], embedded in the
//! library and parsed at first use; `fsid fit --structure-file` reads a
//! user's own network in the same format. The nesting relations follow from
//! the networks' states and parameters ([`crate::nesting::nests`]), the bounds
//! and starts from the parameters' names ([`crate::scales`]).
//!
//! States: `Ti` indoor air, `Te` building envelope, `Th` heater, `Tm` interior
//! thermal mass, `Ts` the sensor (measured instead of `Ti` where there is one).
//! Parameters: capacities `Ci`, `Ce`, `Ch`, `Cm`, `Cs` (J/K), resistances
//! `Ria`, `Rie`, `Rea`, `Rih`, `Rim`, `Ris` (K/W), solar apertures `Aw` (onto
//! the indoor air) and optionally `Ae` (onto the envelope), in m2.
//! Inputs: `Ta` ambient temperature (degC), `Isol` global horizontal
//! irradiance (W/m2) and the zone's heating: a heat flow `Q` (W), a heating
//! medium temperature `Thm` (degC) behind a resistance `Rhm`, or a heating
//! signal `U` of unknown scale behind an estimated gain `Gh`; optionally
//! the known internal gains `Qg` (W) into the air node `Ti`.

pub mod file;

use std::sync::OnceLock;

use file::NetworkStructure;

use crate::rc::RcNetwork;

/// How the zone's heating enters its model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Heating {
    /// A heat flow `Q` in W into the network's `heated` node (`Th` where there is one, else `Ti`).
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
    /// What the zone's heating column is: a heat flow, a medium temperature
    /// behind `Rhm`, or a signal of unknown gain.
    pub heating: Heating,
    /// A second solar aperture `Ae` onto the envelope node `Te`, where there is one.
    pub envelope_aperture: bool,
    /// A known heat input `Qg` (W: internal gains from people, appliances,
    /// lighting) into the air node `Ti`, beside the heating: the data's
    /// `Qg_<zone>` column, where it has one.
    pub internal_gains: bool,
}

/// A zone structure: a name and the network it draws.
pub trait Structure: Send + Sync {
    /// The Bacher & Madsen name, such as `TiTeTh`.
    fn name(&self) -> &str;
    /// Its RC network under `options`.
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

/// The built-in networks, each a TOML file of this folder in the format of
/// [`file`], and whether it is fitted by default: the defaults are those of the
/// paper, whose nine-zone identification has a time budget (BENCHMARKS.md).
const BUILT_IN: [(&str, bool); 11] = [
    (include_str!("ti.toml"), true),
    (include_str!("tite.toml"), true),
    (include_str!("tith.toml"), true),
    (include_str!("titm.toml"), true),
    (include_str!("titeth.toml"), true),
    (include_str!("titmte.toml"), true),
    (include_str!("tits.toml"), false),
    (include_str!("titmth.toml"), false),
    (include_str!("titeths.toml"), false),
    (include_str!("titmtets.toml"), false),
    (include_str!("titethtsae.toml"), false),
];

/// The built-ins parsed once, at first use, with whether each is a default.
fn built_in() -> &'static [(NetworkStructure, bool)] {
    static PARSED: OnceLock<Vec<(NetworkStructure, bool)>> = OnceLock::new();
    PARSED.get_or_init(|| {
        BUILT_IN
            .iter()
            .map(|(text, default)| {
                let net = file::parse(text)
                    .unwrap_or_else(|e| panic!("a built-in network does not parse: {e}"));
                (net, *default)
            })
            .collect()
    })
}

/// The structures fitted by default, from one state to three: those of the paper.
pub fn all() -> Vec<&'static dyn Structure> {
    built_in()
        .iter()
        .filter(|(_, default)| *default)
        .map(|(s, _)| s as &dyn Structure)
        .collect()
}

/// Every built-in structure: the defaults ([`all`]) and the sensor, 3- and
/// 4-state structures of the reference studies, which are fitted when named.
pub fn library() -> Vec<&'static dyn Structure> {
    built_in()
        .iter()
        .map(|(s, _)| s as &dyn Structure)
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rc::Gain;
    use crate::scales::Scales;
    use crate::{simulate, ZoneData, ZoneModel};
    use nalgebra::DMatrix;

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
            internal_gains: false,
        });
        assert!(net.inputs().contains(&"Thm".to_string()));
        assert!(!net.inputs().contains(&"Q".to_string()));
        assert!(net.parameters().contains(&"Rhm".to_string()));
        assert!(net.parameters().contains(&"Ae".to_string()));
    }

    /// The internal gains enter the air node of every structure at a gain of
    /// one, beside the heating (which goes to `Th` where there is one).
    #[test]
    fn internal_gains_enter_the_air_node() {
        let o = Options {
            internal_gains: true,
            ..Options::default()
        };
        for s in library() {
            let net = s.network(o);
            let plain = s.network(Options::default());
            assert_eq!(net.inputs().len(), plain.inputs().len() + 1, "{}", s.name());
            assert!(net.inputs().contains(&"Qg".to_string()), "{}", s.name());
            assert_eq!(net.parameters(), plain.parameters(), "{}", s.name());
        }
    }

    #[test]
    fn the_defaults_are_the_six_of_the_paper() {
        let names: Vec<&str> = all().iter().map(|s| s.name()).collect();
        assert_eq!(names, ["Ti", "TiTe", "TiTh", "TiTm", "TiTeTh", "TiTmTe"]);
        assert_eq!(library().len(), 11);
    }

    /// The built-ins as they were drawn in Rust before the TOML files, kept
    /// as the reference the files must reproduce.
    mod drawn {
        use super::*;

        fn heated(net: RcNetwork, node: &str, options: Options) -> RcNetwork {
            match options.heating {
                Heating::Power => net.heat(node, "Q", Gain::Fixed(1.0)),
                Heating::Medium => net.boundary(node, "Thm", "Rhm"),
                Heating::Gain => net.heat(node, "U", Gain::Param("Gh".into())),
            }
        }
        fn sensed(net: RcNetwork) -> RcNetwork {
            net.node("Ts", "Cs")
                .resistor("Ti", "Ts", "Ris")
                .measure("Ts")
        }
        fn sunlit(net: RcNetwork, options: Options) -> RcNetwork {
            let net = net.heat("Ti", "Isol", Gain::Param("Aw".into()));
            if options.envelope_aperture && net.states().iter().any(|s| s == "Te") {
                net.heat("Te", "Isol", Gain::Param("Ae".into()))
            } else {
                net
            }
        }
        fn air() -> RcNetwork {
            RcNetwork::new().node("Ti", "Ci")
        }
        fn envelope_and_heater() -> RcNetwork {
            air()
                .node("Te", "Ce")
                .node("Th", "Ch")
                .resistor("Ti", "Te", "Rie")
                .boundary("Te", "Ta", "Rea")
                .resistor("Ti", "Th", "Rih")
        }
        fn mass_and_envelope() -> RcNetwork {
            air()
                .node("Tm", "Cm")
                .node("Te", "Ce")
                .resistor("Ti", "Tm", "Rim")
                .resistor("Ti", "Te", "Rie")
                .boundary("Te", "Ta", "Rea")
        }

        pub fn network(name: &str, o: Options) -> RcNetwork {
            let m = |net: RcNetwork| net.measure("Ti");
            match name {
                "Ti" => heated(sunlit(m(air().boundary("Ti", "Ta", "Ria")), o), "Ti", o),
                "TiTe" => {
                    let net = air()
                        .node("Te", "Ce")
                        .resistor("Ti", "Te", "Rie")
                        .boundary("Te", "Ta", "Rea");
                    heated(sunlit(m(net), o), "Ti", o)
                }
                "TiTh" => {
                    let net = air()
                        .node("Th", "Ch")
                        .boundary("Ti", "Ta", "Ria")
                        .resistor("Ti", "Th", "Rih");
                    heated(sunlit(m(net), o), "Th", o)
                }
                "TiTm" => {
                    let net = air()
                        .node("Tm", "Cm")
                        .boundary("Ti", "Ta", "Ria")
                        .resistor("Ti", "Tm", "Rim");
                    heated(sunlit(m(net), o), "Ti", o)
                }
                "TiTeTh" => heated(sunlit(m(envelope_and_heater()), o), "Th", o),
                "TiTmTe" => heated(sunlit(m(mass_and_envelope()), o), "Ti", o),
                "TiTs" => {
                    let net = air().boundary("Ti", "Ta", "Ria");
                    heated(sunlit(sensed(net), o), "Ti", o)
                }
                "TiTmTh" => {
                    let net = air()
                        .node("Tm", "Cm")
                        .node("Th", "Ch")
                        .boundary("Ti", "Ta", "Ria")
                        .resistor("Ti", "Tm", "Rim")
                        .resistor("Ti", "Th", "Rih");
                    heated(sunlit(m(net), o), "Th", o)
                }
                "TiTeThTs" => heated(sunlit(sensed(envelope_and_heater()), o), "Th", o),
                "TiTmTeTs" => heated(sunlit(sensed(mass_and_envelope()), o), "Ti", o),
                "TiTeThTsAe" => {
                    let o = Options {
                        envelope_aperture: true,
                        ..o
                    };
                    heated(sunlit(sensed(envelope_and_heater()), o), "Th", o)
                }
                other => panic!("no drawing of {other}"),
            }
        }

        /// A built-in as drawn before, for [`ZoneModel::new`].
        pub struct Drawn(pub &'static str);
        impl Structure for Drawn {
            fn name(&self) -> &str {
                self.0
            }
            fn network(&self, options: Options) -> RcNetwork {
                network(self.0, options)
            }
        }
    }

    /// Every combination of the options.
    fn every_option() -> Vec<Options> {
        let mut out = Vec::new();
        for heating in [Heating::Power, Heating::Medium, Heating::Gain] {
            for envelope_aperture in [false, true] {
                out.push(Options {
                    heating,
                    envelope_aperture,
                    internal_gains: false,
                });
            }
        }
        out
    }

    /// A value for every parameter of the built-ins, by name.
    fn value(name: &str) -> f64 {
        match name {
            "Ci" => 2.0e6,
            "Ce" => 1.5e7,
            "Ch" => 1.0e6,
            "Cm" => 3.0e6,
            "Cs" => 2.0e5,
            "Ria" => 8.0e-3,
            "Rie" => 2.0e-3,
            "Rea" => 7.0e-3,
            "Rih" => 4.0e-3,
            "Rim" => 1.0e-3,
            "Ris" => 9.0e-3,
            "Rhm" => 5.0e-3,
            "Aw" => 3.0,
            "Ae" => 6.0,
            "Gh" => 40.0,
            "sigma_y" => 0.1,
            n if n.starts_with("sigma_") => 0.03 / 30.0,
            n if n.starts_with("x0_") => 19.5,
            other => panic!("no value for {other}"),
        }
    }

    /// Two days of winter data with every heating column and a measured
    /// temperature that is no model's output, so that no term vanishes.
    fn data() -> ZoneData {
        let n = 192;
        let mut inputs = simulate::winter_inputs(n, 900.0, 3);
        let q = inputs[2].1.clone();
        inputs.push(("Thm".into(), q.iter().map(|q| 20.0 + q / 100.0).collect()));
        inputs.push(("U".into(), q.iter().map(|q| q / 3000.0).collect()));
        let y = (0..n).map(|k| 20.0 + (k as f64 / 17.0).sin()).collect();
        ZoneData {
            ts: 900.0,
            y,
            inputs,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
    }

    /// The TOML built-ins against the Rust drawings they replace: the same
    /// states, inputs and parameters, and under every option the same `ln L`
    /// and exact gradient, parameter by parameter, to 1e-9.
    #[test]
    fn each_built_in_file_gives_the_drawn_networks_lnl_and_gradient() {
        let data = data();
        let scales = Scales::from_data(&data);
        for s in library() {
            for options in every_option() {
                let what = format!("{} {options:?}", s.name());
                let drawn = drawn::Drawn(s.name());
                let old = ZoneModel::new(&drawn, options, &scales);
                let new = ZoneModel::new(s, options, &scales);
                assert_eq!(new.network.states(), old.network.states(), "{what}");
                assert_eq!(new.network.inputs(), old.network.inputs(), "{what}");
                let (mut a, mut b) = (old.names(), new.names());
                a.sort();
                b.sort();
                assert_eq!(a, b, "{what}: the same parameters");
                let (old_theta, new_theta): (Vec<f64>, Vec<f64>) = (
                    old.names().iter().map(|n| value(n)).collect(),
                    new.names().iter().map(|n| value(n)).collect(),
                );
                let u = old.input_matrix(&data).unwrap();
                let (f_old, g_old) = old.with_gradient(&old_theta, &data, &u);
                let (f_new, g_new) = new.with_gradient(&new_theta, &data, &u);
                assert!(
                    f_old.is_finite() && close(f_old, f_new),
                    "{what}: {f_old} {f_new}"
                );
                for (name, g) in old.names().iter().zip(&g_old) {
                    let j = new.names().iter().position(|n| n == name).unwrap();
                    assert!(close(*g, g_new[j]), "{what}: d/d{name} {g} {}", g_new[j]);
                }
            }
        }
    }

    /// TiTeTh's matrices written out by hand (Bacher & Madsen 2011, eq. for
    /// the 3-state model), against the file's network.
    #[test]
    fn titeth_file_builds_the_hand_written_matrices() {
        let net = by_name("TiTeTh").unwrap().network(Options::default());
        assert_eq!(
            net.parameters(),
            ["Ci", "Ce", "Ch", "Rie", "Rea", "Rih", "Aw"]
        );
        assert_eq!(net.inputs(), ["Ta", "Isol", "Q"]);
        let (ci, ce, ch, rie, rea, rih, aw) = (2e6, 1.5e7, 1e6, 2e-3, 7e-3, 4e-3, 3.0);
        let ss = net.state_space(&[ci, ce, ch, rie, rea, rih, aw]);
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(3, 3, &[
            -1.0 / (rie * ci) - 1.0 / (rih * ci), 1.0 / (rie * ci), 1.0 / (rih * ci),
            1.0 / (rie * ce), -1.0 / (rie * ce) - 1.0 / (rea * ce), 0.0,
            1.0 / (rih * ch), 0.0, -1.0 / (rih * ch),
        ]);
        #[rustfmt::skip]
        let b = DMatrix::from_row_slice(3, 3, &[
            0.0, aw / ci, 0.0,
            1.0 / (rea * ce), 0.0, 0.0,
            0.0, 0.0, 1.0 / ch,
        ]);
        approx::assert_relative_eq!(ss.a, a, max_relative = 1e-14);
        approx::assert_relative_eq!(ss.b, b, max_relative = 1e-14);
        assert_eq!(ss.outputs, ["Ti"]);
    }
}
