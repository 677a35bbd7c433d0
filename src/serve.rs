//! `fsid serve`: fsid's plants behind BOPTEST's REST API (the `boptest`
//! crate), with the built-in house on the Uccle TMY as the default test case.

use std::net::SocketAddr;
use std::path::PathBuf;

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
    // The library's bounds (a Duration of 1e308 s panics), worded for the flag.
    let settings = ServeSettings::default()
        .max_tests(args.max_tests)
        .idle_timeout_secs(args.idle_timeout)
        .map_err(|_| {
            anyhow!(
                "--idle-timeout {}: expected more than 0 and at most {} s (30 days)",
                boptest::session::shown(args.idle_timeout),
                boptest::server::MAX_IDLE_TIMEOUT
            )
        })?;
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
    boptest::run(args.bind, cases, settings)
        .map_err(|e| anyhow!("--bind {}: cannot serve ({e})", args.bind))
}
