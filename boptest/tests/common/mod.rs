//! A server on a free loopback port, on its own runtime thread, for the tests.
#![allow(dead_code)]

use std::path::Path;

use boptest::{Defaults, ServeSettings, TestCase};

pub fn defaults() -> Defaults {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    Defaults {
        building: emulator::Building::read(&root.join("datasets/house.toml")).unwrap(),
        weather: weather::Weather::read(&root.join("datasets/weather/Uccle.TMY")).unwrap(),
        kinds: vec![],
    }
}

/// Serves `cases`; the server's URL.
pub fn start(cases: Vec<TestCase>, settings: ServeSettings) -> String {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", listener.local_addr().unwrap());
    listener.set_nonblocking(true).unwrap();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async move {
            let l = tokio::net::TcpListener::from_std(listener).unwrap();
            boptest::serve(l, cases, settings).await.unwrap();
        });
    });
    url
}
