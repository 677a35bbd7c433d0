//! BOPTEST's point names for fsid's plants, with their descriptions, units
//! and limits: inputs `oveHeaZon_<zone>_u` (heat, W) with
//! `oveHeaZon_<zone>_activate`, or an air temperature setpoint
//! `oveTSetZon_<zone>_u` (K) with `oveTSetZon_<zone>_activate`; measurements `reaTZon_<zone>_y` (air
//! temperature, K), `reaQHea_<zone>_y` (heat, W) and the weather station's
//! `weaSta_reaWeaTDryBul_y` (K) and `weaSta_reaWeaHGloHor_y` (W/m2);
//! forecast points `TDryBul`, `HGloHor`, `LowerSetp[<zone>]`,
//! `UpperSetp[<zone>]` and the three prices. Kelvin, as BOPTEST's clients expect.

use closed_loop::kpi::Kpis;
use serde_json::{json, Map, Value};

use crate::price::Scenario;
use crate::session::KELVIN;
use crate::testcase::TestCase;

/// The setpoints a test accepts, K: 5 to 35 degC.
pub const SETPOINT_LIMITS: (f64, f64) = (278.15, 308.15);

/// The outdoor dry-bulb temperature, K.
pub const DRY_BULB: &str = "weaSta_reaWeaTDryBul_y";
/// The global horizontal irradiance, W/m2.
pub const GLOBAL_HORIZONTAL: &str = "weaSta_reaWeaHGloHor_y";

/// The measurement point of `zone`'s air temperature, K.
pub fn temperature(zone: &str) -> String {
    format!("reaTZon_{zone}_y")
}

/// The measurement point of `zone`'s heating power, W.
pub fn heat(zone: &str) -> String {
    format!("reaQHea_{zone}_y")
}

/// One zone's point names, made once per test: an `advance` reads four
/// per zone and answers four, and formatting them at every call was a
/// quarter of the allocations of a call.
#[derive(Debug, Clone, PartialEq)]
pub struct ZonePoints {
    /// [`temperature`].
    pub temperature: String,
    /// [`heat`].
    pub heat: String,
    /// [`TestCase::input_u`].
    pub input_u: String,
    /// [`TestCase::input_activate`].
    pub input_activate: String,
    /// [`TestCase::setpoint_u`].
    pub setpoint_u: String,
    /// [`TestCase::setpoint_activate`].
    pub setpoint_activate: String,
}

/// The point names of every zone of `case`, in its zone order.
pub fn zone_points(case: &TestCase) -> Vec<ZonePoints> {
    (0..case.zones.len())
        .map(|z| ZonePoints {
            temperature: temperature(&case.zones[z]),
            heat: heat(&case.zones[z]),
            input_u: case.input_u(z),
            input_activate: case.input_activate(z),
            setpoint_u: case.setpoint_u(z),
            setpoint_activate: case.setpoint_activate(z),
        })
        .collect()
}

fn point(description: String, unit: &str, limits: Option<(f64, f64)>) -> Value {
    let (min, max) = match limits {
        Some((a, b)) => (json!(a), json!(b)),
        None => (Value::Null, Value::Null),
    };
    json!({"Description": description, "Unit": unit, "Minimum": min, "Maximum": max})
}

/// `GET /inputs`.
pub fn inputs(case: &TestCase) -> Value {
    let mut m = Map::new();
    for (z, zone) in case.zones.iter().enumerate() {
        m.insert(
            case.input_u(z),
            point(
                format!("Heat delivered to zone {zone}"),
                "W",
                Some((0.0, case.heat_max)),
            ),
        );
        m.insert(
            case.input_activate(z),
            point(
                format!(
                    "Activation of {} (0: the baseline thermostat, 1: the value given)",
                    case.input_u(z)
                ),
                "1",
                Some((0.0, 1.0)),
            ),
        );
        m.insert(
            case.setpoint_u(z),
            point(
                format!("Air temperature setpoint of zone {zone} (full heat below it, none above, every minute)"),
                "K",
                Some(SETPOINT_LIMITS),
            ),
        );
        m.insert(
            case.setpoint_activate(z),
            point(
                format!(
                    "Activation of {} (0: the baseline thermostat, 1: the setpoint given; {} wins when both are)",
                    case.setpoint_u(z),
                    case.input_u(z)
                ),
                "1",
                Some((0.0, 1.0)),
            ),
        );
    }
    Value::Object(m)
}

/// `GET /measurements`.
pub fn measurements(case: &TestCase) -> Value {
    let mut m = Map::new();
    for zone in &case.zones {
        m.insert(
            temperature(zone),
            point(format!("Air temperature of zone {zone}"), "K", None),
        );
        m.insert(
            heat(zone),
            point(
                format!("Heat delivered to zone {zone} over the last internal step"),
                "W",
                Some((0.0, case.heat_max)),
            ),
        );
    }
    m.insert(
        DRY_BULB.into(),
        point("Outside dry-bulb air temperature".into(), "K", None),
    );
    m.insert(
        GLOBAL_HORIZONTAL.into(),
        point("Global horizontal solar irradiance".into(), "W/m2", None),
    );
    Value::Object(m)
}

/// `GET /forecast_points`.
pub fn forecast_points(case: &TestCase) -> Value {
    let mut m = Map::new();
    let describe = |d: String, unit: &str| json!({"Description": d, "Unit": unit});
    m.insert(
        "TDryBul".into(),
        describe("Outside dry-bulb air temperature".into(), "K"),
    );
    m.insert(
        "HGloHor".into(),
        describe("Global horizontal solar irradiance".into(), "W/m2"),
    );
    for zone in &case.zones {
        m.insert(
            format!("LowerSetp[{zone}]"),
            describe(format!("Lower comfort bound of zone {zone}"), "K"),
        );
        m.insert(
            format!("UpperSetp[{zone}]"),
            describe(format!("Upper comfort bound of zone {zone}"), "K"),
        );
    }
    for s in Scenario::ALL {
        m.insert(
            s.point().into(),
            describe(
                format!("Price of heat, scenario {}", s.name()),
                "(price unit)/kWh",
            ),
        );
    }
    Value::Object(m)
}

/// The value of forecast point `name` at `t`; `None` if the test case has no such point.
pub fn forecast_value(case: &TestCase, name: &str, t: f64) -> Option<f64> {
    match name {
        "TDryBul" => return Some(case.weather.at(t).dry_bulb + KELVIN),
        "HGloHor" => return Some(case.weather.at(t).ghi),
        _ => {}
    }
    if let Some(s) = Scenario::ALL.into_iter().find(|s| s.point() == name) {
        return Some(case.prices.price(s).at(t));
    }
    let bound = |prefix: &str| {
        name.strip_prefix(prefix)
            .and_then(|r| r.strip_suffix(']'))
            .filter(|zone| case.zones.iter().any(|z| z == zone))
    };
    let (low, high) = case.comfort.at(t);
    if bound("LowerSetp[").is_some() {
        return Some(low + KELVIN);
    }
    bound("UpperSetp[").map(|_| high + KELVIN)
}

/// `GET /kpi`: BOPTEST's names; those fsid's plants cannot compute (air
/// quality, emissions, peak powers by carrier) are null.
pub fn kpis(k: Option<Kpis>, time_rat: f64) -> Value {
    let (tdis, ener, cost) = match &k {
        Some(k) => (json!(k.tdis_tot), json!(k.ener_tot), json!(k.cost_tot)),
        None => (Value::Null, Value::Null, Value::Null),
    };
    json!({
        "tdis_tot": tdis,
        "idis_tot": null,
        "ener_tot": ener,
        "cost_tot": cost,
        "emis_tot": null,
        "pele_tot": null,
        "pgas_tot": null,
        "pdih_tot": null,
        "time_rat": time_rat,
    })
}
