//! Validity guards: whether the state a communication step produced can be trusted.
//!
//! After every successful advance the simulation checks its outputs against the limits of `SimulationConfig::guard`
//! ([`GuardLimits`]):
//!
//! - the smallest J = det F over the quadrature points (an element collapsed or inverted:
//!   J ≤ 0 means the mesh turned inside out, and far below 1 the (J − 1) penalty no longer
//!   models an incompressible liquid);
//! - the relative volume error |V/V0 − 1| (the incompressibility penalty overwhelmed);
//! - the largest penetration of the liquid boundary into the tank wall, relative to the tank
//!   radius (the penalty contact overwhelmed: the liquid is leaving the tank), at the contact
//!   points (`Outputs::contact_penetration`);
//! - non-finite outputs.
//!
//! Beyond a *hard* limit the step is refused and the state of its start kept (the FMU returns
//! fmi2Discard); between the *soft* and the hard limit the step is kept and a warning is
//! raised once per episode (an episode ends when the quantity is back inside its soft limit).
//! The paper's scenes (default mesh) stay at min J ≥ 0.91, |V/V0 − 1| ≤ 0.0072 and a
//! penetration at the contact points ≤ 0.047 m = 0.034 R; the soft limits lie 2.8×, 4× and
//! 4.4× beyond those excursions, the hard limits where the answer is plainly wrong (an element
//! compressed to half its volume at a point, a tenth of the liquid lost, the boundary half a
//! radius in the wall).

use crate::simulation::Outputs;
use std::fmt;

use crate::config::GuardLimits;

/// A guarded quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    MinJacobian,
    VolumeError,
    Penetration,
    NonFinite,
}

impl Quantity {
    /// The quantity in words (the field of [`Outputs`] that shows it); a shell that has its
    /// own names for the outputs passes them to [`Violation::describe`].
    pub fn label(self) -> &'static str {
        match self {
            Quantity::MinJacobian => "min_jacobian",
            Quantity::VolumeError => "volume_error",
            Quantity::Penetration => "max_penetration",
            Quantity::NonFinite => "outputs",
        }
    }

    /// The likely cause, in words for the log.
    pub fn likely_cause(self) -> &'static str {
        match self {
            Quantity::MinJacobian | Quantity::VolumeError | Quantity::Penetration => {
                "the tank moved too far or too fast within one step (a jump of the pose inputs, a velocity not given at initialization, or a communication step too long for the motion)"
            }
            Quantity::NonFinite => "the integration diverged",
        }
    }
}

const ALL: [Quantity; 3] = [Quantity::MinJacobian, Quantity::VolumeError, Quantity::Penetration];

/// How bad a violation is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// Between the soft and the hard limit: the answer is doubtful.
    Soft,
    /// Beyond the hard limit: the answer is wrong.
    Hard,
}

/// One quantity outside a limit.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    pub quantity: Quantity,
    pub severity: Severity,
    /// The value (for the penetration: in metres).
    pub value: f64,
    /// The limit crossed, in the unit of `value`.
    pub limit: f64,
    pub time: f64,
}

impl Violation {
    /// The relation to the limit crossed and the limit's kind, in words.
    fn relation(&self) -> (&'static str, &'static str) {
        match (self.quantity, self.severity) {
            (Quantity::MinJacobian, Severity::Hard) => ("at or below", "hard"),
            (Quantity::MinJacobian, Severity::Soft) => ("below", "soft"),
            (_, Severity::Hard) => ("beyond", "hard"),
            (_, Severity::Soft) => ("beyond", "soft"),
        }
    }

    /// The value against its limit in words, the quantity called `name`, without the time
    /// and the likely cause: "name = value is below its soft limit l".
    pub fn describe_value(&self, name: &str) -> String {
        if self.quantity == Quantity::NonFinite {
            return format!("{name} not finite");
        }
        let (rel, which) = self.relation();
        format!("{name} = {:.4} is {rel} its {which} limit {}", self.value, self.limit)
    }

    /// The violation in words, the quantity called `name`.
    pub fn describe(&self, name: &str) -> String {
        let q = self.quantity;
        if q == Quantity::NonFinite {
            return format!(
                "a non-finite output at t = {} s; likely cause: {}",
                self.time,
                q.likely_cause()
            );
        }
        let (rel, which) = self.relation();
        format!(
            "{name} = {:.4} at t = {} s is {rel} its {which} limit {}; likely cause: {}",
            self.value,
            self.time,
            self.limit,
            q.likely_cause()
        )
    }
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.describe(self.quantity.label()))
    }
}

/// Checks outputs against the limits; `radius` is the tank radius \[m\]. Returns every
/// quantity outside its soft limit (hard ones first).
pub fn check(outputs: &Outputs, limits: &GuardLimits, radius: f64) -> Vec<Violation> {
    let time = outputs.time;
    let finite = [outputs.min_jacobian, outputs.volume_error, outputs.max_penetration]
        .iter()
        .chain(&outputs.force_world)
        .chain(&outputs.moment_world)
        .chain(&outputs.centroid_world)
        .all(|x| x.is_finite());
    if !finite {
        let q = Quantity::NonFinite;
        return vec![Violation {
            quantity: q,
            severity: Severity::Hard,
            value: f64::NAN,
            limit: 0.0,
            time,
        }];
    }
    let mut out = Vec::new();
    for q in ALL {
        let (value, soft, hard, below) = match q {
            Quantity::MinJacobian => {
                (outputs.min_jacobian, limits.min_jacobian_soft, limits.min_jacobian_hard, true)
            }
            Quantity::VolumeError => (
                outputs.volume_error.abs(),
                limits.volume_error_soft,
                limits.volume_error_hard,
                false,
            ),
            _ => (
                outputs.contact_penetration,
                limits.penetration_soft * radius,
                limits.penetration_hard * radius,
                false,
            ),
        };
        let beyond = |limit: f64| if below { value <= limit } else { value > limit };
        let reported = if q == Quantity::VolumeError { outputs.volume_error } else { value };
        if beyond(hard) {
            out.push(Violation {
                quantity: q,
                severity: Severity::Hard,
                value: reported,
                limit: hard,
                time,
            });
        } else if if below { value < soft } else { value > soft } {
            out.push(Violation {
                quantity: q,
                severity: Severity::Soft,
                value: reported,
                limit: soft,
                time,
            });
        }
    }
    out.sort_by_key(|v| v.severity != Severity::Hard);
    out
}

/// Remembers which soft episodes are open, so that each warns once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Monitor {
    open: Vec<Quantity>,
}

impl Monitor {
    /// The soft violations among `found` that start an episode; closes the episodes of the
    /// quantities no longer found.
    pub fn new_episodes(&mut self, found: &[Violation]) -> Vec<Violation> {
        self.open.retain(|q| found.iter().any(|v| v.quantity == *q));
        let mut fresh = Vec::new();
        for v in found.iter().filter(|v| v.severity == Severity::Soft) {
            if !self.open.contains(&v.quantity) {
                self.open.push(v.quantity);
                fresh.push(v.clone());
            }
        }
        fresh
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outputs(j: f64, dv: f64, pen: f64) -> Outputs {
        Outputs {
            min_jacobian: j,
            volume_error: dv,
            max_penetration: pen,
            contact_penetration: pen,
            ..Default::default()
        }
    }

    #[test]
    fn classifies_by_limit() {
        let l = GuardLimits::default();
        assert!(check(&outputs(1.0, 0.0, 0.001), &l, 1.4).is_empty());
        let v = check(&outputs(-7.0, -1.01, 2.77), &l, 1.4);
        assert_eq!(v.len(), 3);
        assert!(v.iter().all(|v| v.severity == Severity::Hard));
        let v = check(&outputs(0.7, 0.0, 0.0), &l, 1.4);
        assert_eq!((v[0].quantity, v[0].severity), (Quantity::MinJacobian, Severity::Soft));
        let v = check(&outputs(f64::NAN, 0.0, 0.0), &l, 1.4);
        assert_eq!(v[0].quantity, Quantity::NonFinite);
    }

    #[test]
    fn soft_warns_once_per_episode() {
        let l = GuardLimits::default();
        let mut m = Monitor::default();
        let soft = check(&outputs(0.7, 0.0, 0.0), &l, 1.4);
        assert_eq!(m.new_episodes(&soft).len(), 1);
        assert!(m.new_episodes(&soft).is_empty());
        assert!(m.new_episodes(&[]).is_empty());
        assert_eq!(m.new_episodes(&soft).len(), 1);
    }

    #[test]
    fn message_names_quantity_value_limit_and_cause() {
        let v = &check(&outputs(-7.0, 0.0, 0.0), &GuardLimits::default(), 1.4)[0];
        let m = v.to_string();
        assert!(m.contains("min_jacobian = -7.0000") && m.contains("limit 0.5"), "{m}");
        assert!(v.describe("J_min").starts_with("J_min = -7.0000"), "{m}");
        assert!(m.contains("likely cause"), "{m}");
    }
}
