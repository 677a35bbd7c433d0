//! Dymola as the plant, the paper's section 2.2, through the `dymola`
//! crate's protocol (a `.mos` first step, then dymosim runs from each
//! dsfinal.txt). The plant map of an FMU plant, plus a `[dymola]` table:
//!
//! ```toml
//! floor_area = 140.0
//! [dymola]
//! command = ["dymola", "-nowindow"]   # the script's path is appended
//! model = "House.Zone"
//! files = ["House.mo"]                # opened before translating
//! workdir = "dymola-run"              # where dsin/dsu/dsfinal/dsres live
//! [outputs]                           # fsid name = Modelica variable (K)
//! T_living = "living.T"
//! [inputs]                            # fsid name = top-level input (W)
//! Q_living = "Q_living"
//! [parameters]                        # modifiers at translation
//! "living.C" = 2e6
//! ```

use std::path::{Path, PathBuf};

use closed_loop::plant::{Plant, PlantError};
use dymola::{Config, DymolaError, Session};
use serde::Deserialize;

use crate::fmu::{read_table, PlantMap, PlantMapError};

/// The plant map's `[dymola]` table: how to run Dymola.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DymolaSection {
    /// The command that runs Dymola; the script's path is appended.
    pub command: Vec<String>,
    /// The Modelica model to translate, e.g. `House.Zone`.
    pub model: String,
    /// Modelica files opened before translating.
    #[serde(default)]
    pub files: Vec<PathBuf>,
    /// Where dsin.txt, dsu.txt, dsfinal.txt and dsres.mat live.
    pub workdir: PathBuf,
}

/// A Dymola plant's map: the FMU plant's keys and the `[dymola]` table.
#[derive(Debug, Clone)]
pub struct DymolaMap {
    /// Which variable is each fsid signal, and the floor areas.
    pub map: PlantMap,
    /// How to run Dymola.
    pub dymola: DymolaSection,
}

impl DymolaMap {
    /// Reads the plant map at `path`; without a `[dymola]` table it is no Dymola plant's.
    pub fn read(path: &Path) -> Result<Self, PlantMapError> {
        let file = path.display().to_string();
        let mut table = read_table(path)?;
        let dymola = table
            .remove("dymola")
            .ok_or_else(|| PlantMapError::NoTable {
                file: file.clone(),
                table: "dymola",
                expected: "command, model, workdir",
            })?;
        let dymola = dymola
            .try_into()
            .map_err(|e: toml::de::Error| PlantMapError::Parse {
                file: file.clone(),
                message: format!("[dymola]: {}", e.message()),
            })?;
        Ok(Self {
            map: PlantMap::from_table(table, &file)?,
            dymola,
        })
    }
}

/// A Dymola session as the plant: one dymosim run per step.
pub struct DymolaPlant {
    session: Session,
    outputs: Vec<String>,
    inputs: Vec<String>,
}

impl DymolaPlant {
    /// Translates and initializes the model at `start` (the `.mos` step).
    pub fn new(map: &DymolaMap, start: f64) -> Result<Self, DymolaError> {
        let (d, map) = (&map.dymola, &map.map);
        let config = Config {
            dymola: d.command.clone(),
            model: d.model.clone(),
            files: d.files.clone(),
            workdir: d.workdir.clone(),
            inputs: map.inputs.values().cloned().collect(),
            outputs: map.outputs.values().cloned().collect(),
            parameters: map
                .parameters
                .iter()
                .map(|(n, v)| (n.clone(), *v))
                .collect(),
        };
        let session = Session::start(config, start)?;
        Ok(Self {
            session,
            outputs: map.outputs.keys().cloned().collect(),
            inputs: map.inputs.keys().cloned().collect(),
        })
    }
}

impl Plant for DymolaPlant {
    fn outputs(&self) -> &[String] {
        &self.outputs
    }

    fn inputs(&self) -> &[String] {
        &self.inputs
    }

    fn time(&self) -> f64 {
        self.session.time()
    }

    /// Modelica's temperatures are in kelvin.
    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        Ok(self.session.outputs().iter().map(|k| k - 273.15).collect())
    }

    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        self.session
            .advance(interval, inputs)
            .map_err(|e| PlantError(e.to_string()))
    }
}
