//! The reference optima of `identify/tests/fixtures/seed_reference.json`: for
//! blg_1 (the README's mapping, `Thm` a heating signal of unknown gain, the
//! whole record) and the six N2 rooms (days 15 to 28), every default
//! structure's best `ln L` over 64 Latin-hypercube starts at seed 0, fitted
//! in nesting order and alone, the better of the two. Run with
//! `cargo run --release -p fsid-identify --example reference_optima > identify/tests/fixtures/seed_reference.json`.

#[path = "../tests/common/mod.rs"]
mod common;

use identify::scales::Scales;
use identify::structures;
use identify::{fit, nesting, Settings, ZoneModel};

fn main() {
    let settings = Settings::default().starts(64);
    let mut out = Vec::new();
    for (place, data, options) in common::houses::all() {
        let scales = Scales::from_data(&data);
        let models: Vec<ZoneModel> = structures::all()
            .into_iter()
            .map(|s| ZoneModel::new(s, options, &scales))
            .collect();
        let nested = nesting::fit_nested(&models, &data, &settings);
        let mut fits = Vec::new();
        for (model, n) in models.iter().zip(nested) {
            let nested = n.expect("fits").log_likelihood;
            let alone = fit(model, &data, &settings).expect("fits").log_likelihood;
            fits.push(format!("\"{}\": {:.4}", model.structure, nested.max(alone)));
        }
        out.push(format!("  \"{place}\": {{{}}}", fits.join(", ")));
        eprintln!("{}", out.last().expect("pushed"));
    }
    println!("{{\n{}\n}}", out.join(",\n"));
}
