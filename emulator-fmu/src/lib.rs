//! fsid's emulator as an FMI 2.0 co-simulation FMU. [`package`] writes the
//! `.fmu` (modelDescription.xml, this crate's own shared library as
//! `binaries/linux64/fsid_emulator.so`, the building and weather as
//! resources); [`fmi2`] is that library's C interface.
//!
//! Variables: `Q_<zone>` inputs (W, value reference = zone index),
//! `T_<zone>` outputs (K, 1000 + zone index), and the parameter `T_start`
//! (K, 2000), the temperature of every node at the start.

#![warn(missing_docs)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod fmi2;

use std::io::Write;
use std::path::Path;

use emulator::Building;

/// The FMU's model identifier: the shared library's name.
pub const MODEL_IDENTIFIER: &str = "fsid_emulator";
/// The FMU's GUID, the same in modelDescription.xml and the library.
pub const GUID: &str = "{f51d0e2a-7c1b-4d5e-9a3f-0e1a2b3c4d5e}";
/// The value reference of the first zone's temperature output; zone `i` is `OUTPUT_BASE + i`.
pub const OUTPUT_BASE: u32 = 1000;
/// The value reference of the parameter `T_start`, every node's initial temperature.
pub const T_START: u32 = 2000;
/// The weather resource keeps its format in its extension.
pub const WEATHER_STEM: &str = "weather";

/// The modelDescription.xml of the emulator FMU for `building`.
pub fn model_description(building: &Building) -> String {
    let mut vars = String::new();
    for (i, z) in building.zones.iter().enumerate() {
        vars += &format!(
            "    <ScalarVariable name=\"Q_{n}\" valueReference=\"{i}\" causality=\"input\" variability=\"continuous\" description=\"heat into {n}\">\n      <Real unit=\"W\" start=\"0\"/>\n    </ScalarVariable>\n",
            n = z.name
        );
    }
    for (i, z) in building.zones.iter().enumerate() {
        vars += &format!(
            "    <ScalarVariable name=\"T_{n}\" valueReference=\"{r}\" causality=\"output\" variability=\"continuous\" initial=\"calculated\" description=\"air temperature of {n}\">\n      <Real unit=\"K\"/>\n    </ScalarVariable>\n",
            n = z.name,
            r = OUTPUT_BASE as usize + i
        );
    }
    vars += &format!(
        "    <ScalarVariable name=\"T_start\" valueReference=\"{T_START}\" causality=\"parameter\" variability=\"fixed\" initial=\"exact\" description=\"every node at the start\">\n      <Real unit=\"K\" start=\"293.15\"/>\n    </ScalarVariable>\n"
    );
    let outputs: String = (0..building.zones.len())
        .map(|i| {
            format!(
                "      <Unknown index=\"{}\"/>\n",
                building.zones.len() + i + 1
            )
        })
        .collect();
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"{name}\" guid=\"{GUID}\" generationTool=\"fsid {version}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" canHandleVariableCommunicationStepSize=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\"/>\n  <UnitDefinitions>\n    <Unit name=\"W\"><BaseUnit kg=\"1\" m=\"2\" s=\"-3\"/></Unit>\n    <Unit name=\"K\"><BaseUnit K=\"1\"/></Unit>\n  </UnitDefinitions>\n  <DefaultExperiment startTime=\"0\" stopTime=\"86400\" stepSize=\"3600\"/>\n  <ModelVariables>\n{vars}  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n{outputs}    </Outputs>\n    <InitialUnknowns>\n{outputs}    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n",
        name = escape(&building.name),
        version = env!("CARGO_PKG_VERSION"),
    )
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('"', "&quot;")
}

/// Writes the FMU: `library` is the built `libfsid_emulator.so`, the
/// building's TOML text and the weather file go in as resources.
pub fn package(
    library: &Path,
    building_toml: &str,
    weather: (&str, &[u8]),
    out: &Path,
) -> Result<(), String> {
    let building = Building::parse("the building", building_toml).map_err(|e| e.to_string())?;
    let so = std::fs::read(library)
        .map_err(|e| format!("{}: cannot read the FMU's binary ({e})", library.display()))?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    {
        let mut zip = zip::ZipWriter::new(&mut bytes);
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        let mut add = |name: &str, data: &[u8]| -> Result<(), String> {
            zip.start_file(name, options).map_err(|e| e.to_string())?;
            zip.write_all(data).map_err(|e| e.to_string())
        };
        add(
            "modelDescription.xml",
            model_description(&building).as_bytes(),
        )?;
        add(&format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), &so)?;
        add("resources/house.toml", building_toml.as_bytes())?;
        add(
            &format!("resources/{WEATHER_STEM}.{}", weather.0),
            weather.1,
        )?;
        zip.finish().map_err(|e| e.to_string())?;
    }
    std::fs::write(out, bytes.into_inner())
        .map_err(|e| format!("{}: cannot write ({e})", out.display()))
}
