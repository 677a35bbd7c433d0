//! `mpc`: the closed loop of the paper's figure 2: plants, controllers,
//! predictor, observer (the Kalman filter of `identify`), optimizer and the
//! simulation that runs them. Not built yet; it depends on `identify` only,
//! never the other way round.
