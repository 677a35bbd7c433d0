//! `mpc`: the closed loop of the paper's figure 2: plants, controllers,
//! predictor, observer (the Kalman filter of `identify`), optimizer and the
//! simulation that runs them. For now the rule-based controller
//! ([`hysteresis::Hysteresis`]) that makes identification data; the rest
//! comes with the closed loop. It depends on `identify`, never the other way round.

pub mod hysteresis;
