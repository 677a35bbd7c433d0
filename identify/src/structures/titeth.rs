//! `TiTeTh`: indoor air, envelope in series to ambient, and a heater node `Th`.

use super::{heated, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTeTh;

impl Structure for TiTeTh {
    fn name(&self) -> &str {
        "TiTeTh"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .node("Te", "Ce")
            .node("Th", "Ch")
            .resistor("Ti", "Te", "Rie")
            .boundary("Te", "Ta", "Rea")
            .resistor("Ti", "Th", "Rih")
            .measure("Ti");
        heated(sunlit(net, options), "Th", options)
    }
}
