//! `TiTmTeTs`: TiTmTe with the sensor `Ts` behind `Ris` (capacity `Cs`) measured
//! instead of the air.

use super::{heated, sensed, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTmTeTs;

impl Structure for TiTmTeTs {
    fn name(&self) -> &str {
        "TiTmTeTs"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .node("Tm", "Cm")
            .node("Te", "Ce")
            .resistor("Ti", "Tm", "Rim")
            .resistor("Ti", "Te", "Rie")
            .boundary("Te", "Ta", "Rea");
        heated(sunlit(sensed(net), options), "Ti", options)
    }
}
