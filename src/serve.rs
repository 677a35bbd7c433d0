//! `fsid serve`: fsid's plants behind BOPTEST's REST API (the `boptest`
//! crate), with the built-in house on the Uccle TMY as the default test case.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use boptest::{Defaults, ServeSettings, TestCase};

pub struct ServeArgs {
    pub bind: SocketAddr,
    pub testcases: Option<PathBuf>,
    pub max_tests: usize,
    /// s.
    pub idle_timeout: f64,
}

pub fn run(args: ServeArgs) -> Result<()> {
    if args.max_tests == 0 {
        bail!("--max-tests 0: expected at least 1");
    }
    if !(args.idle_timeout.is_finite() && args.idle_timeout > 0.0) {
        bail!(
            "--idle-timeout {}: expected a positive number of seconds",
            args.idle_timeout
        );
    }
    let defaults = Defaults {
        building: crate::loaders::load_building(&None)?,
        weather: crate::loaders::load_weather(&None)?,
    };
    let mut cases = vec![TestCase::house(&defaults)];
    if let Some(dir) = &args.testcases {
        for case in boptest::testcase::read_folder(dir, &defaults).map_err(|e| anyhow!(e))? {
            if cases.iter().any(|c| c.name == case.name) {
                bail!(
                    "--testcases {}: two test cases are named `{}`",
                    dir.display(),
                    case.name
                );
            }
            cases.push(case);
        }
    }
    let settings = ServeSettings {
        max_tests: args.max_tests,
        idle_timeout: Duration::from_secs_f64(args.idle_timeout),
        ..ServeSettings::default()
    };
    boptest::run(args.bind, cases, settings)
        .map_err(|e| anyhow!("--bind {}: cannot serve ({e})", args.bind))
}
