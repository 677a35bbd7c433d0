//! `Ti`: one state, the indoor air and everything coupled to it, through `Ria` to ambient.

use super::{heated, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct Ti;

impl Structure for Ti {
    fn name(&self) -> &str {
        "Ti"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let net = RcNetwork::new()
            .node("Ti", "Ci")
            .boundary("Ti", "Ta", "Ria")
            .measure("Ti");
        heated(sunlit(net, options), "Ti", options)
    }
}
