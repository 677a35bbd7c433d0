//! The sun: its position from time and place (NOAA's solar calculator, after
//! Meeus' Astronomical Algorithms: within 0.01 degrees of NREL's SPA for
//! dates near 2000), the angle of incidence on a surface, and the irradiance
//! on tilted surfaces from DNI, DHI and GHI with an isotropic or a Perez
//! (1990) sky. Angles in degrees; azimuths clockwise from north (180 = south);
//! tilt 0 faces up, 90 is a wall.

/// Where the sun stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunPosition {
    /// Degrees from the vertical, not corrected for refraction.
    pub zenith: f64,
    /// Degrees clockwise from north.
    pub azimuth: f64,
}

/// The sun at `unix` seconds (UTC) seen from `latitude` N, `longitude` E.
pub fn position(unix: f64, latitude: f64, longitude: f64) -> SunPosition {
    let jd = unix / 86_400.0 + 2_440_587.5;
    let jc = (jd - 2_451_545.0) / 36_525.0;
    let l0 = (280.46646 + jc * (36_000.769_83 + jc * 0.000_303_2)).rem_euclid(360.0);
    let m = 357.52911 + jc * (35_999.050_29 - 0.000_153_7 * jc);
    let e = 0.016_708_634 - jc * (0.000_042_037 + 0.000_000_126_7 * jc);
    let (mr, l0r) = (m.to_radians(), l0.to_radians());
    let centre = mr.sin() * (1.914602 - jc * (0.004817 + 0.000014 * jc))
        + (2.0 * mr).sin() * (0.019993 - 0.000101 * jc)
        + (3.0 * mr).sin() * 0.000289;
    let omega = (125.04 - 1934.136 * jc).to_radians();
    let apparent = (l0 + centre - 0.00569 - 0.00478 * omega.sin()).to_radians();
    let mean_obliquity =
        23.0 + (26.0 + (21.448 - jc * (46.815 + jc * (0.00059 - jc * 0.001813))) / 60.0) / 60.0;
    let obliquity = (mean_obliquity + 0.00256 * omega.cos()).to_radians();
    let declination = (obliquity.sin() * apparent.sin()).asin();
    let y = (obliquity / 2.0).tan().powi(2);
    let equation_of_time = 4.0
        * (y * (2.0 * l0r).sin() - 2.0 * e * mr.sin() + 4.0 * e * y * mr.sin() * (2.0 * l0r).cos()
            - 0.5 * y * y * (4.0 * l0r).sin()
            - 1.25 * e * e * (2.0 * mr).sin())
        .to_degrees();
    let minutes_utc = (unix / 60.0).rem_euclid(1440.0);
    let true_solar = (minutes_utc + equation_of_time + 4.0 * longitude).rem_euclid(1440.0);
    let hour_angle = (true_solar / 4.0 - 180.0).to_radians();
    let lat = latitude.to_radians();
    let cos_zenith = (lat.sin() * declination.sin()
        + lat.cos() * declination.cos() * hour_angle.cos())
    .clamp(-1.0, 1.0);
    let zenith = cos_zenith.acos();
    let cos_az = ((lat.sin() * cos_zenith - declination.sin()) / (lat.cos() * zenith.sin()))
        .clamp(-1.0, 1.0);
    let a = cos_az.acos().to_degrees();
    let azimuth = if hour_angle > 0.0 {
        (a + 180.0).rem_euclid(360.0)
    } else {
        (540.0 - a).rem_euclid(360.0)
    };
    SunPosition {
        zenith: zenith.to_degrees(),
        azimuth,
    }
}

/// Unix seconds (UTC) of `t` seconds after 1 January 00:00 of `year` in a
/// standard time `time_zone` hours ahead of UTC: weather time made absolute.
pub fn unix_time(year: i32, t: f64, time_zone: f64) -> f64 {
    days_from_civil(year as i64, 1, 1) as f64 * 86_400.0 + t - time_zone * 3600.0
}

/// Days from 1970-01-01 to a Gregorian date (H. Hinnant's `days_from_civil`).
fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = if y >= 0 { y } else { y - 399 } / 400;
    let yoe = y - era * 400;
    let doy = (153 * ((month + 9) % 12) + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The cosine of the angle between the sun and the normal of a surface.
pub fn cos_incidence(sun: SunPosition, tilt: f64, surface_azimuth: f64) -> f64 {
    let (z, t) = (sun.zenith.to_radians(), tilt.to_radians());
    z.cos() * t.cos() + z.sin() * t.sin() * (sun.azimuth - surface_azimuth).to_radians().cos()
}

/// Extraterrestrial normal irradiance on `day_of_year` (Spencer 1971), W/m2.
pub fn extraterrestrial(day_of_year: f64) -> f64 {
    let b = std::f64::consts::TAU * (day_of_year - 1.0) / 365.0;
    1366.1
        * (1.00011
            + 0.034221 * b.cos()
            + 0.00128 * b.sin()
            + 0.000719 * (2.0 * b).cos()
            + 0.000077 * (2.0 * b).sin())
}

/// Relative air mass at a zenith angle (Kasten and Young 1989).
pub fn air_mass(zenith: f64) -> f64 {
    if zenith >= 90.0 {
        return f64::NAN;
    }
    1.0 / (zenith.to_radians().cos() + 0.50572 * (96.07995 - zenith).powf(-1.6364))
}

/// The sky's diffuse radiance model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sky {
    /// Uniform diffuse radiance (Liu and Jordan).
    Isotropic,
    /// Perez et al. (1990), circumsolar and horizon brightening, all-sites coefficients.
    Perez,
}

/// What the sky and the sun give a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Irradiance {
    /// Direct (beam) irradiance on the surface, W/m2.
    pub beam: f64,
    /// Diffuse irradiance from the sky on the surface, W/m2.
    pub sky_diffuse: f64,
    /// Irradiance reflected by the ground onto the surface, W/m2.
    pub ground_diffuse: f64,
}

impl Irradiance {
    /// The sum of the three, W/m2.
    pub fn total(&self) -> f64 {
        self.beam + self.sky_diffuse + self.ground_diffuse
    }
}

/// Horizontal and normal irradiance at one instant, with what the Perez sky needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyState {
    /// Where the sun is.
    pub sun: SunPosition,
    /// Direct normal irradiance, W/m2.
    pub dni: f64,
    /// Global horizontal irradiance, W/m2.
    pub ghi: f64,
    /// Diffuse horizontal irradiance, W/m2.
    pub dhi: f64,
    /// Extraterrestrial normal irradiance, W/m2 ([`extraterrestrial`]).
    pub dni_extra: f64,
    /// Ground reflectance.
    pub albedo: f64,
}

/// Irradiance on a surface of `tilt` facing `surface_azimuth`.
pub fn on_surface(state: &SkyState, tilt: f64, surface_azimuth: f64, sky: Sky) -> Irradiance {
    let cos_i = cos_incidence(state.sun, tilt, surface_azimuth);
    let up = sun_up(state.sun);
    let beam = if up { state.dni * cos_i.max(0.0) } else { 0.0 };
    let cos_t = tilt.to_radians().cos();
    let sky_diffuse = match sky {
        Sky::Isotropic => state.dhi * (1.0 + cos_t) / 2.0,
        Sky::Perez => perez(state, tilt, cos_i),
    };
    Irradiance {
        beam,
        sky_diffuse,
        ground_diffuse: state.ghi * state.albedo * (1.0 - cos_t) / 2.0,
    }
}

fn sun_up(sun: SunPosition) -> bool {
    sun.zenith < 90.0
}

/// Perez et al. (1990) all-sites composite coefficients, rows by sky clearness
/// bin: F11, F12, F13, F21, F22, F23.
const PEREZ: [[f64; 6]; 8] = [
    [-0.0080, 0.5880, -0.0620, -0.0600, 0.0720, -0.0220],
    [0.1300, 0.6830, -0.1510, -0.0190, 0.0660, -0.0290],
    [0.3300, 0.4870, -0.2210, 0.0550, -0.0640, -0.0260],
    [0.5680, 0.1870, -0.2950, 0.1090, -0.1520, -0.0140],
    [0.8730, -0.3920, -0.3620, 0.2260, -0.4620, 0.0010],
    [1.1320, -1.2370, -0.4120, 0.2880, -0.8230, 0.0560],
    [1.0600, -1.6000, -0.3590, 0.2640, -1.1270, 0.1310],
    [0.6780, -0.3270, -0.2500, 0.1560, -1.3770, 0.2510],
];
/// Upper edges of the sky clearness bins.
const CLEARNESS: [f64; 7] = [1.065, 1.23, 1.5, 1.95, 2.8, 4.5, 6.2];

fn perez(state: &SkyState, tilt: f64, cos_i: f64) -> f64 {
    let dhi = state.dhi;
    if dhi <= 0.0 || !sun_up(state.sun) {
        return dhi.max(0.0) * (1.0 + tilt.to_radians().cos()) / 2.0;
    }
    let z = state.sun.zenith.to_radians();
    let kappa_z3 = 1.041 * z.powi(3);
    let clearness = ((dhi + state.dni) / dhi + kappa_z3) / (1.0 + kappa_z3);
    let brightness = dhi * air_mass(state.sun.zenith) / state.dni_extra;
    let bin = CLEARNESS.iter().filter(|&&edge| edge < clearness).count();
    let f = PEREZ[bin];
    let f1 = (f[0] + f[1] * brightness + f[2] * z).max(0.0);
    let f2 = f[3] + f[4] * brightness + f[5] * z;
    let a = cos_i.max(0.0);
    let b = z.cos().max(85f64.to_radians().cos());
    let t = tilt.to_radians();
    (dhi * (0.5 * (1.0 - f1) * (1.0 + t.cos()) + f1 * a / b + f2 * t.sin())).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unix_time_of_known_dates() {
        assert_eq!(unix_time(1970, 0.0, 0.0), 0.0);
        // 2021-01-15 08:30 UTC, as pandas gives it.
        assert_eq!(
            unix_time(2021, 14.0 * 86_400.0 + 8.5 * 3600.0, 0.0),
            1_610_699_400.0
        );
        // 2000 is a leap year, 1900 is not.
        assert_eq!(
            unix_time(2001, 0.0, 0.0) - unix_time(2000, 0.0, 0.0),
            366.0 * 86_400.0
        );
        assert_eq!(unix_time(2021, 3600.0, 1.0), unix_time(2021, 0.0, 0.0));
    }
}
