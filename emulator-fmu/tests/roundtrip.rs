//! The emulator exported as an FMU, loaded back through fsid's importer in
//! process, reproduces the built-in emulator's trajectory.

use std::path::{Path, PathBuf};

use emulator::{Building, Emulator};
use fmi::{CoSimulation, Fmu, Simulator};
use weather::Weather;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `libfsid_emulator.so`, which cargo builds for this test beside its
/// executable (in `deps/`) or, for `cargo build`, one folder up.
fn library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    [deps, deps.parent().unwrap()]
        .iter()
        .map(|d| d.join("libfsid_emulator.so"))
        .find(|p| p.is_file())
        .expect("libfsid_emulator.so is built with this test")
}

fn export(dir: &Path) -> PathBuf {
    let building = std::fs::read_to_string(root().join("datasets/house.toml")).unwrap();
    let weather = std::fs::read(root().join("datasets/weather/Uccle.TMY")).unwrap();
    let out = dir.join("emulator.fmu");
    fsid_emulator::package(&library(), &building, ("TMY", &weather), &out).unwrap();
    out
}

#[test]
fn the_fmu_reproduces_the_emulator() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&export(dir.path())).unwrap();
    let d = &fmu.description;
    let zones = 9;
    let inputs: Vec<u32> = (0..zones).collect();
    let outputs: Vec<u32> = (0..zones).map(|i| fsid_emulator::OUTPUT_BASE + i).collect();
    assert_eq!(d.variable("Q_living").unwrap().causality, "input");
    assert_eq!(d.variable("T_living").unwrap().unit.as_deref(), Some("K"));

    let start = 10.0 * 86_400.0;
    let mut cs = CoSimulation::new(&fmu, "house").unwrap();
    cs.set_real(&[fsid_emulator::T_START], &[273.15 + 19.0])
        .unwrap();
    cs.enter_initialization(start, None, None).unwrap();
    cs.exit_initialization().unwrap();

    let building = Building::read(&root().join("datasets/house.toml")).unwrap();
    let weather = Weather::read(&root().join("datasets/weather/Uccle.TMY")).unwrap();
    let mut direct = Emulator::new(building, weather, start, 19.0);
    let mut worst: f64 = 0.0;
    let mut y = vec![0.0; zones as usize];
    for k in 0..48 {
        let heat: Vec<f64> = (0..zones)
            .map(|z| if (k + z) % 3 == 0 { 1500.0 } else { 0.0 })
            .collect();
        cs.set_real(&inputs, &heat).unwrap();
        cs.do_step(start + k as f64 * 3600.0, 3600.0).unwrap();
        direct.advance(3600.0, &heat).unwrap();
        cs.get_real(&outputs, &mut y).unwrap();
        for (a, b) in y.iter().zip(direct.zone_temperatures()) {
            worst = worst.max((a - 273.15 - b).abs());
        }
    }
    assert!(worst < 1e-6, "max difference {worst} K");
    assert!((cs.time() - start - 48.0 * 3600.0).abs() < 1e-9);
}

#[test]
fn errors_from_the_fmu_come_back_with_its_log() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&export(dir.path())).unwrap();
    let mut cs = CoSimulation::new(&fmu, "house").unwrap();
    cs.enter_initialization(0.0, None, None).unwrap();
    cs.exit_initialization().unwrap();
    // The start temperature after initialization: fmi2Error, with the FMU's own words.
    let e = cs.set_real(&[2000], &[290.0]).unwrap_err().to_string();
    assert_eq!(e, "fmi2SetReal returned fmi2Error (the FMU's log: [house fmi2Error fsid] value reference 2000 cannot be set now)");
    let e = cs.get_real(&[77], &mut [0.0]).unwrap_err().to_string();
    assert!(e.contains("no Real variable has value reference 77"), "{e}");
}

#[test]
fn bad_fmus_get_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let not_zip = dir.path().join("a.fmu");
    std::fs::write(&not_zip, "hello").unwrap();
    let e = Fmu::open(&not_zip).err().unwrap().to_string();
    assert!(e.ends_with("a.fmu: not an FMU: not a zip archive"), "{e}");

    let empty = dir.path().join("empty.fmu");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&empty).unwrap());
    z.start_file("readme.txt", zip::write::SimpleFileOptions::default())
        .unwrap();
    z.finish().unwrap();
    let e = Fmu::open(&empty).err().unwrap().to_string();
    assert!(
        e.ends_with("empty.fmu: not an FMU: no modelDescription.xml at its root"),
        "{e}"
    );

    // A valid description with a Windows binary only.
    let building = std::fs::read_to_string(root().join("datasets/house.toml")).unwrap();
    let b = Building::parse("h", &building).unwrap();
    let win = dir.path().join("win.fmu");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&win).unwrap());
    let o = zip::write::SimpleFileOptions::default();
    z.start_file("modelDescription.xml", o).unwrap();
    std::io::Write::write_all(&mut z, fsid_emulator::model_description(&b).as_bytes()).unwrap();
    z.start_file("binaries/win64/fsid_emulator.dll", o).unwrap();
    z.finish().unwrap();
    let fmu = Fmu::open(&win).unwrap();
    let e = CoSimulation::new(&fmu, "x").err().unwrap().to_string();
    assert!(
        e.ends_with("win.fmu: no Linux binary binaries/linux64/fsid_emulator.so: the FMU has binaries for win64 only"),
        "{e}"
    );

    // A shared library without the fmi2 functions.
    let lib = dir.path().join("nofmi.fmu");
    let mut z = zip::ZipWriter::new(std::fs::File::create(&lib).unwrap());
    z.start_file("modelDescription.xml", o).unwrap();
    std::io::Write::write_all(&mut z, fsid_emulator::model_description(&b).as_bytes()).unwrap();
    z.start_file("binaries/linux64/fsid_emulator.so", o)
        .unwrap();
    let libm = [
        "/lib/x86_64-linux-gnu/libm.so.6",
        "/usr/lib/x86_64-linux-gnu/libm.so.6",
    ]
    .into_iter()
    .find(|p| Path::new(p).exists())
    .unwrap();
    std::io::Write::write_all(&mut z, &std::fs::read(libm).unwrap()).unwrap();
    z.finish().unwrap();
    let fmu = Fmu::open(&lib).unwrap();
    let e = CoSimulation::new(&fmu, "x").err().unwrap().to_string();
    assert!(
        e.ends_with(
            "fsid_emulator.so: the binary has no function fmi2FreeInstance: not an FMI 2.0 binary"
        ),
        "{e}"
    );
}
