//! The rules of the probability sweep (`deploy-mpc --comfort-probability
//! P1,P2,...`): each probability's folder, the run the report shows in
//! full, how many runs go side by side, and the trade-off table
//! (`tradeoff.csv`: a row per probability, then the thermostat's). The
//! runs themselves are deploy-mpc's, each with its own probability.

use mpc::kpi::Kpis;
use mpc::settings::MpcSettings;

use crate::memory::MEMORY_LIMIT;

/// The folder of probability `p`'s run inside the sweep's output folder.
pub fn folder(p: f64) -> String {
    format!("p{p}")
}

/// The run shown in full: the default probability's, or the nearest.
pub fn featured(probabilities: &[f64]) -> f64 {
    let default = MpcSettings::default().comfort_probability;
    probabilities
        .iter()
        .copied()
        .min_by(|a, b| (a - default).abs().total_cmp(&(b - default).abs()))
        .unwrap_or(default)
}

/// Runs at once: the cores, no more than the jobs, no more than the runs
/// of `run_bytes` each that fit in [`MEMORY_LIMIT`] together; one at a
/// time for a plant outside the process (an FMU, Dymola or a BOPTEST
/// service may not take several runs at once).
pub fn threads(in_process: bool, run_bytes: f64, jobs: usize, cores: usize) -> usize {
    if !in_process {
        return 1;
    }
    let fit = (MEMORY_LIMIT / run_bytes.max(1.0)).floor() as usize;
    cores.min(jobs).min(fit).max(1)
}

/// `tradeoff.csv`'s text: a row per probability, then the thermostat's (no probability).
pub fn tradeoff_csv(runs: &[(f64, Kpis)], baseline: Option<&Kpis>) -> String {
    let mut text = String::from(
        "controller,comfort_probability,discomfort_kelvin_hours,energy_kwh,tdis_tot,ener_tot,cost,cost_tot,fallbacks,folder\n",
    );
    let row = |name: &str, p: &str, k: &Kpis, folder: &str| {
        format!(
            "{name},{p},{},{},{},{},{},{},{},{folder}\n",
            k.discomfort_kelvin_hours,
            k.energy_kwh,
            k.tdis_tot,
            k.ener_tot,
            k.cost,
            k.cost_tot,
            k.fallbacks
        )
    };
    for (p, k) in runs {
        text += &row("MPC", &p.to_string(), k, &folder(*p));
    }
    if let Some(k) = baseline {
        text += &row("thermostat", "", k, "");
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_report_features_the_probability_nearest_0_9() {
        assert_eq!(featured(&[0.5, 0.8, 0.95]), 0.95);
        assert_eq!(featured(&[0.5, 0.85, 0.99]), 0.85);
        assert_eq!(featured(&[]), 0.9);
    }

    #[test]
    fn runs_side_by_side_are_bounded_by_cores_jobs_and_memory() {
        let gib = (1u64 << 30) as f64;
        assert_eq!(threads(true, 1.0, 3, 16), 3);
        assert_eq!(threads(true, 1.0, 8, 2), 2);
        assert_eq!(
            threads(true, 1.5 * gib, 8, 16),
            2,
            "4 GiB hold two runs of 1.5"
        );
        assert_eq!(threads(true, 5.0 * gib, 8, 16), 1);
        assert_eq!(threads(false, 1.0, 8, 16), 1);
    }
}
