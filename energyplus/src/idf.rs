//! The model as text: an IDF read into objects (or an epJSON into its JSON),
//! what fsid needs from it (its zones, its `Timestep`), and the working copy
//! EnergyPlus runs, in the model's own format: the run period fsid asks for,
//! the weather-file run on and the sizing-period run off, fsid's heat inputs
//! and the reports of what fsid exchanged.

use std::path::Path;

/// A model that cannot be read or used.
#[derive(Debug, thiserror::Error)]
pub enum IdfError {
    /// The file cannot be read.
    #[error("{file}: cannot read ({source})")]
    Read {
        /// The model's path.
        file: String,
        /// Why.
        source: std::io::Error,
    },
    /// A format this reader does not take.
    #[error("{file}: expected an EnergyPlus .idf or .epJSON model")]
    Format {
        /// The model's path.
        file: String,
    },
    /// An `.epJSON` that is no JSON object.
    #[error("{file}: not an epJSON model ({message})")]
    Json {
        /// The model's path.
        file: String,
        /// What the JSON reader says.
        message: String,
    },
    /// A field fsid reads is not what EnergyPlus allows.
    #[error("{file}: {object}: {message}")]
    Field {
        /// The model's path.
        file: String,
        /// The object, as the model names it.
        object: String,
        /// What is wrong.
        message: String,
    },
}

/// An IDF's objects, each its fields (the class first), comments dropped.
#[derive(Debug, Clone)]
pub struct Idf {
    /// The file it came from, for messages.
    pub file: String,
    objects: Vec<Vec<String>>,
    /// An epJSON model: its classes, each its objects by name.
    json: Option<serde_json::Map<String, serde_json::Value>>,
}

/// When the working copy runs: from 00:00 of `begin` (month, day) to the
/// end of the year, its first day a `weekday`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunPeriod {
    /// Month 1..=12 and day of month of the first day.
    pub begin: (u32, u32),
    /// The weekday of the first day, as EnergyPlus names it ("Monday").
    pub weekday: &'static str,
}

/// The days of the months of a 365-day year (weather files have no 29 February).
const MONTH_DAYS: [u32; 12] = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];

/// EnergyPlus's weekday names, Monday first (fsid's order).
pub const WEEKDAYS: [&str; 7] = [
    "Monday",
    "Tuesday",
    "Wednesday",
    "Thursday",
    "Friday",
    "Saturday",
    "Sunday",
];

impl RunPeriod {
    /// The run from `day` (0-based day of a 365-day year) whose 1 January is
    /// the weekday `first_weekday` (0 = Monday).
    pub fn from_day(day: u32, first_weekday: u32) -> Option<Self> {
        let mut rest = day;
        for (m, &n) in MONTH_DAYS.iter().enumerate() {
            if rest < n {
                return Some(Self {
                    begin: (m as u32 + 1, rest + 1),
                    weekday: WEEKDAYS[((first_weekday + day) % 7) as usize],
                });
            }
            rest -= n;
        }
        None
    }
}

impl Idf {
    /// Reads the model at `path`.
    pub fn read(path: &Path) -> Result<Self, IdfError> {
        let file = path.display().to_string();
        let extension = |x: &str| path.extension().is_some_and(|e| e.eq_ignore_ascii_case(x));
        let (is_idf, is_json) = (extension("idf"), extension("epjson"));
        if !is_idf && !is_json {
            return Err(IdfError::Format { file });
        }
        let bytes = std::fs::read(path).map_err(|source| IdfError::Read {
            file: file.clone(),
            source,
        })?;
        if is_json {
            let json = serde_json::from_slice::<serde_json::Value>(&bytes)
                .map_err(|e| e.to_string())
                .and_then(|v| match v {
                    serde_json::Value::Object(m) => Ok(m),
                    _ => Err("expected an object of classes".into()),
                })
                .map_err(|message| IdfError::Json {
                    file: file.clone(),
                    message,
                })?;
            return Ok(Self {
                file,
                objects: vec![],
                json: Some(json),
            });
        }
        // Reference models carry Latin-1 in their comments (degree signs).
        let text = String::from_utf8_lossy(&bytes);
        Ok(Self {
            objects: parse(&text),
            file,
            json: None,
        })
    }

    /// The working copy's file name, in the model's format.
    pub fn working_name(&self) -> &'static str {
        if self.json.is_some() {
            "model.epJSON"
        } else {
            "model.idf"
        }
    }

    /// An epJSON model's objects of `class` (case aside), by name.
    fn json_class(&self, class: &str) -> Option<&serde_json::Map<String, serde_json::Value>> {
        let json = self.json.as_ref()?;
        json.iter()
            .find(|(c, _)| c.eq_ignore_ascii_case(class))
            .and_then(|(_, v)| v.as_object())
    }

    fn of_class<'a>(&'a self, class: &'a str) -> impl Iterator<Item = &'a Vec<String>> + 'a {
        self.objects
            .iter()
            .filter(move |o| o[0].eq_ignore_ascii_case(class))
    }

    /// Whether the model has an object of `class` named `name` (case aside).
    pub fn has_object(&self, class: &str, name: &str) -> bool {
        if self.json.is_some() {
            return self
                .json_class(class)
                .is_some_and(|o| o.keys().any(|n| n.eq_ignore_ascii_case(name)));
        }
        self.of_class(class)
            .any(|o| o.get(1).is_some_and(|n| n.eq_ignore_ascii_case(name)))
    }

    /// The zones' names, as the model writes them.
    pub fn zones(&self) -> Vec<String> {
        if self.json.is_some() {
            return self
                .json_class("Zone")
                .map(|o| o.keys().cloned().collect())
                .unwrap_or_default();
        }
        self.of_class("Zone")
            .filter_map(|o| o.get(1).cloned())
            .collect()
    }

    /// The zone timestep, s: 3600 over the `Timestep` object's steps per
    /// hour (EnergyPlus's default 6 without one).
    pub fn timestep(&self) -> Result<f64, IdfError> {
        let field = if self.json.is_some() {
            let Some(o) = self.json_class("Timestep").and_then(|o| o.values().next()) else {
                return Ok(600.0);
            };
            o.get("number_of_timesteps_per_hour")
                .map(|v| v.as_u64().map_or_else(|| v.to_string(), |n| n.to_string()))
                .unwrap_or_default()
        } else {
            let Some(o) = self.of_class("Timestep").next() else {
                return Ok(600.0);
            };
            o.get(1).cloned().unwrap_or_default()
        };
        let field = field.as_str();
        match field.parse::<u32>() {
            Ok(n) if n > 0 && 60 % n == 0 => Ok(3600.0 / n as f64),
            _ => Err(IdfError::Field {
                file: self.file.clone(),
                object: "Timestep".into(),
                message: format!(
                    "`{field}` steps per hour: expected a divisor of 60 (EnergyPlus's rule)"
                ),
            }),
        }
    }

    /// The working copy: the model without its own run periods and
    /// simulation control, with `run`'s, `extra` objects appended (each
    /// its fields, class first).
    pub fn working_copy(&self, run: &RunPeriod, extra: &[Vec<String>]) -> String {
        if let Some(json) = &self.json {
            return working_json(json, run, extra);
        }
        let replaced = ["RunPeriod", "SimulationControl"];
        let (m, d) = run.begin;
        let (month, day) = (m.to_string(), d.to_string());
        // Sizing calculations stay as the model asks (an autosized HVAC
        // needs them); the sizing periods are not simulated, the weather file is.
        let sizing = |i: usize| -> String {
            self.of_class("SimulationControl")
                .next()
                .and_then(|o| o.get(i).cloned())
                .filter(|v| !v.is_empty())
                .unwrap_or_else(|| "No".into())
        };
        let control = vec![
            "SimulationControl".to_string(),
            sizing(1),
            sizing(2),
            sizing(3),
            "No".into(),
            "Yes".into(),
            "No".into(),
            "1".into(),
        ];
        let period: Vec<String> = [
            "RunPeriod",
            "fsid",
            &month,
            &day,
            "",
            "12",
            "31",
            "",
            run.weekday,
            "No",
            "No",
            "No",
            "Yes",
            "Yes",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let mut out = String::from("! fsid's working copy of ");
        out.push_str(&self.file);
        out.push_str("\n\n");
        let kept = self
            .objects
            .iter()
            .filter(|o| !replaced.iter().any(|r| o[0].eq_ignore_ascii_case(r)));
        for o in kept {
            write_object(&mut out, o.iter().map(String::as_str));
        }
        for o in [&control, &period].into_iter().chain(extra) {
            write_object(&mut out, o.iter().map(String::as_str));
        }
        out
    }
}

/// The field names, in the IDF's order after the name, of the classes fsid
/// writes into a working copy (EnergyPlus 25.2's epJSON schema), and
/// whether the IDF's first field is the object's name (epJSON's key).
const JSON_FIELDS: [(&str, bool, &[&str]); 4] = [
    (
        "OtherEquipment",
        true,
        &[
            "fuel_type",
            "zone_or_zonelist_or_space_or_spacelist_name",
            "schedule_name",
            "design_level_calculation_method",
            "design_level",
            "power_per_zone_floor_area",
            "power_per_person",
            "fraction_latent",
            "fraction_radiant",
            "fraction_lost",
        ],
    ),
    (
        "Output:Variable",
        false,
        &["key_value", "variable_name", "reporting_frequency"],
    ),
    ("Output:Meter", false, &["key_name", "reporting_frequency"]),
    (
        "Schedule:Constant",
        true,
        &["schedule_type_limits_name", "hourly_value"],
    ),
];

/// An IDF field as epJSON has it: a number where it reads as one.
fn json_value(field: &str) -> serde_json::Value {
    match field.parse::<f64>() {
        Ok(v) if v.is_finite() => serde_json::json!(v),
        _ => serde_json::Value::String(field.to_string()),
    }
}

/// The epJSON working copy: the model's classes, `RunPeriod` and
/// `SimulationControl` replaced as for an IDF, `extra` (IDF fields, class
/// first, of the classes in [`JSON_FIELDS`]) added.
fn working_json(
    model: &serde_json::Map<String, serde_json::Value>,
    run: &RunPeriod,
    extra: &[Vec<String>],
) -> String {
    use serde_json::{json, Map, Value};
    let mut out = model.clone();
    let old_control = model
        .iter()
        .find(|(c, _)| c.eq_ignore_ascii_case("SimulationControl"))
        .and_then(|(_, v)| v.as_object()?.values().next().cloned())
        .unwrap_or(Value::Null);
    out.retain(|c, _| {
        !c.eq_ignore_ascii_case("RunPeriod") && !c.eq_ignore_ascii_case("SimulationControl")
    });
    let sizing = |field: &str| old_control.get(field).cloned().unwrap_or(json!("No"));
    out.insert(
        "SimulationControl".into(),
        json!({ "SimulationControl 1": {
            "do_zone_sizing_calculation": sizing("do_zone_sizing_calculation"),
            "do_system_sizing_calculation": sizing("do_system_sizing_calculation"),
            "do_plant_sizing_calculation": sizing("do_plant_sizing_calculation"),
            "run_simulation_for_sizing_periods": "No",
            "run_simulation_for_weather_file_run_periods": "Yes",
            "do_hvac_sizing_simulation_for_sizing_periods": "No",
            "maximum_number_of_hvac_sizing_simulation_passes": 1
        }}),
    );
    out.insert(
        "RunPeriod".into(),
        json!({ "fsid": {
            "begin_month": run.begin.0,
            "begin_day_of_month": run.begin.1,
            "end_month": 12,
            "end_day_of_month": 31,
            "day_of_week_for_start_day": run.weekday,
            "use_weather_file_holidays_and_special_days": "No",
            "use_weather_file_daylight_saving_period": "No",
            "apply_weekend_holiday_rule": "No",
            "use_weather_file_rain_indicators": "Yes",
            "use_weather_file_snow_indicators": "Yes"
        }}),
    );
    for (n, o) in extra.iter().enumerate() {
        let (class, named, fields) = JSON_FIELDS
            .iter()
            .find(|(c, _, _)| c.eq_ignore_ascii_case(&o[0]))
            .copied()
            .expect("fsid writes only the classes of JSON_FIELDS");
        let (name, values) = if named {
            (o[1].clone(), &o[2..])
        } else {
            (format!("fsid {}", n + 1), &o[1..])
        };
        let body: Map<String, Value> = fields
            .iter()
            .zip(values)
            .filter(|(_, v)| !v.is_empty())
            .map(|(f, v)| (f.to_string(), json_value(v)))
            .collect();
        let objects = out
            .entry(class.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
        if let Some(objects) = objects.as_object_mut() {
            objects.insert(name, Value::Object(body));
        }
    }
    serde_json::to_string_pretty(&Value::Object(out)).expect("JSON serialises")
}

fn write_object<'a>(out: &mut String, fields: impl Iterator<Item = &'a str>) {
    let fields: Vec<&str> = fields.collect();
    out.push_str(&fields.join(",\n    "));
    out.push_str(";\n\n");
}

/// Objects end at `;`, fields at `,`, comments run from `!` to the line's end.
fn parse(text: &str) -> Vec<Vec<String>> {
    let mut objects = Vec::new();
    let (mut fields, mut field) = (Vec::new(), String::new());
    for line in text.lines() {
        let code = line.split('!').next().unwrap_or("");
        for c in code.chars() {
            match c {
                ',' => fields.push(std::mem::take(&mut field).trim().to_string()),
                ';' => {
                    fields.push(std::mem::take(&mut field).trim().to_string());
                    if !fields[0].is_empty() {
                        objects.push(std::mem::take(&mut fields));
                    }
                    fields.clear();
                }
                _ => field.push(c),
            }
        }
        field.push(' ');
    }
    objects
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_fields_and_comments() {
        let o = parse("Version,25.2;\n  Zone,\n    Core_ZN,  !- Name\n 0; ! x;y\nTimestep,4;");
        assert_eq!(o[0], vec!["Version", "25.2"]);
        assert_eq!(o[1], vec!["Zone", "Core_ZN", "0"]);
        assert_eq!(o[2], vec!["Timestep", "4"]);
    }

    #[test]
    fn an_epjson_that_is_no_object_or_an_other_format_is_named() {
        let dir = std::env::temp_dir().join(format!("fsid-idf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("m.epJSON");
        std::fs::write(&bad, "[1, 2]").unwrap();
        let e = Idf::read(&bad).unwrap_err().to_string();
        assert!(
            e.ends_with("m.epJSON: not an epJSON model (expected an object of classes)"),
            "{e}"
        );
        let e = Idf::read(&dir.join("m.imf")).unwrap_err().to_string();
        assert!(
            e.ends_with("m.imf: expected an EnergyPlus .idf or .epJSON model"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn run_periods_name_month_day_and_weekday() {
        // 1 January a Monday: 1 February (day 31) is a Thursday, as in 2007.
        let r = RunPeriod::from_day(31, 0).unwrap();
        assert_eq!((r.begin, r.weekday), ((2, 1), "Thursday"));
        let r = RunPeriod::from_day(364, 6).unwrap();
        assert_eq!((r.begin, r.weekday), ((12, 31), "Sunday"));
        assert!(RunPeriod::from_day(365, 0).is_none());
    }
}
