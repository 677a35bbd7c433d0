//! `TiTeThTs`: TiTeTh with the sensor `Ts` behind `Ris` (capacity `Cs`) measured
//! instead of the air; Bacher & Madsen's (2011) step before their chosen model.

use super::{heated, sensed, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTeThTs;

impl Structure for TiTeThTs {
    fn name(&self) -> &str {
        "TiTeThTs"
    }
    fn network(&self, options: Options) -> RcNetwork {
        heated(
            sunlit(sensed(envelope_and_heater()), options),
            "Th",
            options,
        )
    }
}

/// `Ti -Rie- Te -Rea- Ta` and `Ti -Rih- Th`, shared with TiTeThTsAe.
pub(super) fn envelope_and_heater() -> RcNetwork {
    RcNetwork::new()
        .node("Ti", "Ci")
        .node("Te", "Ce")
        .node("Th", "Ch")
        .resistor("Ti", "Te", "Rie")
        .boundary("Te", "Ta", "Rea")
        .resistor("Ti", "Th", "Rih")
}
