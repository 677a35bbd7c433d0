//! The plant: the building the loop controls, an emulator or a real one,
//! behind one trait. Measurement noise is not the plant's business: the
//! simulation adds it, so that every plant is measured the same way.

use std::error::Error;

/// A failure of the plant: the loop stops and keeps what it had.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the plant: {0}")]
pub struct PlantError(pub String);

/// The building the loop controls.
pub trait Plant {
    /// The outputs' names: zone temperatures `T_<zone>`, degC.
    fn outputs(&self) -> &[String];
    /// The inputs' names: heat per zone `Q_<zone>`, W.
    fn inputs(&self) -> &[String];
    /// The plant's clock, s.
    fn time(&self) -> f64;
    /// The outputs now, noise-free where the plant knows them.
    fn read(&mut self) -> Result<Vec<f64>, PlantError>;
    /// Applies `inputs` (in the order of [`Plant::inputs`]) for `interval` seconds.
    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError>;
    /// The plant's own account of the run, where it keeps one (a BOPTEST
    /// test case's KPIs, as BOPTEST computes them), written beside fsid's.
    fn own_kpis(&self) -> Result<Option<serde_json::Value>, PlantError> {
        Ok(None)
    }
    /// The heat each input delivered over the last advance, W, where it is
    /// not the input itself (a plant that takes setpoints); the KPIs count it.
    fn delivered(&self) -> Option<Vec<f64>> {
        None
    }
    /// Whether the inputs are air temperature setpoints, degC, the plant's
    /// own controller delivering the heat ([`Plant::delivered`]) rather than
    /// heat, W. The record then names them `Tset_<zone>` and keeps the
    /// delivered heat as `Q_<zone>`.
    fn takes_setpoints(&self) -> bool {
        false
    }
    /// The plant's own step, s, where it moves only in whole ones (an
    /// EnergyPlus model's zone timestep): the loop's substeps and the
    /// thermostats' decisions are then that step. None: any interval.
    fn timestep(&self) -> Option<f64> {
        None
    }
    /// Energy the plant tallies itself since it was made, kWh by name,
    /// where it keeps such (an EnergyPlus model's meters: the final energy
    /// by carrier, `Heating:NaturalGas`); the KPIs report each over the run.
    fn energy_tallies(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
    /// The setpoints the plant's own controls held over the last advance,
    /// degC, where it runs under them and ignores the inputs it is handed
    /// (the untouched building, setpoint mode's baseline): the record keeps
    /// these, not the ignored inputs.
    fn own_setpoints(&self) -> Option<Vec<f64>> {
        None
    }
}

/// Why a plant could not be made (the caller's own error, kept as it said it).
pub type PlantFailure = Box<dyn Error + Send + Sync>;

/// Where the plants of a deployment come from: one for each loop.
pub trait PlantSource {
    /// The plant at `start` (s), its states at `initial` degC where it has such.
    fn make(&self, start: f64, initial: f64) -> Result<Box<dyn Plant>, PlantFailure>;

    /// The plant at `start` already warmed up over `warm_up` s by itself
    /// (a BOPTEST test case under its own baseline); `None`: warm it up
    /// under the thermostat.
    fn warmed_up_by_itself(
        &self,
        _start: f64,
        _warm_up: f64,
    ) -> Result<Option<Box<dyn Plant>>, PlantFailure> {
        Ok(None)
    }

    /// The plant at `start` under its own controls (the untouched building,
    /// warmed up by itself), where it has them: setpoint mode's baseline.
    /// `None`: it has no controls of its own.
    fn own_controls(&self, _start: f64) -> Result<Option<Box<dyn Plant>>, PlantFailure> {
        Ok(None)
    }
}

/// A plant chosen at run time.
impl Plant for Box<dyn Plant> {
    fn outputs(&self) -> &[String] {
        (**self).outputs()
    }
    fn inputs(&self) -> &[String] {
        (**self).inputs()
    }
    fn time(&self) -> f64 {
        (**self).time()
    }
    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        (**self).read()
    }
    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        (**self).advance(interval, inputs)
    }
    fn own_kpis(&self) -> Result<Option<serde_json::Value>, PlantError> {
        (**self).own_kpis()
    }
    fn delivered(&self) -> Option<Vec<f64>> {
        (**self).delivered()
    }
    fn takes_setpoints(&self) -> bool {
        (**self).takes_setpoints()
    }
    fn timestep(&self) -> Option<f64> {
        (**self).timestep()
    }
    fn energy_tallies(&self) -> Vec<(String, f64)> {
        (**self).energy_tallies()
    }
    fn own_setpoints(&self) -> Option<Vec<f64>> {
        (**self).own_setpoints()
    }
}
