//! What is unpacked of an FMU: an exporter's archive holds documentation,
//! sources and binaries for other platforms, often hundreds of files; only
//! the description, the Linux binary and `resources/` are needed to run it.

mod common;

use std::io::Write;
use std::path::Path;

use fmi::{Fmu, Simulator};

/// The test FMU `clock` with 410 documentation and source files of 5 kB
/// (2 MB stored), a Windows binary and a resource added.
fn big_fmu(dir: &Path) -> std::path::PathBuf {
    let fmu = common::build("clock", dir);
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .open(&fmu)
        .unwrap();
    let mut z = zip::ZipWriter::new_append(file).unwrap();
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for i in 0..410 {
        let folder = if i % 2 == 0 {
            "documentation"
        } else {
            "sources"
        };
        z.start_file(format!("{folder}/page{i}.html"), stored)
            .unwrap();
        z.write_all(&vec![b'a' + (i % 26) as u8; 5000]).unwrap();
    }
    z.start_file("binaries/win64/clock.dll", stored).unwrap();
    z.write_all(b"not for here").unwrap();
    z.start_file("resources/table.txt", stored).unwrap();
    z.write_all(b"0 1\n").unwrap();
    z.finish().unwrap();
    fmu
}

fn files_under(dir: &Path) -> Vec<String> {
    let mut found = vec![];
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            found.extend(files_under(&path));
        } else {
            found.push(path.display().to_string());
        }
    }
    found
}

#[test]
fn only_the_description_the_linux_binary_and_resources_are_unpacked() {
    let dir = tempfile::tempdir().unwrap();
    let path = big_fmu(dir.path());
    assert!(std::fs::metadata(&path).unwrap().len() > 2_000_000);
    let fmu = Fmu::open(&path).unwrap();
    assert_eq!(fmu.platforms, ["linux64", "win64"]);
    let mut cs = fmi::CoSimulation::new(&fmu, "big").unwrap();
    cs.enter_initialization(0.0, None, None).unwrap();
    cs.exit_initialization().unwrap();
    cs.do_step(0.0, 0.01).unwrap();
    let folder = fmu.folder().unwrap().to_path_buf();
    let mut files: Vec<String> = files_under(&folder)
        .iter()
        .map(|f| {
            f.strip_prefix(&*folder.to_string_lossy())
                .unwrap()
                .to_string()
        })
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "/binaries/linux64/clock.so",
            "/modelDescription.xml",
            "/resources/table.txt"
        ]
    );
    drop(cs);
    drop(fmu);
    assert!(!folder.exists(), "removed with the FMU");
}

/// An archive with no file under `resources/` still gets the folder that
/// fmi2Instantiate's resource location names: JModelica.org's FMUs refuse to
/// start without it.
#[test]
fn the_resource_location_exists_though_the_archive_has_no_resources() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::build("clock", dir.path())).unwrap();
    let folder = fmu.folder().unwrap();
    assert!(folder.join("resources").is_dir());
    assert!(fmu.resource_uri().unwrap().ends_with("/resources"));
}
