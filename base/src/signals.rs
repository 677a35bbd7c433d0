//! The names of the signals that cross fsid's crates and
//! files, made and parsed in one place. A zone's signal is a prefix and the
//! zone's name (`T_living`: the living room's measured air temperature); the
//! boundary conditions have names of their own (`Ta`, `Isol`). Data files,
//! model.json, the plants' maps, the closed loop's record and the reports
//! all use these names, so that a building scientist reads one convention
//! everywhere. Units are SI, temperatures in degC.

/// The ambient (outdoor) air temperature, degC.
pub const AMBIENT: &str = "Ta";
/// The global horizontal solar irradiance, W/m2.
pub const SOLAR: &str = "Isol";

/// The known signals of a learned gains profile (`fsid fit --gains`): a
/// small Fourier basis in the time of day and, for a weekly profile, its
/// weekend modulation. Zone-free, as `Ta`: every zone's profile is its own
/// coefficients on the same signals (identify's `gains` module makes them).
pub const GAINS_BASIS: [&str; 8] = [
    "gains_one",
    "gains_cos1d",
    "gains_sin1d",
    "gains_cos2d",
    "gains_sin2d",
    "gains_weekend",
    "gains_weekend_cos1d",
    "gains_weekend_sin1d",
];

/// What a zone's signal is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kind {
    /// The measured air temperature, degC (`T_<zone>`).
    Temperature,
    /// The noise-free air temperature an emulator knows, degC (`Ttrue_<zone>`).
    TrueTemperature,
    /// The heat put into the zone's air, W (`Q_<zone>`).
    Heat,
    /// Measured internal gains (people, appliances), W (`Qg_<zone>`).
    Gains,
    /// A heating signal of unknown gain, such as a boiler's supply
    /// temperature while it runs (`U_<zone>`).
    HeatingSignal,
    /// The heating medium's temperature, degC, behind a resistance to the
    /// zone's air (`Thm_<zone>`).
    MediumTemperature,
    /// The unmeasured heat into the zone's air that the MPC's observer
    /// estimates, W (`Qd_<zone>`: its disturbance state).
    Disturbance,
    /// The air temperature setpoint handed to a plant's own controller,
    /// degC (`Tset_<zone>`).
    Setpoint,
}

impl Kind {
    /// Every kind. No prefix starts another (each ends in the underscore),
    /// so a name is of one kind at most.
    pub const ALL: [Kind; 8] = [
        Kind::Temperature,
        Kind::TrueTemperature,
        Kind::Heat,
        Kind::Gains,
        Kind::HeatingSignal,
        Kind::MediumTemperature,
        Kind::Disturbance,
        Kind::Setpoint,
    ];

    /// The prefix, underscore included (`"T_"`).
    pub const fn prefix(self) -> &'static str {
        match self {
            Kind::Temperature => "T_",
            Kind::TrueTemperature => "Ttrue_",
            Kind::Heat => "Q_",
            Kind::Gains => "Qg_",
            Kind::HeatingSignal => "U_",
            Kind::MediumTemperature => "Thm_",
            Kind::Disturbance => "Qd_",
            Kind::Setpoint => "Tset_",
        }
    }

    /// The signal of `zone`: `Kind::Temperature.of("living")` is `T_living`.
    pub fn of(self, zone: &str) -> String {
        format!("{}{zone}", self.prefix())
    }

    /// The zone of `name` when `name` is a signal of this kind with a
    /// non-empty zone (`T_living` -> `living`); `None` otherwise.
    pub fn zone(self, name: &str) -> Option<&str> {
        name.strip_prefix(self.prefix())
            .filter(|zone| !zone.is_empty())
    }
}

/// The kind and zone of a zone's signal (`Qg_kitchen` -> (Gains,
/// `kitchen`)), `None` for any other name (`Ta`, `T_` with no zone).
pub fn parse(name: &str) -> Option<(Kind, &str)> {
    Kind::ALL
        .into_iter()
        .find_map(|kind| Some((kind, kind.zone(name)?)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_reads_back_what_it_writes() {
        for kind in Kind::ALL {
            let name = kind.of("living");
            assert_eq!(parse(&name), Some((kind, "living")), "{name}");
            assert_eq!(kind.zone(&name), Some("living"));
        }
    }

    #[test]
    fn a_name_is_of_one_kind_at_most() {
        assert_eq!(Kind::Temperature.zone("Ttrue_hall"), None);
        assert_eq!(Kind::Temperature.zone("Tset_hall"), None);
        assert_eq!(Kind::Heat.zone("Qg_hall"), None);
        assert_eq!(Kind::Temperature.zone("T_hall"), Some("hall"));
    }

    #[test]
    fn boundaries_and_empty_zones_are_no_zone_signals() {
        for name in [AMBIENT, SOLAR, "T_", "Q_", "Tamb", "t_hall"] {
            assert_eq!(parse(name), None, "{name}");
        }
    }

    #[test]
    fn a_zone_may_hold_underscores() {
        assert_eq!(
            parse("T_Perimeter_ZN_1"),
            Some((Kind::Temperature, "Perimeter_ZN_1"))
        );
    }
}
