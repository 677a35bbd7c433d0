//! The model as text: an IDF read into objects, what fsid needs from it (its
//! zones, its `Timestep`), and the working copy EnergyPlus runs: the run
//! period fsid asks for, the weather-file run on and the sizing-period run
//! off, fsid's heat inputs and the reports of what fsid exchanged.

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
    /// An `.epJSON` or other format this reader does not take.
    #[error("{file}: expected an EnergyPlus .idf model")]
    Format {
        /// The model's path.
        file: String,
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
        let is_idf = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("idf"));
        if !is_idf {
            return Err(IdfError::Format { file });
        }
        let bytes = std::fs::read(path).map_err(|source| IdfError::Read {
            file: file.clone(),
            source,
        })?;
        // Reference models carry Latin-1 in their comments (degree signs).
        let text = String::from_utf8_lossy(&bytes);
        Ok(Self {
            objects: parse(&text),
            file,
        })
    }

    fn of_class<'a>(&'a self, class: &'a str) -> impl Iterator<Item = &'a Vec<String>> + 'a {
        self.objects
            .iter()
            .filter(move |o| o[0].eq_ignore_ascii_case(class))
    }

    /// Whether the model has an object of `class` named `name` (case aside).
    pub fn has_object(&self, class: &str, name: &str) -> bool {
        self.of_class(class)
            .any(|o| o.get(1).is_some_and(|n| n.eq_ignore_ascii_case(name)))
    }

    /// The zones' names, as the model writes them.
    pub fn zones(&self) -> Vec<String> {
        self.of_class("Zone")
            .filter_map(|o| o.get(1).cloned())
            .collect()
    }

    /// The zone timestep, s: 3600 over the `Timestep` object's steps per
    /// hour (EnergyPlus's default 6 without one).
    pub fn timestep(&self) -> Result<f64, IdfError> {
        let Some(o) = self.of_class("Timestep").next() else {
            return Ok(600.0);
        };
        let field = o.get(1).map(String::as_str).unwrap_or("");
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
    fn run_periods_name_month_day_and_weekday() {
        // 1 January a Monday: 1 February (day 31) is a Thursday, as in 2007.
        let r = RunPeriod::from_day(31, 0).unwrap();
        assert_eq!((r.begin, r.weekday), ((2, 1), "Thursday"));
        let r = RunPeriod::from_day(364, 6).unwrap();
        assert_eq!((r.begin, r.weekday), ((12, 31), "Sunday"));
        assert!(RunPeriod::from_day(365, 0).is_none());
    }
}
