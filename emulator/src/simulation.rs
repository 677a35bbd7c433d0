//! Time integration of the network: implicit (backward) Euler on every node,
//! steps of at most 60 s, so that the stiff surface and air nodes are stable
//! at any step. The matrix `C/dt + G` is constant, symmetric positive definite
//! and factorised once per step length (a sparse LDLᵀ, [`crate::ldl`]: the
//! network has a few links per node); the
//! temperature-dependent part of the inside convection enters as a
//! correction evaluated at the start of each step, equal and opposite on
//! surface and air, so the energy balance still closes exactly.

use std::collections::HashMap;

use weather::solar::{self, Sky, SkyState};
use weather::{Sample, Weather};

use crate::building::Building;
use crate::ldl::Ldl;
use crate::network::{natural_convection, Boundary, Network, NOMINAL_CONVECTION};

/// Internal step, s.
pub const MAX_STEP: f64 = 60.0;

/// Heat that crossed the building's boundary, J, since the start.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyLog {
    /// Heaters, internal gains and absorbed sun.
    pub heat_in: f64,
    /// To ambient air, sky and ground (negative when they heat the building).
    pub heat_out: f64,
}

/// The building's network integrated on its weather: the plant fsid identifies and controls.
pub struct Emulator {
    /// The building it simulates.
    pub building: Building,
    /// Its thermal network.
    pub network: Network,
    weather: Weather,
    /// The year the sun is computed for (weather time is within a typical year).
    year: i32,
    /// Seconds since 1 January 00:00, local standard time of the weather file.
    pub time: f64,
    /// Every node's temperature, degC.
    pub state: Vec<f64>,
    /// Per step length (its bits): the factors of `C/dt + G`, and `C/dt`.
    factors: HashMap<u64, (Ldl, Vec<f64>)>,
    /// The energy that went in and out so far.
    pub energy: EnergyLog,
    /// A step's right-hand side and heat sources, kept to step without allocating.
    rhs: Vec<f64>,
    sources: Vec<(usize, f64)>,
}

/// A step the emulator cannot take.
#[derive(Debug, thiserror::Error)]
pub enum EmulatorError {
    /// The network's matrix has no LDLᵀ (a network without capacity or coupling).
    #[error("the network's matrix could not be factorised: {0}")]
    Factorisation(String),
}

impl Emulator {
    /// The building at time `start` (s since 1 January), every node at `initial` degC.
    pub fn new(building: Building, weather: Weather, start: f64, initial: f64) -> Emulator {
        let network = Network::build(&building);
        let n = network.capacity.len();
        Emulator {
            building,
            network,
            weather,
            year: 2021,
            time: start,
            state: vec![initial; n],
            factors: HashMap::new(),
            energy: EnergyLog::default(),
            rhs: Vec::with_capacity(n),
            sources: Vec::new(),
        }
    }

    /// The air temperature of every zone, degC, in the building's zone order.
    pub fn zone_temperatures(&self) -> Vec<f64> {
        self.network
            .zones
            .iter()
            .map(|z| self.state[z.air])
            .collect()
    }

    /// Heat stored relative to all nodes at 0 degC, J.
    pub fn stored_heat(&self) -> f64 {
        self.network
            .capacity
            .iter()
            .zip(&self.state)
            .map(|(c, t)| c * t)
            .sum()
    }

    /// Advance by `interval` seconds with heater powers `heat` (W per zone) held.
    pub fn advance(&mut self, interval: f64, heat: &[f64]) -> Result<(), EmulatorError> {
        assert_eq!(
            heat.len(),
            self.network.zones.len(),
            "one heater power per zone"
        );
        let steps = (interval / MAX_STEP).ceil().max(1.0) as usize;
        let dt = interval / steps as f64;
        for _ in 0..steps {
            self.step(dt, heat)?;
        }
        Ok(())
    }

    fn step(&mut self, dt: f64, heat: &[f64]) -> Result<(), EmulatorError> {
        let t = self.time + dt;
        let w = self.weather.at(t);
        let ground = self.building.defaults.ground_temperature;
        let boundary = |b: Boundary| match b {
            Boundary::Ambient => w.dry_bulb,
            Boundary::Sky => w.sky_temperature,
            Boundary::Ground => ground,
        };
        let key = dt.to_bits();
        if !self.factors.contains_key(&key) {
            let ldl = self.factorise(dt)?;
            // The same quotient the matrix has: a division per node and step was a quarter of the step's own work.
            let capacity_dt = self.network.capacity.iter().map(|c| c / dt).collect();
            self.factors.insert(key, (ldl, capacity_dt));
        }
        let mut sources = std::mem::take(&mut self.sources);
        self.sources_into(t, &w, heat, &mut sources);
        let (ldl, capacity_dt) = self.factors.get_mut(&key).expect("factorised above");
        let net = &self.network;
        let rhs = &mut self.rhs;
        rhs.clear();
        rhs.extend(capacity_dt.iter().zip(&self.state).map(|(c, x)| c * x));
        for &(i, b, g) in &net.boundaries {
            rhs[i] += g * boundary(b);
        }
        for &(i, q) in &sources {
            rhs[i] += q;
        }
        // The nonlinear part of the inside convection, at the start of the step.
        for c in &net.convection {
            let dtemp = self.state[c.surface] - self.state[c.air];
            let dh = natural_convection(c.facing, dtemp) - NOMINAL_CONVECTION;
            let q = dh * c.area * dtemp;
            rhs[c.surface] -= q;
            rhs[c.air] += q;
        }
        ldl.solve_in_place(rhs);
        let out: f64 = net
            .boundaries
            .iter()
            .map(|&(i, b, g)| g * (rhs[i] - boundary(b)))
            .sum();
        self.energy.heat_out += out * dt;
        self.energy.heat_in += sources.iter().map(|s| s.1).sum::<f64>() * dt;
        self.state.copy_from_slice(rhs);
        self.sources = sources;
        self.time = t;
        Ok(())
    }

    /// `C/dt + G` with every boundary conductance on the diagonal.
    fn factorise(&self, dt: f64) -> Result<Ldl, EmulatorError> {
        let net = &self.network;
        let mut diag: Vec<f64> = net.capacity.iter().map(|c| c / dt).collect();
        let mut entries = Vec::with_capacity(diag.len() + net.links.len());
        for &(a, b, g) in &net.links {
            diag[a] += g;
            diag[b] += g;
            entries.push((a, b, -g));
        }
        for &(i, _, g) in &net.boundaries {
            diag[i] += g;
        }
        entries.extend(diag.iter().enumerate().map(|(i, &d)| (i, i, d)));
        Ldl::factorise(diag.len(), &entries)
            .map_err(|e| EmulatorError::Factorisation(e.to_string()))
    }

    /// Heat into nodes at time `t`: heaters, internal gains, absorbed and transmitted sun.
    fn sources_into(&self, t: f64, w: &Sample, heat: &[f64], q: &mut Vec<(usize, f64)>) {
        let b = &self.building;
        let net = &self.network;
        q.clear();
        for (i, (zone, (nodes, &p))) in b.zones.iter().zip(net.zones.iter().zip(heat)).enumerate() {
            let conv = b.defaults.heater_convective;
            q.push((nodes.air, conv * p));
            q.push((nodes.star, (1.0 - conv) * p));
            if zone.gains.is_some() {
                let g = b.internal_gains(i, t);
                q.push((nodes.air, b.defaults.gains_convective * g));
                q.push((nodes.star, (1.0 - b.defaults.gains_convective) * g));
            }
        }
        if w.ghi <= 0.0 && w.dni <= 0.0 {
            return;
        }
        let loc = &self.weather.location;
        let unix = solar::unix_time(self.year, t, loc.time_zone);
        let sky = SkyState {
            sun: solar::position(unix, loc.latitude, loc.longitude),
            dni: w.dni,
            ghi: w.ghi,
            dhi: w.dhi,
            dni_extra: solar::extraterrestrial((t / 86_400.0).floor() + 1.0),
            albedo: b.defaults.albedo,
        };
        // Surfaces share few orientations: the sun on each is computed once.
        let mut seen: Vec<(f64, f64, solar::Irradiance)> = Vec::new();
        let mut on = |tilt: f64, azimuth: f64| {
            if let Some(&(_, _, i)) = seen.iter().find(|(t, a, _)| *t == tilt && *a == azimuth) {
                return i;
            }
            let i = solar::on_surface(&sky, tilt, azimuth, Sky::Perez);
            seen.push((tilt, azimuth, i));
            i
        };
        for s in &net.sunlit {
            let i = on(s.tilt, s.azimuth);
            q.push((s.node, s.absorbing_area * i.total()));
        }
        for g in &net.glazing {
            let i = on(g.tilt, g.azimuth);
            let cos = solar::cos_incidence(sky.sun, g.tilt, g.azimuth);
            let transmitted = g.effective_area
                * (i.beam * incidence_modifier(cos)
                    + DIFFUSE_MODIFIER * (i.sky_diffuse + i.ground_diffuse));
            for &(node, share) in &g.targets {
                q.push((node, share * transmitted));
            }
        }
    }
}

/// Transmission relative to normal incidence for diffuse light.
const DIFFUSE_MODIFIER: f64 = 0.9;

/// ASHRAE's incidence angle modifier `1 - b0 (1/cos - 1)`, `b0 = 0.1`, for the beam.
fn incidence_modifier(cos: f64) -> f64 {
    if cos <= 0.0 {
        0.0
    } else {
        (1.0 - 0.1 * (1.0 / cos - 1.0)).max(0.0)
    }
}
#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    /// The default house's `C/dt + G`, factorised and solved: `A x` gives the
    /// right-hand side back (each row's sum as the scale).
    #[test]
    fn the_house_matrix_is_solved_to_rounding() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let building = Building::read(&root.join("datasets/house.toml")).unwrap();
        let weather = Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap();
        let e = Emulator::new(building, weather, 0.0, 20.0);
        let dt = 60.0;
        let net = &e.network;
        let n = net.capacity.len();
        let mut ldl = e.factorise(dt).unwrap();
        let b: Vec<f64> = (0..n).map(|i| 1e3 * (i as f64 * 0.71).sin()).collect();
        let mut x = b.clone();
        ldl.solve_in_place(&mut x);
        let mut ax: Vec<f64> = (0..n).map(|i| net.capacity[i] / dt * x[i]).collect();
        let mut scale: Vec<f64> = (0..n)
            .map(|i| (net.capacity[i] / dt * x[i]).abs())
            .collect();
        for &(a, c, g) in &net.links {
            ax[a] += g * (x[a] - x[c]);
            ax[c] += g * (x[c] - x[a]);
            scale[a] += g * (x[a].abs() + x[c].abs());
            scale[c] += g * (x[a].abs() + x[c].abs());
        }
        for &(i, _, g) in &net.boundaries {
            ax[i] += g * x[i];
            scale[i] += (g * x[i]).abs();
        }
        for i in 0..n {
            assert!(
                (ax[i] - b[i]).abs() <= 1e-12 * scale[i].max(1.0),
                "row {i}: {} against {}",
                ax[i],
                b[i]
            );
        }
    }
}
