//! The building as a thermal network: every layer of every construction cut
//! into finite volumes (nodes with capacity), massless surface nodes on each
//! face, a zone air node and a massless radiative star node per zone, and
//! the couplings to the boundaries (ambient air, sky, undisturbed ground).

use crate::building::{Building, Construction};

/// A boundary temperature a node exchanges heat with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Boundary {
    /// The outdoor air.
    Ambient,
    /// The sky, for long-wave exchange of outer surfaces.
    Sky,
    /// The undisturbed ground below the floors.
    Ground,
}

/// Which way an inside surface faces, for its natural-convection law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Facing {
    /// A wall: faces sideways.
    Wall,
    /// A floor: faces up into the zone.
    Floor,
    /// A ceiling: faces down into the zone.
    Ceiling,
}

/// An inside surface with temperature-dependent convection to its zone's air.
#[derive(Debug, Clone, PartialEq)]
pub struct Convection {
    /// The surface node.
    pub surface: usize,
    /// The zone's air node.
    pub air: usize,
    /// Its area, m2.
    pub area: f64,
    /// Which way it faces.
    pub facing: Facing,
}

/// An opaque outer surface that absorbs sun.
#[derive(Debug, Clone, PartialEq)]
pub struct Sunlit {
    /// The outer surface node the sun heats.
    pub node: usize,
    /// Absorptance times net area, m2.
    pub absorbing_area: f64,
    /// Degrees from horizontal.
    pub tilt: f64,
    /// Degrees clockwise from north.
    pub azimuth: f64,
}

/// A window's solar gain into a zone, spread over the zone's inside surfaces.
#[derive(Debug, Clone, PartialEq)]
pub struct Glazing {
    /// g-value times glass area (frame excluded), m2.
    pub effective_area: f64,
    /// Degrees from horizontal.
    pub tilt: f64,
    /// Degrees clockwise from north.
    pub azimuth: f64,
    /// `(inside surface node, share)`, shares adding up to 1.
    pub targets: Vec<(usize, f64)>,
}

/// A zone's two nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneNodes {
    /// The air node (the zone's temperature).
    pub air: usize,
    /// The radiative star node linking its inside surfaces.
    pub star: usize,
}

/// The thermal network: nodes, their capacities and couplings, and what the sun and the air do to them.
#[derive(Debug, Clone, Default)]
pub struct Network {
    /// Each node's name, for the states of `fsid emulator info`.
    pub names: Vec<String>,
    /// J/K; zero for massless surface and star nodes.
    pub capacity: Vec<f64>,
    /// `(a, b, W/K)`.
    pub links: Vec<(usize, usize, f64)>,
    /// `(node, boundary, W/K)`.
    pub boundaries: Vec<(usize, Boundary, f64)>,
    /// The inside surfaces' convection to their zone's air.
    pub convection: Vec<Convection>,
    /// The outer surfaces the sun heats.
    pub sunlit: Vec<Sunlit>,
    /// The windows' solar gains.
    pub glazing: Vec<Glazing>,
    /// Each zone's air and star nodes.
    pub zones: Vec<ZoneNodes>,
    /// The building's heat-loss coefficient from its constructions, W/K.
    pub ua: f64,
}

/// Long-wave exchange linearised about 278 K outside and 293 K inside, W/(m2 K) per unit emissivity.
fn radiative(t_kelvin: f64) -> f64 {
    4.0 * weather::SIGMA * t_kelvin.powi(3)
}

/// The soil under ground floors: a sandy-clay ground (ISO 13370's default class).
const SOIL: (f64, f64, f64) = (2.0, 2000.0, 1000.0);
/// Air: density kg/m3 times specific heat J/(kg K).
const AIR_RHO_C: f64 = 1.2 * 1005.0;
/// Nominal inside convection, W/(m2 K), in the constant matrix; the rest is a correction.
pub const NOMINAL_CONVECTION: f64 = 2.5;
/// Surface resistances for the UA value (ISO 6946), m2 K/W.
const RSI: f64 = 0.13;
const RSE: f64 = 0.04;

impl Network {
    fn node(&mut self, name: String, capacity: f64) -> usize {
        self.names.push(name);
        self.capacity.push(capacity);
        self.names.len() - 1
    }

    fn link(&mut self, a: usize, b: usize, g: f64) {
        self.links.push((a, b, g));
    }

    /// The layers as a chain of cells between two new massless face nodes: `(outside face, inside face)`.
    fn slab(
        &mut self,
        b: &Building,
        name: &str,
        layers: &[(f64, f64, f64, f64)],
        area: f64,
    ) -> (usize, usize) {
        let first = self.node(format!("{name}.face0"), 0.0);
        let mut prev = first;
        let mut prev_half = 0.0; // resistance from `prev` to its cell boundary, K/W
        let mut count = 0;
        for &(k, rho, c, d) in layers {
            let n = (d / b.defaults.cell).ceil().max(1.0) as usize;
            let dx = d / n as f64;
            for _ in 0..n {
                let cell = self.node(format!("{name}.cell{count}"), rho * c * dx * area);
                let half = dx / 2.0 / (k * area);
                self.link(prev, cell, 1.0 / (prev_half + half));
                prev = cell;
                prev_half = half;
                count += 1;
            }
        }
        let last = self.node(format!("{name}.face1"), 0.0);
        self.link(prev, last, 1.0 / prev_half);
        (first, last)
    }

    fn layers(b: &Building, c: &Construction) -> Vec<(f64, f64, f64, f64)> {
        c.layers
            .iter()
            .map(|l| {
                let m = &b.materials[&l.material];
                (m.conductivity, m.density, m.specific_heat, l.thickness)
            })
            .collect()
    }

    fn resistance(b: &Building, c: &Construction) -> f64 {
        c.layers
            .iter()
            .map(|l| l.thickness / b.materials[&l.material].conductivity)
            .sum()
    }

    /// An inside face: convection to the air, radiation to the star node.
    fn inside(&mut self, b: &Building, face: usize, zone: &ZoneNodes, area: f64, facing: Facing) {
        self.convection.push(Convection {
            surface: face,
            air: zone.air,
            area,
            facing,
        });
        self.link(face, zone.air, NOMINAL_CONVECTION * area);
        self.link(
            face,
            zone.star,
            b.defaults.emissivity * radiative(293.15) * area,
        );
    }

    /// The network of building `b`.
    pub fn build(b: &Building) -> Network {
        let mut net = Network::default();
        for z in &b.zones {
            let air = net.node(
                format!("{}.air", z.name),
                AIR_RHO_C * z.volume + b.defaults.furniture * z.floor_area,
            );
            let star = net.node(format!("{}.star", z.name), 0.0);
            let exchange = AIR_RHO_C * z.volume * (z.infiltration + z.ventilation) / 3600.0;
            if exchange > 0.0 {
                net.boundaries.push((air, Boundary::Ambient, exchange));
            }
            net.ua += exchange;
            net.zones.push(ZoneNodes { air, star });
        }
        let d = &b.defaults;
        for (i, s) in b.outer.iter().enumerate() {
            let zone = net.zones[b.zone_index(&s.zone)].clone();
            let glazed: f64 = s.windows.iter().map(|w| w.area).sum();
            let area = s.area - glazed;
            let c = &b.constructions[&s.construction];
            let (out, inn) = net.slab(b, &format!("outer{i}"), &Self::layers(b, c), area);
            let sky_view = (1.0 + s.tilt.to_radians().cos()) / 2.0;
            let hr = d.emissivity * radiative(278.15);
            net.boundaries.push((
                out,
                Boundary::Ambient,
                (d.outside_convection + hr * (1.0 - sky_view)) * area,
            ));
            net.boundaries
                .push((out, Boundary::Sky, hr * sky_view * area));
            net.sunlit.push(Sunlit {
                node: out,
                absorbing_area: d.absorptance * area,
                tilt: s.tilt,
                azimuth: s.azimuth,
            });
            let facing = if s.tilt < 45.0 {
                Facing::Ceiling
            } else {
                Facing::Wall
            };
            net.inside(b, inn, &zone, area, facing);
            net.ua += area / (RSI + Self::resistance(b, c) + RSE);
            for w in &s.windows {
                net.boundaries
                    .push((zone.air, Boundary::Ambient, w.u_value * w.area));
                net.ua += w.u_value * w.area;
                net.glazing.push(Glazing {
                    effective_area: w.g_value * (1.0 - w.frame) * w.area,
                    tilt: s.tilt,
                    azimuth: s.azimuth,
                    targets: Vec::new(),
                });
            }
        }
        for (i, g) in b.ground_floors.iter().enumerate() {
            let zone = net.zones[b.zone_index(&g.zone)].clone();
            let c = &b.constructions[&g.construction];
            let mut layers = vec![(SOIL.0, SOIL.1, SOIL.2, d.soil_depth)];
            layers.extend(Self::layers(b, c));
            let (deep, inn) = net.slab(b, &format!("ground{i}"), &layers, g.area);
            net.boundaries.push((deep, Boundary::Ground, 1e6 * g.area));
            net.inside(b, inn, &zone, g.area, Facing::Floor);
            net.ua += g.area / (RSI + Self::resistance(b, c) + d.soil_depth / SOIL.0);
        }
        for (i, p) in b.internal.iter().enumerate() {
            let za = net.zones[b.zone_index(&p.zones[0])].clone();
            let zb = net.zones[b.zone_index(&p.zones[1])].clone();
            let c = &b.constructions[&p.construction];
            let (fa, fb) = net.slab(b, &format!("internal{i}"), &Self::layers(b, c), p.area);
            net.inside(b, fa, &za, p.area, Facing::Wall);
            net.inside(b, fb, &zb, p.area, Facing::Wall);
        }
        net.aim_glazing(b);
        net
    }

    /// Each window's transmitted sun lands on its zone's inside surfaces, by area.
    fn aim_glazing(&mut self, b: &Building) {
        let mut k = 0;
        for s in &b.outer {
            let air = self.zones[b.zone_index(&s.zone)].air;
            let faces: Vec<(usize, f64)> = self
                .convection
                .iter()
                .filter(|c| c.air == air)
                .map(|c| (c.surface, c.area))
                .collect();
            let total: f64 = faces.iter().map(|f| f.1).sum();
            for _ in &s.windows {
                self.glazing[k].targets = faces.iter().map(|&(n, a)| (n, a / total)).collect();
                k += 1;
            }
        }
    }

    /// Nodes that store heat: the continuous states.
    pub fn n_states(&self) -> usize {
        self.capacity.iter().filter(|c| **c > 0.0).count()
    }
}

/// Natural convection on an inside surface, W/(m2 K), for a surface `dt`
/// warmer than the air (simplified Alamdari and Hammond 1983 correlations).
pub fn natural_convection(facing: Facing, dt: f64) -> f64 {
    let d = cube_root(dt.abs());
    let upward = match facing {
        Facing::Wall => return 1.31 * d,
        Facing::Floor => dt > 0.0,
        Facing::Ceiling => dt < 0.0,
    };
    if upward {
        1.52 * d
    } else {
        0.59 * d
    }
}

/// `x^(1/3)` for `x >= 0`, within an ulp of the correctly rounded root. The
/// standard library's (the libm crate's correctly rounded `cbrt`, with its
/// software `fma`) was a sixth of an emulator step: one per inside surface.
/// A first guess from the bits (the exponent divided by three, a few percent
/// off), two Halley steps (the error cubed each) and a Newton step, which
/// rounds the result: a correction of about 1e-12 added to it.
pub fn cube_root(x: f64) -> f64 {
    // Zero, NaN and the extremes (where y*y*y could overflow or underflow): std's.
    if !(1e-200..=1e200).contains(&x) {
        return x.cbrt();
    }
    // (exponent + 1023) / 3 + 1023 * 2 / 3, in the bits: 682 << 52 is two thirds of the bias.
    let mut y = f64::from_bits(x.to_bits() / 3 + (682 << 52));
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y - (y - x / (y * y)) / 3.0
}

#[cfg(test)]
mod tests {
    use super::cube_root;

    /// Within one ulp of the correctly rounded root (std's) from 1e-9 K to
    /// 1e6 K, and std's own answer at zero and beyond the fast range.
    #[test]
    fn the_cube_root_is_within_an_ulp() {
        let mut worst = 0u64;
        for k in 0..200_000 {
            let x = 10f64.powf(-9.0 + 15.0 * k as f64 / 200_000.0);
            let (ours, exact) = (cube_root(x), x.cbrt());
            worst = worst.max(ours.to_bits().abs_diff(exact.to_bits()));
        }
        assert!(worst <= 1, "{worst} ulp");
        for x in [0.0, 1e-300, 1e300, f64::INFINITY] {
            assert_eq!(cube_root(x), x.cbrt());
        }
        assert!(cube_root(f64::NAN).is_nan());
    }
}
