//! A test case whose `[plant]` names a kind the serving program supplies
//! (here a stand-in: the emulator that moves only in whole ten-minute
//! steps from a midnight, as an EnergyPlus model does): read with its keys
//! checked, the test run in the plant's own steps, and starts and steps
//! that are no whole number of them refused.

mod common;

use std::path::Path;
use std::sync::Arc;

use boptest::session::{CallError, Command, Session};
use boptest::testcase::{PlantKind, ServedPlant};
use boptest::TestCase;
use closed_loop::plant::{Plant, PlantError};
use plants::emulator::EmulatorPlant;

const TIMESTEP: f64 = 600.0;

/// The emulator in whole ten-minute steps from the midnight at or before its start.
struct Stepped {
    inner: EmulatorPlant,
    steps: usize,
}

impl Plant for Stepped {
    fn outputs(&self) -> &[String] {
        self.inner.outputs()
    }
    fn inputs(&self) -> &[String] {
        self.inner.inputs()
    }
    fn time(&self) -> f64 {
        self.inner.time()
    }
    fn read(&mut self) -> Result<Vec<f64>, PlantError> {
        self.inner.read()
    }
    fn advance(&mut self, interval: f64, inputs: &[f64]) -> Result<(), PlantError> {
        if interval != TIMESTEP {
            return Err(PlantError(format!("a step of {interval} s")));
        }
        self.steps += 1;
        self.inner.advance(interval, inputs)
    }
    fn timestep(&self) -> Option<f64> {
        Some(TIMESTEP)
    }
}

struct SteppedKind;

impl PlantKind for SteppedKind {
    fn kind(&self) -> &str {
        "stepped"
    }

    fn read(
        &self,
        _case: &str,
        table: &toml::Table,
        _folder: &Path,
        _weather: Option<&Path>,
    ) -> Result<ServedPlant, String> {
        if let Some(k) = table.keys().next() {
            return Err(format!("unknown key `plant.{k}`"));
        }
        let d = common::defaults();
        let building = d.building.clone();
        Ok(ServedPlant {
            zones: building.zones.iter().map(|z| z.name.clone()).collect(),
            floor_area: building.floor_area(),
            timestep: Some(TIMESTEP),
            plant: Arc::new(move |begin| {
                let midnight = (begin.max(0.0) / 86_400.0).floor() * 86_400.0;
                Ok(Box::new(Stepped {
                    inner: EmulatorPlant::new(building.clone(), d.weather.clone(), midnight, 20.0),
                    steps: 0,
                }) as Box<dyn Plant + Send>)
            }),
        })
    }
}

const PRICES: &str = "[prices]\nconstant = 0.25\ndynamic = [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]\nhighly_dynamic = [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]\n";

fn case(text: &str) -> Result<TestCase, String> {
    let mut d = common::defaults();
    d.kinds.push(Arc::new(SteppedKind));
    TestCase::parse("stepped.toml", text, Path::new("."), &d)
}

#[test]
fn a_plant_kind_runs_in_its_own_steps_from_its_own_midnight() {
    let c = case(&format!(
        "name = \"stepped\"\nstep = 1800.0\n{PRICES}[plant]\nkind = \"stepped\"\n"
    ))
    .unwrap();
    assert_eq!(c.timestep, Some(TIMESTEP));
    let mut s = Session::new(Arc::new(c));
    assert_eq!(s.substep(), TIMESTEP);
    // An hour after a midnight with half an hour of warm-up: the plant
    // begins at the midnight and warms up an hour.
    let start = 10.0 * 86_400.0 + 3600.0;
    s.initialize(start, 1800.0).unwrap();
    assert_eq!(s.time(), Some(start));
    let u = vec![Command::Heat(500.0); s.points.len()];
    s.advance(&u).unwrap();
    assert_eq!(s.time(), Some(start + 1800.0));
    // Its results are every ten minutes: the start and the step's three.
    let name = s.points[0].temperature.clone();
    let r = s
        .results(std::slice::from_ref(&name), start, start + 1800.0)
        .unwrap();
    assert_eq!(r.payload[&name].as_array().unwrap().len(), 4);

    let refused = |e: Result<_, CallError>, expected: &str| match e {
        Err(CallError::BadInput(m)) => assert!(m.contains(expected), "{m}"),
        Err(other) => panic!("{other:?}"),
        Ok(_) => panic!("accepted, expected: {expected}"),
    };
    refused(
        s.initialize(start + 60.0, 0.0).map(|_| ()),
        "start_time = 867660: expected a whole number of the plant's timestep (600 s)",
    );
}

#[test]
fn a_bad_plant_table_names_the_test_case_and_the_key() {
    // `top`: keys of the file's top level; `tables`: its [plant] and the rest.
    let bad = |top: &str, tables: &str, expected: &str| {
        let e = case(&format!("name = \"stepped\"\n{top}{PRICES}{tables}"))
            .err()
            .unwrap();
        assert!(
            e.starts_with("stepped.toml: test case `stepped`: ") && e.contains(expected),
            "{e}"
        );
    };
    let plant = "[plant]\nkind = \"stepped\"\n";
    bad(
        "",
        "[plant]\nmodel = \"x\"\n",
        "missing key `plant.kind`: expected kind = stepped",
    );
    bad(
        "",
        "[plant]\nkind = \"trnsys\"\n",
        "plant.kind = \"trnsys\": expected kind = stepped",
    );
    bad(
        "",
        &format!("{plant}model = \"x\"\n"),
        "unknown key `plant.model`",
    );
    bad(
        "building = \"house.toml\"\n",
        plant,
        "both `building` and [plant]",
    );
    bad(
        "step = 900.0\n",
        plant,
        "step = 900: expected a whole number of the plant's timestep (600 s)",
    );
    bad(
        "",
        &format!("{plant}[time_periods.cold]\nstart = 864000.0\nwarmup = 100.0\n"),
        "time_periods.cold.warmup = 100: expected a whole number",
    );
}
