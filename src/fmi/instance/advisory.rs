//! The core's warnings and validity violations worded with the FMI variable names: the input
//! names come from the variable table, the outputs that show each guarded quantity are named
//! here.

use crate::fmi::variables::{Binding, VARIABLES};
use crate::simulation::Advisory;
use crate::validity::{Quantity, Violation};

/// The FMI output that shows a guarded quantity.
fn output_name(quantity: Quantity) -> &'static str {
    match quantity {
        Quantity::MinJacobian => "liquid.minJacobian",
        Quantity::VolumeError => "liquid.volumeError",
        // the guard reads the contact points; the output covers the whole surface
        Quantity::Penetration => {
            "the penetration at the contact points (contact.maxPenetration: whole surface)"
        }
        Quantity::NonFinite => "outputs",
    }
}

/// The names of the pose input and the velocity input of a pose channel (table order).
fn input_names(channel: usize) -> (&'static str, &'static str) {
    let find = |pose: bool| {
        VARIABLES
            .iter()
            .find(|v| match v.binding {
                Binding::Pose(c) => pose && c == channel,
                Binding::Velocity(c) => !pose && c == channel,
                _ => false,
            })
            .map_or("?", |v| v.name)
    };
    (find(true), find(false))
}

/// A validity violation with the FMI name of its output.
pub fn violation(v: &Violation) -> String {
    v.describe(output_name(v.quantity))
}

/// A validity violation's value against its limit with the FMI name of its output.
pub fn violation_value(v: &Violation) -> String {
    v.describe_value(output_name(v.quantity))
}

/// A warning of an advance with the FMI variable names.
pub fn advisory(a: &Advisory) -> String {
    match a {
        Advisory::Doubtful(v) => violation(v),
        Advisory::Inputs(m) => {
            let (pose, rate) = input_names(m.channel);
            m.describe(pose, rate, "set motion.velocityInputs = false")
        }
        Advisory::LongStep { .. } => a.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pose_channel_has_its_two_input_names() {
        assert_eq!(input_names(0), ("tank.x", "tank.vx"));
        assert_eq!(input_names(5), ("tank.yaw", "tank.wz"));
    }
}
