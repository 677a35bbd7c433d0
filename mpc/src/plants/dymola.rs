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

use std::path::PathBuf;

use dymola::{Config, Session};
use serde::Deserialize;

use crate::plant::{Plant, PlantError};
use crate::plants::fmu::PlantMap;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DymolaSection {
    pub command: Vec<String>,
    pub model: String,
    #[serde(default)]
    pub files: Vec<PathBuf>,
    pub workdir: PathBuf,
}

pub struct DymolaPlant {
    session: Session,
    outputs: Vec<String>,
    inputs: Vec<String>,
}

impl DymolaPlant {
    /// Translates and initializes the model at `start` (the `.mos` step).
    pub fn new(map: &PlantMap, start: f64) -> Result<Self, String> {
        let d = map
            .dymola
            .as_ref()
            .ok_or("the plant map has no [dymola] table (command, model, workdir)")?;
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
        let session = Session::start(config, start).map_err(|e| e.to_string())?;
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
