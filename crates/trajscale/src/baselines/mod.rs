//! Baselines a user would otherwise pick instead of the error-based scaler: Hollerbach's
//! offline uniform time scaling (1984) and torque-limited on-line scaling in the manner of
//! Dahl & Nielsen (1990). Both assume the torque limits and the dynamics are known.

mod hollerbach;
mod torque_limited;

pub use hollerbach::{hollerbach_rate, retime_uniform};
pub use torque_limited::{
    TorqueLimited, TorqueLimitedConfig, DEFAULT_GAIN, DEFAULT_MAX_RATE, DEFAULT_MIN_RATE, DEFAULT_PROFILE_SAMPLES,
};
