//! The standard transient of the benchmarks: throttle 100 %,
//! 2500 rpm, u_wg square wave between 30 % and 60 % with a 4 s period (30 % first),
//! 100 s, inputs held over each communication step.

/// Simulated time [s].
pub const T_END: f64 = 100.0;
/// Square-wave period [s].
pub const PERIOD: f64 = 4.0;
/// Lower and upper duty cycle [%].
pub const U_LOW: f64 = 30.0;
pub const U_HIGH: f64 = 60.0;

/// u_wg [%] held over the communication step starting at k·h.
pub fn u_wg(k: usize, h: f64) -> f64 {
    // Integer arithmetic on the grid avoids round-off at the switching times.
    let steps_per_half = (PERIOD / 2.0 / h).round() as usize;
    if (k / steps_per_half).is_multiple_of(2) {
        U_LOW
    } else {
        U_HIGH
    }
}
