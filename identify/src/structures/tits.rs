//! `TiTs`: the indoor air to ambient through `Ria`, and the sensor `Ts` behind
//! `Ris` with its own small capacity `Cs`: the measurement lags the air.

use super::{heated, sensed, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTs;

impl Structure for TiTs {
    fn name(&self) -> &str {
        "TiTs"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .boundary("Ti", "Ta", "Ria");
        heated(sunlit(sensed(net), options), "Ti", options)
    }
}
