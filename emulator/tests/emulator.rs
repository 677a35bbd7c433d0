//! The emulator against independent truth: the steady state of its conductance
//! network solved directly, the energy balance over a month, and bad files.

use std::path::{Path, PathBuf};

use emulator::network::{natural_convection, Boundary, NOMINAL_CONVECTION};
use emulator::{Building, Emulator};
use nalgebra::{DMatrix, DVector};
use weather::Weather;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn house() -> Building {
    Building::read(&repo("datasets/house.toml")).unwrap()
}

/// A year of constant weather: no sun, `ta` in the air and the sky.
fn constant_weather(ta: f64) -> Weather {
    let dir = std::env::temp_dir().join(format!("emulator-weather-{}-{ta}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("constant.csv");
    let mut text =
        String::from("#LOCATION,Test,,,,,50.8,4.35,1.0,100\ntime,Ta,GHI,DNI,DHI,T_sky\n");
    for h in 0..8760 {
        text += &format!("{},{ta},0,0,0,{ta}\n", h * 3600);
    }
    std::fs::write(&path, text).unwrap();
    Weather::read(&path).unwrap()
}

#[test]
fn the_default_house_has_nine_zones_and_over_400_states() {
    let b = house();
    assert_eq!(b.zones.len(), 9);
    let e = Emulator::new(b, constant_weather(5.0), 0.0, 20.0);
    assert!(
        e.network.n_states() >= 400,
        "{} states",
        e.network.n_states()
    );
    assert!(
        (80.0..300.0).contains(&e.network.ua),
        "UA {} W/K",
        e.network.ua
    );
}

/// With constant outdoor temperature, no sun and no internal gains, constant
/// heating settles the zones to the steady state of the network, solved here
/// directly (a dense solve, the nonlinear convection by fixed-point iteration).
#[test]
fn constant_weather_settles_to_the_networks_steady_state() {
    let mut b = house();
    for z in &mut b.zones {
        z.gains = None;
    }
    let (ta, ground) = (2.0, b.defaults.ground_temperature);
    let heat: Vec<f64> = (0..9).map(|i| 300.0 + 50.0 * i as f64).collect();
    let mut e = Emulator::new(b.clone(), constant_weather(ta), 0.0, 15.0);
    for _ in 0..(120 * 24) {
        e.advance(3600.0, &heat).unwrap();
    }
    let net = &e.network;
    let n = net.capacity.len();
    let mut g = DMatrix::<f64>::zeros(n, n);
    let mut rhs0 = DVector::<f64>::zeros(n);
    for &(a, c, k) in &net.links {
        g[(a, a)] += k;
        g[(c, c)] += k;
        g[(a, c)] -= k;
        g[(c, a)] -= k;
    }
    for &(i, bnd, k) in &net.boundaries {
        g[(i, i)] += k;
        rhs0[i] += k * if bnd == Boundary::Ground { ground } else { ta };
    }
    for (zone, q) in net.zones.iter().zip(&heat) {
        rhs0[zone.air] += b.defaults.heater_convective * q;
        rhs0[zone.star] += (1.0 - b.defaults.heater_convective) * q;
    }
    let lu = g.lu();
    let mut t = lu.solve(&rhs0).unwrap();
    for _ in 0..200 {
        let mut rhs = rhs0.clone();
        for c in &net.convection {
            let d = t[c.surface] - t[c.air];
            let q = (natural_convection(c.facing, d) - NOMINAL_CONVECTION) * c.area * d;
            rhs[c.surface] -= q;
            rhs[c.air] += q;
        }
        t = lu.solve(&rhs).unwrap();
    }
    for (z, zone) in net.zones.iter().enumerate() {
        let (sim, steady) = (e.state[zone.air], t[zone.air]);
        assert!(
            (sim - steady).abs() < 0.01,
            "{}: {sim} vs steady {steady}",
            b.zones[z].name
        );
        assert!(steady > ta + 5.0);
    }
}

/// A month of Uccle January with on/off heating: the heat stored changes by
/// the heat in minus the heat out.
#[test]
fn the_energy_balance_closes_over_a_month() {
    let weather = Weather::read(&repo("datasets/weather/Uccle.TMY")).unwrap();
    let mut e = Emulator::new(house(), weather, 0.0, 20.0);
    let stored0 = e.stored_heat();
    for h in 0..(31 * 24) {
        let on = (h / 5) % 2 == 0;
        let heat = vec![if on { 400.0 } else { 0.0 }; 9];
        e.advance(3600.0, &heat).unwrap();
    }
    let change = e.stored_heat() - stored0;
    let balance = e.energy.heat_in - e.energy.heat_out;
    let error = (change - balance).abs() / e.energy.heat_in;
    assert!(
        error < 1e-3,
        "stored {change} J, in - out {balance} J: {error}"
    );
    assert!(e.energy.heat_in > 1e9);
    let t = e.zone_temperatures();
    assert!(t.iter().all(|x| (5.0..35.0).contains(x)), "{t:?}");
}

#[test]
fn sun_warms_the_south_more_than_the_north() {
    let weather = Weather::read(&repo("datasets/weather/Uccle.TMY")).unwrap();
    // Mid March, a week free-floating from 18 degC.
    let mut e = Emulator::new(house(), weather, 70.0 * 86_400.0, 18.0);
    let mut south = 0.0;
    for _ in 0..(7 * 24) {
        e.advance(3600.0, &[0.0; 9]).unwrap();
        let t = e.zone_temperatures();
        south += t[0] - t[3]; // living (south) minus office (north)
    }
    assert!(
        south / (7.0 * 24.0) > 0.2,
        "living - office averaged {}",
        south / 168.0
    );
}

fn fails(text: &str, needles: &[&str]) {
    let e = Building::parse("bad.toml", text).unwrap_err().to_string();
    assert!(!e.contains('\n'), "one line: {e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` missing from: {e}");
    }
}

#[test]
fn bad_building_files_name_the_key() {
    let good = std::fs::read_to_string(repo("datasets/house.toml")).unwrap();
    fails(
        &good.replacen(
            "construction = \"outer_wall\"",
            "construction = \"straw\"",
            1,
        ),
        &[
            "bad.toml",
            "outer[0].construction",
            "unknown construction `straw`",
        ],
    );
    fails(
        &good.replace(
            "{ material = \"pur\", thickness = 0.08 }",
            "{ material = \"pur\", thickness = -0.08 }",
        ),
        &["constructions.ground_floor.layers[1].thickness", "positive"],
    );
    fails(
        &good.replace(
            "volume = 26.0\ninfiltration = 0.15",
            "volume = 0.0\ninfiltration = 0.15",
        ),
        &["zones[2] (hall).volume", "positive"],
    );
    fails(
        &good.replace("windows = [{ area = 6.0,", "windows = [{ area = 26.0,"),
        &["outer[0].windows", "26 m2 of windows on a 16.2 m2 surface"],
    );
    fails(
        "name = \"x\"\n[materials]\n[constructions]\n[[zones]]\nname = 3\n",
        &["bad.toml", "line"],
    );
}
