//! `fsid fleet excite N --out DIR --seed S`: the synthetic fleet of
//! `fsid_app::fleet_excite` (the design, the truth, the data) written out.
//! Beside each house's data (`house_0001.csv`) go its building
//! (`house_0001.toml`, for `fsid excite --building`) and its truth
//! (`house_0001.truth.json`); `fleet_truth.json` holds every house's truth.

use std::path::PathBuf;

use anyhow::Result;
use fsid_app::fleet_excite::{FleetExcite, FleetHouse};

use crate::outputs::{write_file_atomic, OutDir};

pub struct FleetArgs {
    pub fleet: FleetExcite,
    pub out: PathBuf,
    pub quiet: bool,
}

pub fn run(args: FleetArgs) -> Result<()> {
    let out = OutDir::begin(&args.out)?;
    let dir = out.path().to_path_buf();
    let f = &args.fleet;
    let bar = crate::progress::bar(f.count, "houses", args.quiet);
    let truths = f.run(|h: FleetHouse| -> Result<()> {
        write_house(&dir, &h)?;
        bar.inc(1);
        Ok(())
    })?;
    bar.finish_and_clear();
    write_file_atomic(
        &dir.join("fleet_truth.json"),
        &serde_json::to_vec_pretty(&truths)?,
    )?;
    out.finish()?;
    if !args.quiet {
        println!(
            "wrote {}: {} houses, {} days every {} s from day {} (seed {}), truth in fleet_truth.json",
            args.out.display(),
            f.count,
            f.days,
            f.step,
            f.start_day,
            f.seed
        );
    }
    Ok(())
}

/// A house's building, truth and data (CSV, rounded as `fsid excite` writes it).
fn write_house(dir: &std::path::Path, h: &FleetHouse) -> Result<()> {
    write_file_atomic(&dir.join(format!("{}.toml", h.name)), h.building.as_bytes())?;
    write_file_atomic(
        &dir.join(format!("{}.truth.json", h.name)),
        &serde_json::to_vec_pretty(&h.truth)?,
    )?;
    crate::excite::write(&dir.join(format!("{}.csv", h.name)), &h.data)
}
