//! The controller: measured outputs in, plant inputs out, once per step.

/// A failure the loop cannot go on from (a controller that can fall back does so itself).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the controller: {0}")]
pub struct ControllerError(pub String);

/// A controller of the closed loop (the MPC, a thermostat).
pub trait Controller {
    /// The plant inputs over the interval from `t`, given the measurements
    /// (both in the plant's order).
    fn control(&mut self, t: f64, measured: &[f64]) -> Result<Vec<f64>, ControllerError>;
    /// The names of the signals it records at each step.
    fn signal_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// The values of those signals at the last step, appended to `out`.
    fn signals(&self, _out: &mut Vec<f64>) {}
    /// Steps at which it could not do its job and fell back.
    fn fallbacks(&self) -> usize {
        0
    }
    /// A reading between decisions (the plant's outputs at `t`), for a
    /// controller that listens more often than it acts.
    fn measure(&mut self, _t: f64, _measured: &[f64]) {}
    /// What the plant applied per input over the interval that ends at the
    /// next reading or decision (its mean), where the plant reports it and it
    /// is not what the controller handed it (heat under a setpoint); the
    /// loop tells it before that reading.
    fn applied(&mut self, _inputs: &[f64]) {}
}
