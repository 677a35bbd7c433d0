//! `TiTm`: indoor air to ambient through `Ria`, and an interior thermal mass `Tm` behind `Rim`.

use super::{heated, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTm;

impl Structure for TiTm {
    fn name(&self) -> &str {
        "TiTm"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .node("Tm", "Cm")
            .boundary("Ti", "Ta", "Ria")
            .resistor("Ti", "Tm", "Rim")
            .measure("Ti");
        heated(sunlit(net, options), "Ti", options)
    }
}
