//! The co-simulation interface: the FMU integrates itself, `fmi2DoStep`.

use crate::ffi;
use crate::instance::{symbol, Instance, Kind};
use crate::{FmiError, Fmu, Simulator};

/// An FMU instantiated for co-simulation: it integrates itself between communication points.
pub struct CoSimulation {
    instance: Instance,
    do_step: ffi::DoStep,
    time: f64,
}

impl CoSimulation {
    /// Loads the binary and instantiates the FMU's co-simulation interface.
    pub fn new(fmu: &Fmu, instance_name: &str) -> Result<Self, FmiError> {
        let instance = Instance::new(fmu, Kind::CoSimulation, instance_name)?;
        let file = fmu.path.display().to_string();
        let do_step = symbol(&instance.library, &file, "fmi2DoStep")?;
        Ok(Self {
            instance,
            do_step,
            time: 0.0,
        })
    }
}

impl Simulator for CoSimulation {
    crate::values_through_instance!();

    fn time(&self) -> f64 {
        self.time
    }

    fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
        tolerance: Option<f64>,
    ) -> Result<(), FmiError> {
        self.instance.enter_initialization(start, stop, tolerance)?;
        self.time = start;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.instance.exit_initialization()
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmiError> {
        self.instance.alive()?;
        // SAFETY: the component is live (not freed, no fmi2Fatal: `alive`)
        // and fmi2DoStep takes it and three plain values.
        let s = unsafe { (self.do_step)(self.instance.component, t, h, 1) };
        self.instance.check("fmi2DoStep", s)?;
        self.time = t + h;
        Ok(())
    }
}
