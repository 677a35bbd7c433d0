//! `TiTmTe`: indoor air with an interior thermal mass `Tm`, and the envelope in series to ambient.

use super::{heated, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTmTe;

impl Structure for TiTmTe {
    fn name(&self) -> &str {
        "TiTmTe"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .node("Tm", "Cm")
            .node("Te", "Ce")
            .resistor("Ti", "Tm", "Rim")
            .resistor("Ti", "Te", "Rie")
            .boundary("Te", "Ta", "Rea")
            .measure("Ti");
        heated(sunlit(net, options), "Ti", options)
    }
}
