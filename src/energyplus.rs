//! `fsid energyplus comfort`: a comfort file from an EnergyPlus model's own
//! thermostats (`fsid_energyplus::comfort`), the untouched model run over
//! the period in `OUT.energyplus/run-1`.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Result};

use crate::plant::{runs_beside, PlantKind};

/// What `fsid energyplus comfort` was asked.
pub struct ComfortArgs {
    pub model: PathBuf,
    pub plant_map: PathBuf,
    pub weather: PathBuf,
    /// The first step, s of the weather's year.
    pub start: f64,
    pub days: f64,
    pub out: PathBuf,
}

/// Runs the untouched model from `start` for `days` and writes its bounds to `out`.
pub fn comfort(args: ComfortArgs) -> Result<()> {
    if !args
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        bail!(
            "--out {}: expected a .csv file (fsid's comfort file of bounds over time)",
            args.out.display()
        );
    }
    let plant = format!("energyplus:{}", args.model.display());
    let mut kind = PlantKind::new(&plant, &Some(args.plant_map.clone()), &None)?;
    kind.energyplus_files(&Some(args.weather.clone()), runs_beside(&args.out))?;
    let PlantKind::EnergyPlus(e) = &kind else {
        bail!("{plant}: not an EnergyPlus model");
    };
    let mut plant = e.make_untouched(args.start)?;
    let timestep = fsid_energyplus::EnergyPlusPlant::timestep(Path::new(&args.model))?;
    let steps = (args.days * 86_400.0 / timestep).round() as usize;
    let rows = fsid_energyplus::comfort::own_bounds(&mut plant, steps)
        .map_err(|e| anyhow!("{plant_name}: {e}", plant_name = args.model.display()))?;
    let folder = plant.folder().display().to_string();
    drop(plant);
    crate::modelfile::write_file_atomic(
        &args.out,
        fsid_energyplus::comfort::to_csv(&rows, timestep).as_bytes(),
    )?;
    tracing::info!(
        "wrote {} ({} zone timesteps of the model's own thermostats; EnergyPlus's run in {folder})",
        args.out.display(),
        rows.len()
    );
    Ok(())
}
