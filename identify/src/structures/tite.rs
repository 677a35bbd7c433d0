//! `TiTe`: indoor air and envelope in series, `Ti -Rie- Te -Rea- Ta`.

use super::{heated, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTe;

impl Structure for TiTe {
    fn name(&self) -> &str {
        "TiTe"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .node("Te", "Ce")
            .resistor("Ti", "Te", "Rie")
            .boundary("Te", "Ta", "Rea")
            .measure("Ti");
        heated(sunlit(net, options), "Ti", options)
    }
}
