//! The tank's motion inside a communication step, reconstructed from the master's inputs.
//!
//! A co-simulation master sets the tank pose only at communication points t_n and then asks
//! for the step to t_{n+1} = t_n + h. The liquid needs a smooth wall motion inside the step:
//! a jump in the wall position would be a jump of penetration (a force spike), a jump of
//! velocity a spike of damping force. The six pose channels q = (x, y, z, roll, pitch, yaw)
//! therefore follow a C¹ path of cubic Hermite segments:
//!
//! 1. At t_n the path continues from its own end state (q(t_n), q̇(t_n)) of the previous
//!    segment, so position and velocity are continuous at every communication point.
//! 2. The segment ends at a target (Q, Q̇) at t_{n+1}, *extrapolated* from the inputs up to
//!    t_n (no lag):
//!    - with velocities (given with the input, or as first derivatives of the poses): the cubic Hermite interpolant of the last two samples (values and slopes),
//!      evaluated beyond t_n; with only one sample, q_n + q̇_n h;
//!      a second derivative (order 2) adds the Taylor term ½q̈_n h² and a finite-difference
//!      jerk;
//!    - with poses only: the polynomial through the last five samples (quartic; fewer at the
//!      start), value and slope at t_{n+1}; with a single sample, the path's own rate.
//!
//! Error of this reconstruction for a smooth input q(t) from poses only: the target position
//! is off by O(h⁵q⁽⁵⁾), its slope by O(h⁴q⁽⁵⁾), so the path's acceleration is off by
//! O(h³q⁽⁵⁾): for the paper's 0.5 Hz, 0.1 m lateral scene at h = 10 ms that is 4·10⁻⁵ of the
//! acceleration amplitude (the test below checks it; a cubic through four samples is off by
//! about 1 %, enough to show in the force). A path assembled from inputs that jump (a step in
//! pose) is extrapolated too and overshoots: give such masters velocity inputs, or smooth poses.
//!
//! Orientation: intrinsic z-y-x Euler angles, A = R_z(yaw) R_y(pitch) R_x(roll) maps tank-frame
//! vectors to the world; the world angular velocity follows from the angle rates,
//! ω = ψ̇ e_z + θ̇ R_z(ψ) e_y + φ̇ R_z(ψ) R_y(θ) e_x.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Number of pose channels: x, y, z \[m\], roll, pitch, yaw \[rad\].
pub const POSE_CHANNELS: usize = 6;
/// Samples kept for extrapolation (quartic through five points).
const HISTORY: usize = 5;

/// What the master gives at a communication point.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TankInput {
    /// Tank origin in the world \[m\].
    pub position: [f64; 3],
    /// roll, pitch, yaw \[rad\], intrinsic z-y-x.
    pub angles: [f64; 3],
    /// Velocity of the tank origin, world frame [m/s], when the master
    /// gives velocities.
    pub velocity: Option<[f64; 3]>,
    /// Angular velocity, world frame [rad/s], with `velocity`.
    pub angular_velocity: Option<[f64; 3]>,
    /// Time derivatives of the six pose channels, when the master gives them:
    /// `pose_derivatives[k][c]` is the derivative of order k + 1 of channel c.
    pub pose_derivatives: [[Option<f64>; POSE_CHANNELS]; 2],
}

impl TankInput {
    /// The six pose channels (x, y, z, roll, pitch, yaw).
    pub fn pose(&self) -> [f64; POSE_CHANNELS] {
        let p = self.position;
        let a = self.angles;
        [p[0], p[1], p[2], a[0], a[1], a[2]]
    }

    /// Rates of the six pose channels where the input gives them: from the velocity inputs
    /// (angular velocity converted to Euler-angle rates), else from input derivatives of order 1.
    pub fn pose_rates(&self) -> [Option<f64>; POSE_CHANNELS] {
        let mut rates = self.pose_derivatives[0];
        if let Some(v) = self.velocity {
            for i in 0..3 {
                rates[i] = Some(v[i]);
            }
        }
        if let Some(w) = self.angular_velocity {
            let r = euler_rates_from_angular_velocity(&self.angles, &Vector3::from(w));
            for i in 0..3 {
                rates[3 + i] = Some(r[i]);
            }
        }
        rates
    }

    /// Every number of the input is finite; else the first offending number, named by its
    /// field of this struct (the FMI layer refuses non-finite inputs under their own names
    /// before they get here).
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        const POS: [&str; 3] = ["position[0]", "position[1]", "position[2]"];
        const ANG: [&str; 3] = ["angles[0]", "angles[1]", "angles[2]"];
        const VEL: [&str; 3] = ["velocity[0]", "velocity[1]", "velocity[2]"];
        const OMG: [&str; 3] =
            ["angular_velocity[0]", "angular_velocity[1]", "angular_velocity[2]"];
        for i in 0..3 {
            if !self.position[i].is_finite() {
                return Some((POS[i], self.position[i]));
            }
            if !self.angles[i].is_finite() {
                return Some((ANG[i], self.angles[i]));
            }
            if let Some(v) = self.velocity {
                if !v[i].is_finite() {
                    return Some((VEL[i], v[i]));
                }
            }
            if let Some(w) = self.angular_velocity {
                if !w[i].is_finite() {
                    return Some((OMG[i], w[i]));
                }
            }
        }
        const DERIVATIVES: [[&str; POSE_CHANNELS]; 2] = [
            [
                "pose_derivatives[0][0]",
                "pose_derivatives[0][1]",
                "pose_derivatives[0][2]",
                "pose_derivatives[0][3]",
                "pose_derivatives[0][4]",
                "pose_derivatives[0][5]",
            ],
            [
                "pose_derivatives[1][0]",
                "pose_derivatives[1][1]",
                "pose_derivatives[1][2]",
                "pose_derivatives[1][3]",
                "pose_derivatives[1][4]",
                "pose_derivatives[1][5]",
            ],
        ];
        for (order, names) in self.pose_derivatives.iter().zip(&DERIVATIVES) {
            for (d, name) in order.iter().zip(names) {
                if let Some(d) = d {
                    if !d.is_finite() {
                        return Some((name, *d));
                    }
                }
            }
        }
        None
    }
}

/// Rotation matrix of intrinsic z-y-x angles: A = R_z(yaw) R_y(pitch) R_x(roll).
pub fn rotation_from_angles(angles: &[f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = angles[0].sin_cos();
    let (sp, cp) = angles[1].sin_cos();
    let (sy, cy) = angles[2].sin_cos();
    let rz = Matrix3::new(cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0);
    let ry = Matrix3::new(cp, 0.0, sp, 0.0, 1.0, 0.0, -sp, 0.0, cp);
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cr, -sr, 0.0, sr, cr);
    rz * ry * rx
}

/// The matrix E(angles) with ω_world = E · (roll˙, pitch˙, yaw˙).
pub fn angular_velocity_matrix(angles: &[f64; 3]) -> Matrix3<f64> {
    let (sp, cp) = angles[1].sin_cos();
    let (sy, cy) = angles[2].sin_cos();
    // columns: R_z R_y e_x, R_z e_y, e_z
    Matrix3::new(cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0)
}

/// Euler-angle rates from a world angular velocity (singular at pitch = ±90°, where the
/// inverse is regularized).
pub fn euler_rates_from_angular_velocity(angles: &[f64; 3], omega: &Vector3<f64>) -> Vector3<f64> {
    let e = angular_velocity_matrix(angles);
    e.try_inverse().map(|inv| inv * omega).unwrap_or_else(Vector3::zeros)
}

/// Kinematics of the tank at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct TankKinematics {
    /// Origin R \[m\], world.
    pub position: Vector3<f64>,
    /// Velocity Ṙ [m/s], world.
    pub velocity: Vector3<f64>,
    /// Orientation A (tank → world).
    pub rotation: Matrix3<f64>,
    /// Angular velocity ω [rad/s], world; Ȧ = \[ω\]× A.
    pub angular_velocity: Vector3<f64>,
}

impl TankKinematics {
    /// The tank at rest at a pose.
    pub fn at_rest(pose: &[f64; POSE_CHANNELS]) -> Self {
        Self::from_channels(pose, &[0.0; POSE_CHANNELS])
    }

    /// From the six pose channels and their rates.
    pub fn from_channels(q: &[f64; POSE_CHANNELS], qdot: &[f64; POSE_CHANNELS]) -> Self {
        let angles = [q[3], q[4], q[5]];
        let rates = Vector3::new(qdot[3], qdot[4], qdot[5]);
        TankKinematics {
            position: Vector3::new(q[0], q[1], q[2]),
            velocity: Vector3::new(qdot[0], qdot[1], qdot[2]),
            rotation: rotation_from_angles(&angles),
            angular_velocity: angular_velocity_matrix(&angles) * rates,
        }
    }

    /// Ȧ = \[ω\]× A.
    pub fn rotation_rate(&self) -> Matrix3<f64> {
        self.angular_velocity.cross_matrix() * self.rotation
    }
}

/// One cubic Hermite segment of the six pose channels on [t0, t1].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionSegment {
    pub t0: f64,
    pub t1: f64,
    pub q0: [f64; POSE_CHANNELS],
    pub qdot0: [f64; POSE_CHANNELS],
    pub q1: [f64; POSE_CHANNELS],
    pub qdot1: [f64; POSE_CHANNELS],
}

impl MotionSegment {
    /// A segment that holds the tank still at a pose.
    pub fn hold(t0: f64, t1: f64, q: [f64; POSE_CHANNELS]) -> Self {
        MotionSegment {
            t0,
            t1,
            q0: q,
            qdot0: [0.0; POSE_CHANNELS],
            q1: q,
            qdot1: [0.0; POSE_CHANNELS],
        }
    }

    /// Channel values and rates at time t (t is clamped to the segment).
    pub fn channels_at(&self, t: f64) -> ([f64; POSE_CHANNELS], [f64; POSE_CHANNELS]) {
        let h = self.t1 - self.t0;
        let mut q = [0.0; POSE_CHANNELS];
        let mut qd = [0.0; POSE_CHANNELS];
        if h <= 0.0 {
            return (self.q1, self.qdot1);
        }
        let s = ((t - self.t0) / h).clamp(0.0, 1.0);
        // Hermite basis on s ∈ [0, 1] and its s-derivative.
        let h00 = 2.0 * s * s * s - 3.0 * s * s + 1.0;
        let h10 = s * s * s - 2.0 * s * s + s;
        let h01 = -2.0 * s * s * s + 3.0 * s * s;
        let h11 = s * s * s - s * s;
        let d00 = 6.0 * s * s - 6.0 * s;
        let d10 = 3.0 * s * s - 4.0 * s + 1.0;
        let d01 = -6.0 * s * s + 6.0 * s;
        let d11 = 3.0 * s * s - 2.0 * s;
        for c in 0..POSE_CHANNELS {
            q[c] = h00 * self.q0[c]
                + h10 * h * self.qdot0[c]
                + h01 * self.q1[c]
                + h11 * h * self.qdot1[c];
            qd[c] = (d00 * self.q0[c] + d01 * self.q1[c]) / h
                + d10 * self.qdot0[c]
                + d11 * self.qdot1[c];
        }
        (q, qd)
    }

    /// Second derivatives of the channels at time t (linear in t on a cubic segment).
    pub fn channel_accelerations_at(&self, t: f64) -> [f64; POSE_CHANNELS] {
        let h = self.t1 - self.t0;
        let mut acc = [0.0; POSE_CHANNELS];
        if h <= 0.0 {
            return acc;
        }
        let s = ((t - self.t0) / h).clamp(0.0, 1.0);
        let (e00, e10, e01, e11) = (12.0 * s - 6.0, 6.0 * s - 4.0, -12.0 * s + 6.0, 6.0 * s - 2.0);
        for (c, a) in acc.iter_mut().enumerate() {
            *a = (e00 * self.q0[c] + e01 * self.q1[c]) / (h * h)
                + (e10 * self.qdot0[c] + e11 * self.qdot1[c]) / h;
        }
        acc
    }

    /// Tank kinematics at time t.
    pub fn kinematics_at(&self, t: f64) -> TankKinematics {
        let (q, qd) = self.channels_at(t);
        TankKinematics::from_channels(&q, &qd)
    }
}

/// One input sample kept for extrapolation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Sample {
    t: f64,
    q: [f64; POSE_CHANNELS],
    rate: [Option<f64>; POSE_CHANNELS],
    accel: [Option<f64>; POSE_CHANNELS],
}

/// Builds the tank path segment by segment from the master's samples (see the module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotionTracker {
    history: Vec<Sample>,
    /// The path's state at the current time: continuity point of the next segment.
    q: [f64; POSE_CHANNELS],
    qdot: [f64; POSE_CHANNELS],
    t: f64,
}

impl MotionTracker {
    /// Starts at time t with the initial input; the initial rates are those the input gives
    /// (velocities or derivatives), else zero.
    pub fn new(t: f64, input: &TankInput) -> Self {
        let q = input.pose();
        let rates = input.pose_rates();
        let qdot = rates.map(|r| r.unwrap_or(0.0));
        let mut tracker = MotionTracker { history: Vec::new(), q, qdot, t };
        tracker.record(t, input);
        tracker
    }

    /// The path's current kinematics (at the last time reached).
    pub fn current(&self) -> TankKinematics {
        TankKinematics::from_channels(&self.q, &self.qdot)
    }

    /// The latest recorded sample: its time, pose and rates (where given).
    pub fn last_sample(&self) -> Option<(f64, [f64; POSE_CHANNELS], [Option<f64>; POSE_CHANNELS])> {
        self.history.last().map(|s| (s.t, s.q, s.rate))
    }

    /// Records the input at the current communication point t. A second sample at the same
    /// time (within `1e-9·max(1,|t|)`) replaces the first.
    pub fn record(&mut self, t: f64, input: &TankInput) {
        let sample = Sample {
            t,
            q: input.pose(),
            rate: input.pose_rates(),
            accel: input.pose_derivatives[1],
        };
        let mut sample = sample;
        let tol = 1e-9 * t.abs().max(1.0);
        if let Some(last) = self.history.last_mut() {
            if (last.t - t).abs() <= tol {
                // the latest word on this instant, keeping rates only the earlier one gave
                // (the initial velocity given at initialization survives a pose-only DoStep)
                for c in 0..POSE_CHANNELS {
                    sample.rate[c] = sample.rate[c].or(last.rate[c]);
                    sample.accel[c] = sample.accel[c].or(last.accel[c]);
                }
                *last = sample;
                return;
            }
            if t < last.t {
                // time went backwards (a restored state with new inputs): start over
                self.history.clear();
            }
        }
        self.history.push(sample);
        if self.history.len() > HISTORY {
            self.history.remove(0);
        }
    }

    /// The segment from the current time to t1 (see the module doc), without advancing.
    pub fn segment_to(&self, t1: f64) -> MotionSegment {
        let mut q1 = [0.0; POSE_CHANNELS];
        let mut qdot1 = [0.0; POSE_CHANNELS];
        for c in 0..POSE_CHANNELS {
            let (v, d) = self.extrapolate(c, t1);
            q1[c] = v;
            qdot1[c] = d;
        }
        MotionSegment { t0: self.t, t1, q0: self.q, qdot0: self.qdot, q1, qdot1 }
    }

    /// Moves the continuity point to the end of a segment that was integrated through.
    pub fn finish_segment(&mut self, segment: &MotionSegment) {
        self.t = segment.t1;
        self.q = segment.q1;
        self.qdot = segment.qdot1;
    }

    /// Value and slope of channel c at time t from the recorded samples.
    fn extrapolate(&self, c: usize, t: f64) -> (f64, f64) {
        let hist = &self.history;
        let Some(last) = hist.last() else {
            return (self.q[c], 0.0);
        };
        if let Some(v_n) = last.rate[c] {
            let tau = t - last.t;
            if let Some(a_n) = last.accel[c] {
                // Taylor to second order, jerk from the previous acceleration sample if any.
                let jerk = hist
                    .iter()
                    .rev()
                    .nth(1)
                    .and_then(|p| p.accel[c].map(|a_p| (a_n - a_p) / (last.t - p.t)))
                    .unwrap_or(0.0);
                let q =
                    last.q[c] + v_n * tau + 0.5 * a_n * tau * tau + jerk * tau * tau * tau / 6.0;
                let d = v_n + a_n * tau + 0.5 * jerk * tau * tau;
                return (q, d);
            }
            if let Some(prev) = hist.iter().rev().nth(1) {
                if let Some(v_p) = prev.rate[c] {
                    return hermite_extrapolate(prev.t, prev.q[c], v_p, last.t, last.q[c], v_n, t);
                }
            }
            return (last.q[c] + v_n * tau, v_n);
        }
        // poses only: Lagrange polynomial through the samples (up to cubic)
        let ts: Vec<f64> = hist.iter().map(|s| s.t).collect();
        let qs: Vec<f64> = hist.iter().map(|s| s.q[c]).collect();
        if ts.len() == 1 {
            // a single sample and no rate: continue at the path's own rate
            return (qs[0] + self.qdot[c] * (t - ts[0]), self.qdot[c]);
        }
        lagrange_value_and_slope(&ts, &qs, t)
    }
}

/// Extrapolates the cubic Hermite interpolant of (t0, q0, v0), (t1, q1, v1) to t.
fn hermite_extrapolate(t0: f64, q0: f64, v0: f64, t1: f64, q1: f64, v1: f64, t: f64) -> (f64, f64) {
    let h = t1 - t0;
    if h <= 0.0 {
        return (q1 + v1 * (t - t1), v1);
    }
    // q(s) = a + b s + c s² + d s³ with s = (t − t0)/h
    let a = q0;
    let b = v0 * h;
    let c = 3.0 * (q1 - q0) - (2.0 * v0 + v1) * h;
    let d = 2.0 * (q0 - q1) + (v0 + v1) * h;
    let s = (t - t0) / h;
    let q = a + s * (b + s * (c + s * d));
    let dq = (b + s * (2.0 * c + 3.0 * s * d)) / h;
    (q, dq)
}

/// Value and derivative at t of the Lagrange polynomial through (ts[i], qs[i]).
fn lagrange_value_and_slope(ts: &[f64], qs: &[f64], t: f64) -> (f64, f64) {
    let n = ts.len();
    let mut value = 0.0;
    let mut slope = 0.0;
    for i in 0..n {
        let mut li = 1.0;
        let mut dli = 0.0;
        for j in 0..n {
            if j == i {
                continue;
            }
            let denom = ts[i] - ts[j];
            // product rule for d/dt Π (t − t_j)/(t_i − t_j)
            dli = dli * (t - ts[j]) / denom + li / denom;
            li *= (t - ts[j]) / denom;
        }
        value += qs[i] * li;
        slope += qs[i] * dli;
    }
    (value, slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine_input(t: f64) -> TankInput {
        TankInput {
            position: [0.0, 0.1 * (std::f64::consts::PI * t).sin(), 0.0],
            ..Default::default()
        }
    }

    /// Regression: the initial velocity given at initialization was lost when the first
    /// DoStep recorded a pose-only sample at the same instant (the sample replaced the first
    /// one and the path braked to a halt within the step: a force spike of several times the
    /// liquid's weight at t = 0 in the paper's lateral scene).
    #[test]
    fn initial_velocity_survives_a_pose_only_sample_at_the_same_time() {
        let v0 = 0.1 * std::f64::consts::PI;
        let init = TankInput {
            velocity: Some([0.0, v0, 0.0]),
            angular_velocity: Some([0.0; 3]),
            ..Default::default()
        };
        let mut tracker = MotionTracker::new(0.0, &init);
        tracker.record(0.0, &sine_input(0.0));
        let seg = tracker.segment_to(0.01);
        let (q, qd) = seg.channels_at(0.01);
        assert!((qd[1] - v0).abs() < 1e-12 && (q[1] - 0.01 * v0).abs() < 1e-12, "{q:?} {qd:?}");
    }

    #[test]
    fn rotation_is_intrinsic_zyx() {
        let a = rotation_from_angles(&[0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let x = a * Vector3::x();
        assert!((x - Vector3::y()).norm() < 1e-12, "yaw turns x toward y");
        let a = rotation_from_angles(&[0.1, 0.2, 0.3]);
        assert!((a.transpose() * a - Matrix3::identity()).norm() < 1e-12);
    }

    #[test]
    fn angular_velocity_matches_rotation_rate() {
        let q = [0.0, 0.0, 0.0, 0.1, -0.2, 0.3];
        let qd = [0.0, 0.0, 0.0, 0.4, 0.5, -0.6];
        let k = TankKinematics::from_channels(&q, &qd);
        let eps = 1e-6;
        let mut qp = q;
        let mut qm = q;
        for c in 3..6 {
            qp[c] += eps * qd[c];
            qm[c] -= eps * qd[c];
        }
        let adot = (rotation_from_angles(&[qp[3], qp[4], qp[5]])
            - rotation_from_angles(&[qm[3], qm[4], qm[5]]))
            / (2.0 * eps);
        assert!((adot - k.rotation_rate()).norm() < 1e-8);
        let back = euler_rates_from_angular_velocity(&[q[3], q[4], q[5]], &k.angular_velocity);
        assert!((back - Vector3::new(0.4, 0.5, -0.6)).norm() < 1e-12);
    }

    #[test]
    fn segment_accelerations_are_second_derivatives() {
        let seg = MotionSegment {
            t0: 1.0,
            t1: 1.5,
            q0: [0.1; 6],
            qdot0: [0.3; 6],
            q1: [-0.2; 6],
            qdot1: [0.7; 6],
        };
        let (t, e) = (1.2, 1e-5);
        let (_, a) = seg.channels_at(t + e);
        let (_, b) = seg.channels_at(t - e);
        let acc = seg.channel_accelerations_at(t);
        assert!(((a[2] - b[2]) / (2.0 * e) - acc[2]).abs() < 1e-6);
    }

    #[test]
    fn lagrange_reproduces_cubics() {
        let f = |t: f64| 1.0 + 2.0 * t - t * t + 0.5 * t * t * t;
        let df = |t: f64| 2.0 - 2.0 * t + 1.5 * t * t;
        let ts = [0.0, 0.1, 0.25, 0.3];
        let qs = ts.map(f);
        let (v, d) = lagrange_value_and_slope(&ts, &qs, 0.4);
        assert!((v - f(0.4)).abs() < 1e-12 && (d - df(0.4)).abs() < 1e-10);
    }

    /// The reconstructed path of a sampled sine is C¹ and its acceleration is accurate.
    #[test]
    fn sampled_sine_path_is_smooth_and_accurate() {
        let h = 0.01;
        let mut tracker = MotionTracker::new(0.0, &sine_input(0.0));
        tracker.qdot[1] = 0.1 * std::f64::consts::PI; // start on the sine's slope
        let mut worst_acc: f64 = 0.0;
        let mut prev_end: Option<(f64, f64)> = None;
        for n in 0..200 {
            let t0 = n as f64 * h;
            tracker.record(t0, &sine_input(t0));
            let seg = tracker.segment_to(t0 + h);
            let (q0, qd0) = seg.channels_at(t0);
            if let Some((q, qd)) = prev_end {
                assert!((q0[1] - q).abs() < 1e-15 && (qd0[1] - qd).abs() < 1e-15, "C1 at t = {t0}");
            }
            if n > 10 {
                // acceleration of the segment at its midpoint against the sine's
                let tm = t0 + 0.5 * h;
                let e = 1e-5;
                let (_, a) = seg.channels_at(tm + e);
                let (_, b) = seg.channels_at(tm - e);
                let acc = (a[1] - b[1]) / (2.0 * e);
                let exact = -0.1 * std::f64::consts::PI.powi(2) * (std::f64::consts::PI * tm).sin();
                worst_acc = worst_acc.max((acc - exact).abs());
            }
            let (q1, qd1) = seg.channels_at(t0 + h);
            prev_end = Some((q1[1], qd1[1]));
            tracker.finish_segment(&seg);
        }
        let amplitude = 0.1 * std::f64::consts::PI.powi(2);
        eprintln!("worst acceleration error {:.3e} of the amplitude", worst_acc / amplitude);
        assert!(
            worst_acc < 2e-4 * amplitude,
            "acceleration error {worst_acc} vs amplitude {amplitude}"
        );
    }
}
