//! An FMI 2.0 FMU as the plant, through fsid's importer (co-simulation, or
//! model exchange integrated by fsid). A plant map (TOML) names which FMU
//! variable is each fsid signal:
//!
//! ```toml
//! floor_area = 140.0          # m2, for the KPIs per floor area
//! zone_areas = { living = 40.0, hall = 100.0 }  # optional, m2: how excite splits its heat
//! interface = "model-exchange" # optional; default co-simulation where the FMU has it
//! in_process = true           # optional; default false: the FMU runs in a worker process
//! [outputs]                   # fsid name = FMU variable (unit K or degC)
//! T_living = "living.TAir"
//! [inputs]                    # fsid name = FMU variable (W)
//! Q_living = "living.QHeat"
//! [parameters]                # FMU variable = value, set before initialization
//! "T_start" = 293.15
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use fmi::{Fmu, Isolation, Kind, Simulator, VariableType};
use serde::Deserialize;

use crate::plant::{Plant, PlantError};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantMap {
    pub floor_area: f64,
    /// Floor area per zone, m2; without it `excite` splits its heat equally.
    #[serde(default)]
    pub zone_areas: BTreeMap<String, f64>,
    #[serde(default)]
    pub interface: Option<MapInterface>,
    /// Run the FMU inside fsid: faster, but a crash in it ends fsid.
    #[serde(default)]
    pub in_process: bool,
    pub outputs: BTreeMap<String, String>,
    pub inputs: BTreeMap<String, String>,
    #[serde(default)]
    pub parameters: BTreeMap<String, f64>,
    /// For a Dymola plant: how to run Dymola ([`crate::plants::dymola`]).
    #[serde(default)]
    pub dymola: Option<crate::plants::dymola::DymolaSection>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapInterface {
    CoSimulation,
    ModelExchange,
}

impl PlantMap {
    pub fn read(path: &Path) -> Result<Self, String> {
        let file = path.display();
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("{file}: cannot read ({e})"))?;
        let map: PlantMap =
            toml::from_str(&text).map_err(|e| format!("{file}: {}", e.message()))?;
        if map.floor_area.is_nan() || map.floor_area <= 0.0 {
            return Err(format!(
                "{file}: floor_area = {}: expected the heated floor area in m2",
                map.floor_area
            ));
        }
        if let Some((zone, a)) = map
            .zone_areas
            .iter()
            .find(|(_, a)| a.is_nan() || **a <= 0.0)
        {
            return Err(format!(
                "{file}: zone_areas.{zone} = {a}: expected a floor area in m2"
            ));
        }
        let sum: f64 = map.zone_areas.values().sum();
        if !map.zone_areas.is_empty() && (sum - map.floor_area).abs() > 0.01 * map.floor_area {
            return Err(format!(
                "{file}: zone_areas add up to {sum} m2, floor_area is {}: expected the same total",
                map.floor_area
            ));
        }
        if map.outputs.is_empty() || map.inputs.is_empty() {
            return Err(format!("{file}: expected [outputs] (T_<zone> = FMU variable) and [inputs] (Q_<zone> = FMU variable)"));
        }
        Ok(map)
    }
}

pub struct FmuPlant {
    instance: Box<dyn Simulator>,
    outputs: Vec<String>,
    inputs: Vec<String>,
    output_refs: Vec<u32>,
    input_refs: Vec<u32>,
    /// Added to each output to give degC (-273.15 for kelvin).
    offsets: Vec<f64>,
    // After the instance: the unpacked folder outlives it.
    _fmu: Fmu,
}

impl FmuPlant {
    /// Opens the FMU, sets the map's parameters and initializes it at `start`.
    pub fn new(
        path: &Path,
        map: &PlantMap,
        start: f64,
        isolation: &Isolation,
    ) -> Result<Self, String> {
        let fmu = Fmu::open(path).map_err(|e| e.to_string())?;
        let file = path.display().to_string();
        let real = |name: &str, role: &str| -> Result<(u32, Option<String>), String> {
            let v = fmu
                .description
                .variable(name)
                .ok_or_else(|| format!("{file}: no variable `{name}` ({role} in the plant map)"))?;
            if v.kind != VariableType::Real {
                return Err(format!(
                    "{file}: `{name}` is not a Real ({role} in the plant map)"
                ));
            }
            Ok((v.value_reference, v.unit.clone()))
        };
        let (mut output_refs, mut offsets) = (vec![], vec![]);
        for (ours, theirs) in &map.outputs {
            let (r, unit) = real(theirs, ours)?;
            output_refs.push(r);
            offsets.push(match unit.as_deref() {
                Some("K") => -273.15,
                Some("degC") | None => 0.0,
                Some(u) => {
                    return Err(format!(
                        "{file}: `{theirs}` is in {u}: expected K or degC for {ours}"
                    ))
                }
            });
        }
        let input_refs = map
            .inputs
            .iter()
            .map(|(ours, theirs)| real(theirs, ours).map(|r| r.0))
            .collect::<Result<_, _>>()?;
        let kind = map.interface.map(|i| match i {
            MapInterface::CoSimulation => Kind::CoSimulation,
            MapInterface::ModelExchange => Kind::ModelExchange,
        });
        let mut instance =
            fmi::start(&fmu, kind, "fsid", isolation).map_err(|e| format!("{file}: {e}"))?;
        for (name, value) in &map.parameters {
            let (r, _) = real(name, "a parameter")?;
            instance
                .set_real(&[r], &[*value])
                .map_err(|e| format!("{file}: {name}: {e}"))?;
        }
        instance
            .enter_initialization(start, None, None)
            .map_err(|e| format!("{file}: {e}"))?;
        instance
            .exit_initialization()
            .map_err(|e| format!("{file}: {e}"))?;
        Ok(Self {
            instance,
            outputs: map.outputs.keys().cloned().collect(),
            inputs: map.inputs.keys().cloned().collect(),
            output_refs,
            input_refs,
            offsets,
            _fmu: fmu,
        })
    }
}

impl Plant for FmuPlant {
    fn outputs(&self) -> &[String] {
        &self.outputs
    }

    fn inputs(&self) -> &[String] {
        &self.inputs
    }

    fn time(&self) -> f64 {
        self.instance.time()
    }

    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        let mut y = vec![0.0; self.output_refs.len()];
        self.instance
            .get_real(&self.output_refs, &mut y)
            .map_err(|e| PlantError(e.to_string()))?;
        Ok(y.iter().zip(&self.offsets).map(|(v, o)| v + o).collect())
    }

    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        self.instance
            .set_real(&self.input_refs, inputs)
            .map_err(|e| PlantError(e.to_string()))?;
        self.instance
            .do_step(interval)
            .map_err(|e| PlantError(e.to_string()))
    }
}
