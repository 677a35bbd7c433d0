//! The third-party weather files in `tests/data/weather`, read by every reader.

use std::path::PathBuf;

use weather::Weather;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/weather")
        .join(name)
}

/// The same Uccle TMYx as `.mos` and `.epw`: the `.mos` row at `t` is the EPW
/// hour ending at `t` (the `.mos` repeats the first hour at t = 0).
#[test]
fn uccle_mos_and_epw_read_to_the_same_values() {
    let mos = Weather::read(&data("BEL_VLG_Uccle.064470_TMYx.2007-2021.mos")).unwrap();
    let epw = Weather::read(&data("BEL_VLG_Uccle.064470_TMYx.2007-2021.epw")).unwrap();
    assert_eq!(mos.time.len(), 8760);
    assert_eq!(epw.time.len(), 8760);
    assert!((mos.location.latitude - 50.7969).abs() < 1e-9);
    assert_eq!(mos.location.time_zone, 1.0);
    assert_eq!(epw.location, mos.location);
    for h in 1..8760 {
        let t = h as f64 * 3600.0;
        let (a, b) = (mos.at(t), epw.at(t));
        for (x, y, what) in [
            (a.dry_bulb, b.dry_bulb, "dry bulb"),
            (a.ghi, b.ghi, "GHI"),
            (a.dni, b.dni, "DNI"),
            (a.dhi, b.dhi, "DHI"),
            (a.wind_speed, b.wind_speed, "wind speed"),
            (a.wind_direction, b.wind_direction, "wind direction"),
            (a.sky_temperature, b.sky_temperature, "sky temperature"),
        ] {
            assert!((x - y).abs() < 1e-9, "hour {h}: {what} {x} vs {y}");
        }
    }
}

#[test]
fn chicago_wind_direction_comes_out_in_0_to_360() {
    let w = Weather::read(&data("USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.mos")).unwrap();
    let raw_max = std::fs::read_to_string(data("USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.mos"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("double"))
        .filter_map(|l| l.split_whitespace().nth(15)?.parse::<f64>().ok())
        .fold(0.0, f64::max);
    assert!(raw_max > 360.0, "the file stores it unwrapped");
    assert!(w
        .samples
        .iter()
        .all(|s| (0.0..360.0).contains(&s.wind_direction)));
    // Interpolated values too, across the wrap of the year.
    for t in [0.0, 1800.0, 31_534_200.0, 40e6] {
        assert!((0.0..360.0).contains(&w.at(t).wind_direction));
    }
}

/// IDEAS' Uccle.TMY, the climate fsid ships: 9999 marks values that are
/// missing; the year wraps.
#[test]
fn uccle_tmy_reads_with_its_missing_values_filled() {
    let shipped = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../datasets/weather/Uccle.TMY");
    let w = Weather::read(&shipped).unwrap();
    assert_eq!(w.time.len(), 8760);
    assert_eq!(w.location.name, "Uccle weather station");
    assert!(
        (w.location.latitude - 50.8).abs() < 0.01,
        "{}",
        w.location.latitude
    );
    assert_eq!(w.location.time_zone, 1.0);
    let january: Vec<f64> = (0..31 * 24)
        .map(|h| w.at(h as f64 * 3600.0).dry_bulb)
        .collect();
    let mean = january.iter().sum::<f64>() / january.len() as f64;
    assert!((0.0..8.0).contains(&mean), "January mean {mean} degC");
    assert!(w
        .samples
        .iter()
        .all(|s| s.ghi < 1400.0 && s.sky_temperature < s.dry_bulb + 5.0));
    // Wrapping: the end of the year runs into its beginning.
    let end = 8759.0 * 3600.0;
    let mid = w.at(end + 1800.0).dry_bulb;
    let (a, b) = (w.at(end).dry_bulb, w.at(0.0).dry_bulb);
    assert!((mid - (a + b) / 2.0).abs() < 1e-9);
    assert_eq!(w.at(weather::YEAR + 7200.0), w.at(7200.0));
}

/// NREL TMY3 CSV (pvlib's Greensboro file): hour-ending times, no infrared.
#[test]
fn tmy3_csv_reads_with_sky_temperature_from_the_cover() {
    let w = Weather::read(&data("723170TYA.CSV")).unwrap();
    assert_eq!(w.time.len(), 8760);
    assert_eq!(w.time[0], 3600.0);
    assert!((w.location.latitude - 36.1).abs() < 1e-9 && w.location.time_zone == -5.0);
    let first = w.samples[0];
    assert_eq!(
        (
            first.dry_bulb,
            first.ghi,
            first.wind_speed,
            first.wind_direction
        ),
        (10.0, 0.0, 6.2, 200.0)
    );
    assert!(first.sky_temperature < first.dry_bulb);
}

#[test]
fn plain_csv_with_a_gap_and_bad_files() {
    let dir = std::env::temp_dir().join(format!("weather-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("forecast.csv");
    std::fs::write(
        &path,
        "#LOCATION,Here,,,,,50.0,4.0,1.0,10\ntime,Ta,GHI,DNI,DHI,T_sky\n0,1,0,0,0,-10\n3600,,100,50,60,-9\n7200,5,200,100,80,-8\n",
    )
    .unwrap();
    let w = Weather::read(&path).unwrap();
    assert_eq!(w.samples[1].dry_bulb, 3.0, "a gap is interpolated");
    assert_eq!(w.at(5400.0).ghi, 150.0);
    assert_eq!(
        w.at(1e6).dry_bulb,
        5.0,
        "a record shorter than a year is held at its ends"
    );
    std::fs::write(&path, "time,Ta,GHI\n0,1,0\n").unwrap();
    let e = Weather::read(&path).unwrap_err().to_string();
    assert!(e.contains("forecast.csv") && e.contains("DNI"), "{e}");
    std::fs::write(
        &path,
        "time,Ta,GHI,DNI,DHI,T_sky\n0,1,0,0,0,-10\n0,1,0,0,0,-10\n",
    )
    .unwrap();
    let e = Weather::read(&path).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("increase"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
