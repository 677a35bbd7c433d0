//! The fit's report of learned gains profiles (`fsid fit --gains`): each
//! zone's profile hour by hour, and, for a record of `fsid excite`, the
//! emulated building's own schedule beside it (all of it, and the
//! convective share `gains_convective` that enters the air directly), with
//! their correlation: the truth the profile is meant to recover.

use std::path::Path;

use anyhow::Result;
use fsid_base::signals::Kind;
use identify::controller_model::Zone;
use identify::gains::{GainsSpec, Profile, ZoneProfile};

use crate::table::Table;

/// An emulated building's internal gains, zone by zone.
pub struct Truth {
    building: emulator::Building,
}

/// The building whose schedule made the record: the one named, else the
/// built-in house for a record with true temperatures (`Ttrue_<zone>`, as
/// `fsid excite` writes), else none.
pub fn truth(table: &Table, building: Option<&Path>) -> Result<Option<Truth>> {
    let emulated = table
        .names()
        .any(|n| Kind::TrueTemperature.zone(n).is_some());
    if building.is_none() && !emulated {
        return Ok(None);
    }
    let building = crate::loaders::load_building(&building.map(Path::to_path_buf))?;
    Ok(Some(Truth { building }))
}

impl Truth {
    /// Zone `zone`'s gains over the day, W, hour by hour, and their convective share.
    pub fn hourly(&self, zone: &str) -> Option<(Vec<f64>, f64)> {
        let b = &self.building;
        let i = b.zones.iter().position(|z| z.name == zone)?;
        let day = (0..24)
            .map(|h| b.internal_gains(i, h as f64 * 3600.0))
            .collect();
        Some((day, b.defaults.gains_convective))
    }
}

/// The zone's profile (and its measured gains' regression) on screen.
pub fn print(zone: &str, z: &Zone, spec: Option<&GainsSpec>, truth: Option<&Truth>) {
    let Some(spec) = spec else { return };
    if let Some(p) = &z.gains_profile {
        let truth = truth.and_then(|t| t.hourly(zone));
        print_profile("learned gains profile", spec, p, truth.as_ref());
    }
    if let Some(p) = &z.measured_gains_profile {
        print_profile(
            "measured Qg profile (the forecast without --gains FILE)",
            spec,
            p,
            None,
        );
    }
}

fn print_profile(what: &str, spec: &GainsSpec, p: &ZoneProfile, truth: Option<&(Vec<f64>, f64)>) {
    let days: &[(&str, usize)] = match spec.profile {
        Profile::Weekly => &[("Mon", 0), ("Sat", 5)],
        _ => &[("day", 0)],
    };
    println!(
        "  {what}, {} [W into the air, hour by hour from 00:00]",
        match spec.profile {
            Profile::Weekly => "weekly",
            _ => "daily",
        }
    );
    for (name, d) in days {
        let hours = &p.hourly[d * 24..d * 24 + 24];
        println!("    {name:<9} {}", row(hours));
        if let Some(se) = &p.hourly_std_err {
            println!("    {:<9} {}", "std err", row(&se[d * 24..d * 24 + 24]));
        }
    }
    if let Some((schedule, convective)) = truth {
        println!("    {:<9} {}", "schedule", row(schedule));
        let air: Vec<f64> = schedule.iter().map(|w| w * convective).collect();
        println!("    {:<9} {}", "convect.", row(&air));
        println!(
            "    correlation with the emulator's schedule {:.3}; peak to peak {:.0} W against the schedule's {:.0} W ({:.0} W convective, {:.0} %)",
            correlation(&p.hourly[..24], schedule),
            spread(&p.hourly[..24]),
            spread(schedule),
            spread(&air),
            100.0 * convective
        );
    }
}

fn row(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:>5.0}"))
        .collect::<Vec<_>>()
        .join("")
}

/// Largest minus smallest.
pub fn spread(v: &[f64]) -> f64 {
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = v.iter().copied().fold(f64::INFINITY, f64::min);
    max - min
}

/// Pearson's correlation of two equally long series (0 where one is flat).
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa == 0.0 || sbb == 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}
