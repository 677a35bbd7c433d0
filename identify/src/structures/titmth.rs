//! `TiTmTh`: the indoor air to ambient through `Ria`, an interior thermal mass
//! `Tm` behind `Rim` and a heater node `Th` behind `Rih`.

use super::{heated, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTmTh;

impl Structure for TiTmTh {
    fn name(&self) -> &str {
        "TiTmTh"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .node("Tm", "Cm")
            .node("Th", "Ch")
            .boundary("Ti", "Ta", "Ria")
            .resistor("Ti", "Tm", "Rim")
            .resistor("Ti", "Th", "Rih")
            .measure("Ti");
        heated(sunlit(net, options), "Th", options)
    }
}
