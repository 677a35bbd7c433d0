//! `TiTeThTsAe`: TiTeThTs with a second solar aperture `Ae` onto the envelope,
//! the model Bacher & Madsen (2011) choose for their test house (lnL 5614.6).

use super::titeths::envelope_and_heater;
use super::{heated, sensed, sunlit, Options, Structure};
use crate::rc::RcNetwork;

pub struct TiTeThTsAe;

impl Structure for TiTeThTsAe {
    fn name(&self) -> &str {
        "TiTeThTsAe"
    }
    fn network(&self, options: Options) -> RcNetwork {
        let options = Options {
            envelope_aperture: true,
            ..options
        };
        heated(
            sunlit(sensed(envelope_and_heater()), options),
            "Th",
            options,
        )
    }
}
