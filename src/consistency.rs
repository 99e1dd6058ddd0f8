//! Consistency of the master's inputs: warnings for inputs that contradict each other, and
//! for a communication step too long for the liquid's motion.
//!
//! - *First motion*: the liquid starts moving rigidly with the velocity given at
//!   initialization. When the poses of the first step after it imply another velocity (a car
//!   at 20 m/s whose `tank.vx` was left at 0), the liquid is hit by the whole difference at
//!   once; the warning names the input and the value to set.
//! - *Poses and velocities*: with velocity inputs on, the change of a pose over a step must
//!   match the mean of the velocities at its ends; when it does not, the two describe
//!   different motions (the path follows the velocities within the step and the poses at its
//!   ends).
//! - *Step length*: the inputs are extrapolated over the whole step, so a step long against
//!   the first sloshing period misses the forcing; the warning gives the largest step that
//!   keeps the accuracy of the README's table of safe steps.

use crate::config::SimulationConfig;
use crate::tank::motion::POSE_CHANNELS;

/// Largest communication step as a fraction of the first sloshing period T1 (README, "Safe
/// communication steps", measured on the paper's lateral scene against the 10 ms run: up to
/// 0.05 s ≈ T1/40 the force at the communication points stays within 2 % of its swing and the
/// centroid within 0.01 % of the radius; at 0.1 s the force is 7 % off).
pub const MAX_STEP_PER_PERIOD: f64 = 1.0 / 38.0;

/// Tolerated disagreement of a rate: absolute (m/s for translations, rad/s for angles) plus
/// a fraction of the larger rate. The absolute part lets an abrupt start of a few m/s (the
/// test suite's step inputs) pass and catches a forgotten running speed.
fn tolerance(channel: usize, rate: f64) -> f64 {
    let absolute = if channel < 3 { 3.0 } else { 0.3 };
    absolute + 0.1 * rate.abs()
}

/// The first transverse sloshing period T1 = 2π/ω, ω² = g k tanh(k h), k = π/(2R) \[s\].
pub fn first_sloshing_period(config: &SimulationConfig) -> f64 {
    let k = std::f64::consts::PI / (2.0 * config.tank.radius);
    let omega = (config.gravity.max(1e-9) * k * (k * config.fill_height).tanh()).sqrt();
    2.0 * std::f64::consts::PI / omega
}

/// The largest communication step that keeps the documented accuracy \[s\].
pub fn largest_safe_step(config: &SimulationConfig) -> f64 {
    MAX_STEP_PER_PERIOD * first_sloshing_period(config)
}

/// A pose channel whose samples contradict a given rate.
#[derive(Clone, Debug, PartialEq)]
pub struct RateMismatch {
    /// Pose channel 0…5 (x, y, z, roll, pitch, yaw).
    pub channel: usize,
    /// The rate the two samples imply (m/s, rad/s).
    pub implied: f64,
    /// The rate given (at initialization for the first motion, else the velocity inputs' mean).
    pub given: f64,
    /// Whether it is the first motion after initialization.
    pub first_motion: bool,
}

impl RateMismatch {
    /// The warning in words, with the names of the channel's pose and velocity inputs and the
    /// setting that switches the velocity inputs off.
    pub fn describe(&self, pose: &str, rate: &str, velocity_inputs_off: &str) -> String {
        let (implied, given) = (self.implied, self.given);
        let unit = if self.channel < 3 { "m/s" } else { "rad/s" };
        if self.first_motion {
            format!(
                "{pose} moved at {implied:.4} {unit} over the first step, but {rate} = {given} {unit} was given at initialization, so the liquid started with another velocity than the tank: set {rate} = {implied:.4} in initialization mode"
            )
        } else {
            format!(
                "the poses and the velocity inputs disagree: {pose} moved at {implied:.4} {unit} over the step, {rate} says {given:.4} {unit}: give velocities that match the poses, or {velocity_inputs_off}"
            )
        }
    }
}

/// Compares the rates implied by two pose samples (dt apart) with given rates; returns a
/// mismatch per channel that disagrees and has not warned before. `first_motion` marks the
/// first motion (`given` are then the rates of initialization).
pub fn check_rates(
    dt: f64,
    q0: &[f64; POSE_CHANNELS],
    q1: &[f64; POSE_CHANNELS],
    given: &[Option<f64>; POSE_CHANNELS],
    first_motion: bool,
    warned: &mut [bool; POSE_CHANNELS],
) -> Vec<RateMismatch> {
    let mut out = Vec::new();
    for c in 0..POSE_CHANNELS {
        let Some(rate) = given[c] else { continue };
        let implied = (q1[c] - q0[c]) / dt;
        if warned[c] || (implied - rate).abs() <= tolerance(c, implied.abs().max(rate.abs())) {
            continue;
        }
        warned[c] = true;
        out.push(RateMismatch { channel: c, implied, given: rate, first_motion });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forgotten_initial_velocity_is_named() {
        let mut warned = [false; POSE_CHANNELS];
        let q0 = [0.0; POSE_CHANNELS];
        let q1 = [0.2, 0.0, 0.0, 0.0, 0.0, 0.0];
        let w = check_rates(0.01, &q0, &q1, &[Some(0.0); POSE_CHANNELS], true, &mut warned);
        assert_eq!(w.len(), 1);
        assert_eq!((w[0].channel, w[0].given), (0, 0.0));
        assert!((w[0].implied - 20.0).abs() < 1e-9, "{}", w[0].implied);
        assert!(w[0].describe("x", "vx", "-").contains("set vx = 20"));
        assert!(check_rates(0.01, &q0, &q1, &[Some(0.0); 6], true, &mut warned).is_empty());
    }

    #[test]
    fn the_default_period_and_step() {
        let c = SimulationConfig::default();
        let t1 = first_sloshing_period(&c);
        assert!((t1 - 1.98).abs() < 0.01, "{t1}");
        assert!(largest_safe_step(&c) > 0.01);
    }
}
