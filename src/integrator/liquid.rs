//! The liquid [`Model`] driven by the tank along one motion segment, as a [`System`] the
//! integrators step: the drive at time t is the tank's kinematics on the segment.

use super::low_rank::LowRankPart;
use super::{IterationCoefficients, Profile, System};
use crate::element::brick::PRESSURE_FUNCTIONS;
use crate::element::iteration::IterationTerms;
use crate::linalg::{NewtonMatrix, OutOfMemory};
use crate::model::{ForceEvaluation, Model};
use crate::tank::motion::{MotionSegment, TankKinematics};
use nalgebra::{DMatrix, Vector3};
use std::time::Instant;

/// The iteration matrix includes the pressure's geometric stiffness when its estimated size
/// c_K · [`Model::geometric_stiffness_scale`] exceeds this share of the mass term c_M.
pub const GEOMETRIC_STIFFNESS_SHARE: f64 = 0.01;

/// The dilatation moments' stiffness is applied by the Woodbury identity (`low_rank`) when
/// their number r (4 an element) is at most this share of the 3n degrees of freedom: forming
/// the correction then costs r forward substitutions a step (on the dense factor as matrix
/// products; on a band factor each from its first nonzero row), less than forming and
/// factorizing the whole matrix at nearly every step (docs/decisions.md).
pub const LOW_RANK_SHARE: f64 = 0.25;

/// The liquid in the tank moving along `segment`, for one advance.
pub struct TankLiquid<'a> {
    pub model: &'a Model,
    pub segment: &'a MotionSegment,
    /// Whether the liquid had settled at the start of the segment (the caller's judgment
    /// from its outputs): with the tank standing still, the system is then at rest.
    pub settled: bool,
    /// The largest contact penetration at the start of the segment \[m\].
    pub penetration: f64,
    /// Where the wall time goes.
    pub profile: &'a mut Profile,
}

impl TankLiquid<'_> {
    /// Whether the dilatation moments' stiffness goes through [`System::low_rank_part`]
    /// ([`LOW_RANK_SHARE`]) rather than into the iteration matrix.
    pub fn dilatation_low_rank(&self) -> bool {
        let m = self.model;
        let rank = PRESSURE_FUNCTIONS * m.elements.len();
        m.material.dilatation_modulus > 0.0
            && rank as f64 <= LOW_RANK_SHARE * (3 * m.scalar_dofs()) as f64
    }

    /// Whether the tank stands still over the segment (same pose at both ends, zero rates:
    /// the Hermite segment is then constant).
    fn tank_still(&self) -> bool {
        let still = |r: &[f64]| r.iter().all(|&v| v == 0.0);
        let s = self.segment;
        s.q0 == s.q1 && still(&s.qdot0) && still(&s.qdot1)
    }
}

impl super::Evaluation for ForceEvaluation {
    fn q(&self) -> &DMatrix<f64> {
        &self.total
    }
}

impl System for TankLiquid<'_> {
    type Drive = TankKinematics;
    type Evaluation = ForceEvaluation;

    fn drive_at(&self, t: f64) -> TankKinematics {
        self.segment.kinematics_at(t)
    }

    fn forces(
        &mut self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> ForceEvaluation {
        let (eval, time) = self.model.forces_timed(x, v, tank);
        self.profile.element_forces += time.element_forces;
        self.profile.contact += time.contact;
        self.profile.force_evaluations += 1;
        eval
    }

    fn mass_times(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        self.model.mass.multiply_components(a)
    }

    fn accelerations(&mut self, q: &DMatrix<f64>) -> DMatrix<f64> {
        let start = Instant::now();
        let a = self.model.accelerations(q);
        self.profile.solves += start.elapsed().as_secs_f64();
        a
    }

    /// The lean iteration matrix of [`Model::newton_matrix`] (band storage on larger meshes),
    /// with the pressure's geometric stiffness only where it matters against the mass
    /// ([`GEOMETRIC_STIFFNESS_SHARE`]).
    fn iteration_matrix(
        &mut self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
        c: &IterationCoefficients,
    ) -> Result<NewtonMatrix, OutOfMemory> {
        let start = Instant::now();
        let geometric = c.stiffness * self.model.geometric_stiffness_scale()
            > GEOMETRIC_STIFFNESS_SHARE * c.mass;
        let dilatation_outer = !self.dilatation_low_rank();
        let terms = IterationTerms { geometric, dilatation_outer, ..IterationTerms::PENALTY };
        let jac = self.model.newton_matrix(x, v, tank, c.mass, c.stiffness, c.damping, terms);
        self.profile.tangent += start.elapsed().as_secs_f64();
        jac
    }

    /// The dilatation moments' c_K k_d Σ Γ_i Γ_iᵀ at X, when [`TankLiquid::dilatation_low_rank`].
    fn low_rank_part(
        &mut self,
        x: &DMatrix<f64>,
        c: &IterationCoefficients,
    ) -> Option<LowRankPart> {
        if !self.dilatation_low_rank() {
            return None;
        }
        let start = Instant::now();
        let directions = self.model.dilatation_gradients(x)?;
        self.profile.tangent += start.elapsed().as_secs_f64();
        let weight = c.stiffness * self.model.material.dilatation_modulus;
        Some(LowRankPart { weights: vec![weight; directions.ncols()], directions })
    }

    /// m g.
    fn residual_scale(&self) -> f64 {
        self.model.total_mass * self.model.gravity.norm().max(1.0)
    }

    /// The liquid keeps its acceleration relative to the tank: the position DOFs (every
    /// fourth column) take the change of the tank's translational acceleration from t0 to t1.
    fn predict_acceleration(&self, a: &mut DMatrix<f64>, t0: f64, t1: f64) {
        let (a0, a1) =
            (self.segment.channel_accelerations_at(t0), self.segment.channel_accelerations_at(t1));
        let change = Vector3::new(a1[0] - a0[0], a1[1] - a0[1], a1[2] - a0[2]);
        for k in (0..a.ncols()).step_by(4) {
            for i in 0..3 {
                a[(i, k)] += change[i];
            }
        }
    }

    fn at_rest(&self) -> bool {
        self.settled && self.tank_still()
    }

    fn stiffening(&self) -> f64 {
        self.penetration
    }

    fn profile(&mut self) -> Option<&mut Profile> {
        Some(self.profile)
    }
}
