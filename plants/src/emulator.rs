//! fsid's own emulator (the `emulator` crate), in process.

use emulator::{Building, Emulator};
use fsid_base::signals::Kind;
use weather::Weather;

use closed_loop::plant::{Plant, PlantError};

/// fsid's emulator as the plant, in process.
pub struct EmulatorPlant {
    /// The emulator it advances (its clock is the plant's).
    pub emulator: Emulator,
    outputs: Vec<String>,
    inputs: Vec<String>,
}

impl EmulatorPlant {
    /// The house at time `start` (s of the weather's year), every node at `initial` degC.
    pub fn new(building: Building, weather: Weather, start: f64, initial: f64) -> Self {
        let outputs = building
            .zones
            .iter()
            .map(|z| Kind::Temperature.of(&z.name))
            .collect();
        let inputs = building
            .zones
            .iter()
            .map(|z| Kind::Heat.of(&z.name))
            .collect();
        Self {
            emulator: Emulator::new(building, weather, start, initial),
            outputs,
            inputs,
        }
    }
}

impl Plant for EmulatorPlant {
    fn outputs(&self) -> &[String] {
        &self.outputs
    }

    fn inputs(&self) -> &[String] {
        &self.inputs
    }

    fn time(&self) -> f64 {
        self.emulator.time
    }

    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        Ok(self.emulator.zone_temperatures())
    }

    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        self.emulator
            .advance(interval, inputs)
            .map_err(|e| PlantError(e.to_string()))
    }
}

/// The emulator's house on its weather: where `mpc::deploy` (through `closed_loop::plant::PlantSource`) gets its plants.
pub struct EmulatorSource {
    /// The house.
    pub building: Building,
    /// The weather it runs on.
    pub weather: Weather,
}

impl closed_loop::plant::PlantSource for EmulatorSource {
    fn make(
        &self,
        start: f64,
        initial: f64,
    ) -> Result<Box<dyn Plant>, closed_loop::plant::PlantFailure> {
        Ok(Box::new(EmulatorPlant::new(
            self.building.clone(),
            self.weather.clone(),
            start,
            initial,
        )))
    }
}
