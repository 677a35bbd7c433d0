//! Builds the test FMUs of `fmi/tests/fmus/` (C sources and their
//! modelDescription.xml) with the system C compiler, as an exporter would.

use std::collections::HashMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, OnceLock};

/// `fmus/<name>.c` compiled once per test process (several tests package the
/// same model, and each compile is a C compiler's start): the shared library.
fn compiled(name: &str, sources: &Path) -> PathBuf {
    static BUILT: OnceLock<Mutex<HashMap<String, PathBuf>>> = OnceLock::new();
    let mut built = BUILT
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(so) = built.get(name) {
        return so.clone();
    }
    let so = tempfile::tempdir()
        .unwrap()
        .keep()
        .join(format!("{name}.so"));
    let status = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
        .args(["-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-o"])
        .arg(&so)
        .arg(sources.join(format!("{name}.c")))
        .arg(format!("-I{}", sources.display()))
        .status()
        .expect("a C compiler (cc)");
    assert!(status.success(), "compiling {name}.c");
    built.insert(name.to_string(), so.clone());
    so
}

/// `fmus/<name>.c` and `fmus/<name>.xml` packaged as `<dir>/<name>.fmu`.
pub fn build(name: &str, dir: &Path) -> PathBuf {
    build_edited(name, dir, name, |xml| xml)
}

/// The same with the modelDescription.xml edited, as `<dir>/<file>.fmu`.
pub fn build_edited(
    name: &str,
    dir: &Path,
    file: &str,
    edit: impl Fn(String) -> String,
) -> PathBuf {
    let sources = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fmus");
    let sources = if sources.is_dir() {
        sources
    } else {
        // From the root package's tests, which include this file by path.
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fmi/tests/fmus")
    };
    let so = compiled(name, &sources);
    let xml = edit(std::fs::read_to_string(sources.join(format!("{name}.xml"))).unwrap());
    let fmu = dir.join(format!("{file}.fmu"));
    let mut z = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    z.start_file("modelDescription.xml", options).unwrap();
    z.write_all(xml.as_bytes()).unwrap();
    z.start_file(format!("binaries/linux64/{name}.so"), options)
        .unwrap();
    z.write_all(&std::fs::read(&so).unwrap()).unwrap();
    z.finish().unwrap();
    fmu
}
