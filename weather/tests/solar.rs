//! The sun and the tilted-surface irradiance against pvlib 0.16.1
//! (fixtures/make_solar.py made the numbers).

use serde_json::Value;
use weather::solar::{self, Sky, SkyState, SunPosition};

fn fixture() -> Value {
    serde_json::from_str(include_str!("fixtures/solar.json")).unwrap()
}

#[test]
fn sun_position_within_a_tenth_of_a_degree_of_nrel_spa() {
    let fx = fixture();
    let cases = fx["sun"].as_array().unwrap();
    assert_eq!(cases.len(), 24);
    for c in cases {
        let f = |k: &str| c[k].as_f64().unwrap();
        let sun = solar::position(f("unix"), f("latitude"), f("longitude"));
        let dz = (sun.zenith - f("zenith")).abs();
        let mut da = (sun.azimuth - f("azimuth")).abs();
        da = da.min(360.0 - da);
        assert!(
            dz < 0.1 && da < 0.1,
            "{} {}: zenith {} vs {}, azimuth {} vs {}",
            c["place"],
            c["utc"],
            sun.zenith,
            f("zenith"),
            sun.azimuth,
            f("azimuth")
        );
    }
}

#[test]
fn tilted_irradiance_matches_pvlib_isotropic_and_perez() {
    let fx = fixture();
    for c in fx["surfaces"].as_array().unwrap() {
        let f = |k: &str| c[k].as_f64().unwrap();
        assert!((solar::extraterrestrial(f("day_of_year")) - f("dni_extra")).abs() < 1e-9);
        assert!((solar::air_mass(f("zenith")) - f("airmass")).abs() < 1e-9);
        let state = SkyState {
            sun: SunPosition {
                zenith: f("zenith"),
                azimuth: f("azimuth"),
            },
            dni: f("dni"),
            ghi: f("ghi"),
            dhi: f("dhi"),
            dni_extra: f("dni_extra"),
            albedo: f("albedo"),
        };
        for (sky, key) in [(Sky::Isotropic, "isotropic"), (Sky::Perez, "perez")] {
            let got = solar::on_surface(&state, f("tilt"), f("surface_azimuth"), sky).total();
            assert!(
                (got - f(key)).abs() < 1e-6 * f(key).max(1.0),
                "{key} tilt {} az {}: {got} vs {}",
                f("tilt"),
                f("surface_azimuth"),
                f(key)
            );
        }
    }
}
