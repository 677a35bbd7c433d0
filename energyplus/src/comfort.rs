//! A comfort file from the model's own thermostats: the untouched model run
//! over the period, its zones' heating and cooling setpoints as EnergyPlus
//! reports them each zone timestep (its schedules, weekdays and holidays as
//! EnergyPlus reads them), written as fsid's CSV comfort file.

use closed_loop::plant::{Plant, PlantError};

use crate::plant::EnergyPlusPlant;

/// One zone timestep's bounds: its start, s, and the highest heating and the
/// lowest cooling setpoint over the zones, degC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OwnBounds {
    /// The step's start, s of the weather's year.
    pub time: f64,
    /// The highest of the zones' heating setpoints, degC.
    pub low: f64,
    /// The lowest of their cooling setpoints, degC.
    pub high: f64,
}

/// The bounds of `plant` (made [`EnergyPlusPlant::untouched`]) over its next `steps` zone timesteps.
pub fn own_bounds(plant: &mut EnergyPlusPlant, steps: usize) -> Result<Vec<OwnBounds>, PlantError> {
    let step = plant.timestep().unwrap_or(600.0);
    let idle = vec![0.0; plant.inputs().len()];
    let mut rows = Vec::with_capacity(steps);
    for _ in 0..steps {
        let time = plant.time();
        plant.advance(step, &idle)?;
        let (Some(heating), Some(cooling)) = (plant.own_setpoints(), plant.own_cooling_setpoints())
        else {
            return Err(PlantError(
                "not the untouched model: no own setpoints".into(),
            ));
        };
        rows.push(OwnBounds {
            time,
            low: heating.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            high: cooling.iter().copied().fold(f64::INFINITY, f64::min),
        });
    }
    Ok(rows)
}

/// The rows of steps of `step` s as fsid's CSV comfort file: a row where
/// the bounds change, and one at the end of the last step (where the file ends).
pub fn to_csv(rows: &[OwnBounds], step: f64) -> String {
    let mut out = String::from("time,low,high\n");
    // EnergyPlus reports 21 degC as 20.999999999999993 and the like.
    let round = |v: f64| (v * 1e6).round() / 1e6;
    let mut last: Option<(f64, f64)> = None;
    for r in rows {
        let bounds = (round(r.low), round(r.high));
        if last != Some(bounds) {
            out.push_str(&format!("{},{},{}\n", r.time, bounds.0, bounds.1));
            last = Some(bounds);
        }
    }
    if let (Some(r), Some((low, high))) = (rows.last(), last) {
        out.push_str(&format!("{},{low},{high}\n", r.time + step));
    }
    out
}
