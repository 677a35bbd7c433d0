//! `TiTh`: indoor air to ambient through `Ria`, and a heater node `Th` behind `Rih`.

use super::{heated, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTh;

impl Structure for TiTh {
    fn name(&self) -> &str {
        "TiTh"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .node("Th", "Ch")
            .boundary("Ti", "Ta", "Ria")
            .resistor("Ti", "Th", "Rih")
            .measure("Ti");
        heated(sunlit(net, options), "Th", options)
    }
}
