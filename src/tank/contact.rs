//! Penalty contact between a liquid sample point and the moving tank wall (paper eq. 19–25).
//!
//! The point r_p (world) is taken to the tank frame (eq. 21, with eq. 20 corrected to a
//! position): u = Aᵀ(r_p − R), u̇ = Aᵀ(ṙ_p − Ṙ) + Ȧᵀ(r_p − R). For each penetrated wall
//! (depth δ, outward normal ν, see [`super::TankShape`]) the point carries the normal force
//! (paper eq. 19, per unit area, times the point's tributary area A):
//!
//! ```text
//! φ = A [K δ^{3/2} (1 + χ δ̇) + C δ̇|δ̇|],  φ ≥ 0 (no adhesion),  δ̇ = ν·u̇
//! f = −φ ν − μ_f φ v_t / √(|v_t|² + v_s²),  v_t = u̇ − (ν·u̇) ν   (on the liquid, tank frame)
//! ```
//!
//! K δ^{3/2} derives from the energy A K δ^{5/2}/(5/2); C δ̇|δ̇| is the paper's damping and
//! Hunt–Crossley's χ K δ^{3/2} δ̇ is the option that damps chatter (docs/method.md §4). Friction is
//! Coulomb's, regularized below the slip speed v_s; μ_f = 0 by default.
//! The force on the tank is −A f at the wall point r_p − δ ν (eq. 24–25).
//!
//! Tangent (tank frame), with H = ∇²δ = ∂ν/∂u and ∂δ̇/∂u = H u̇:
//! ∂f_n/∂u = −φ_δ ν νᵀ − φ_δ̇ ν (H u̇)ᵀ − φ H,  ∂f_n/∂u̇ = −φ_δ̇ ν νᵀ, and the friction
//! terms by the chain rule through φ, ν and v_t. In the world: ∂f_w/∂r = A(∂f/∂u Aᵀ +
//! ∂f/∂u̇ Ȧᵀ), ∂f_w/∂ṙ = A ∂f/∂u̇ Aᵀ.

use super::motion::TankKinematics;
use super::{Penetration, TankShape};
use nalgebra::{Matrix3, Vector3};

/// The contact law's coefficients (per unit area; see `config::ContactParameters`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// K [Pa/m^1.5].
    pub stiffness: f64,
    /// C [Pa·s²/m²].
    pub damping: f64,
    /// χ [s/m].
    pub hunt_crossley: f64,
    /// μ_f \[1\].
    pub friction: f64,
    /// v_s [m/s].
    pub slip_speed: f64,
}

/// The contact of one sample point with one wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointContact {
    /// Force on the liquid at the point, world frame \[N\].
    pub force: Vector3<f64>,
    /// Where the equal and opposite force acts on the tank (the wall point), world \[m\].
    pub wall_point: Vector3<f64>,
    /// Penetration δ \[m\].
    pub depth: f64,
    /// Contact energy A K δ^{5/2}/(5/2) \[J\].
    pub energy: f64,
    /// ∂force/∂r_p (world).
    pub stiffness: Matrix3<f64>,
    /// ∂force/∂ṙ_p (world).
    pub damping: Matrix3<f64>,
}

/// What a force evaluation needs of a [`PointContact`]: the same numbers, without the
/// tangents.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointForce {
    /// Force on the liquid at the point, world frame \[N\].
    pub force: Vector3<f64>,
    /// Where the equal and opposite force acts on the tank (the wall point), world \[m\].
    pub wall_point: Vector3<f64>,
    /// Penetration δ \[m\].
    pub depth: f64,
    /// Contact energy A K δ^{5/2}/(5/2) \[J\].
    pub energy: f64,
}

/// The wall contacts of one sample point (at most two: the cylinder and a flat end).
#[derive(Clone, Copy, Debug, Default)]
pub struct PointForces {
    contacts: [PointForce; 2],
    len: usize,
}

impl PointForces {
    /// The contacts, in the order of [`ContactLaw::point_contacts`].
    pub fn as_slice(&self) -> &[PointForce] {
        &self.contacts[..self.len]
    }
}

/// One wall's contact of a point, tank frame, with what its tangent needs
/// (`ContactLaw::wall_contact`).
struct WallContact {
    /// φ > 0: the wall presses (else no force, the clamp of eq. 19).
    pressed: bool,
    /// δ̇ = ν·u̇.
    rate: f64,
    /// φ and its derivatives by δ and δ̇ (before the clamp) \[N, N/m, N s/m\].
    phi: f64,
    phi_depth: f64,
    phi_rate: f64,
    /// Force on the liquid, tank frame (meaningful where `pressed`).
    force: Vector3<f64>,
    /// v_t and the regularized slip speed √(|v_t|² + v_s²) (1 without friction).
    tangential: Vector3<f64>,
    slip: f64,
    wall_point: Vector3<f64>,
    energy: f64,
}

/// The tank's pose and rates as the contact law needs them, computed once per force
/// evaluation instead of once per sample point.
#[derive(Clone, Copy, Debug)]
pub struct WallFrame {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// A (tank to world).
    pub rotation: Matrix3<f64>,
    /// Aᵀ.
    pub rotation_t: Matrix3<f64>,
    /// Ȧᵀ.
    pub rotation_rate_t: Matrix3<f64>,
}

impl WallFrame {
    pub fn new(tank: &TankKinematics) -> Self {
        WallFrame {
            position: tank.position,
            velocity: tank.velocity,
            rotation: tank.rotation,
            rotation_t: tank.rotation.transpose(),
            rotation_rate_t: tank.rotation_rate().transpose(),
        }
    }
}

impl ContactLaw {
    /// Normal pressure φ/A and its partial derivatives by δ and δ̇ (before the clamp).
    fn normal_pressure(&self, depth: f64, rate: f64) -> (f64, f64, f64) {
        let d15 = depth * depth.sqrt();
        let elastic = self.stiffness * d15;
        let p = elastic * (1.0 + self.hunt_crossley * rate) + self.damping * rate * rate.abs();
        let p_depth = 1.5 * self.stiffness * depth.sqrt() * (1.0 + self.hunt_crossley * rate);
        let p_rate = elastic * self.hunt_crossley + 2.0 * self.damping * rate.abs();
        (p, p_depth, p_rate)
    }

    /// The contact with one penetrated wall (depth δ, normal ν) of the point u moving at u̇
    /// (tank frame), shared by [`ContactLaw::point_forces`] and
    /// [`ContactLaw::point_contacts`].
    #[allow(clippy::too_many_arguments)]
    fn wall_contact(
        &self,
        tank: &WallFrame,
        area: f64,
        u: &Vector3<f64>,
        udot: &Vector3<f64>,
        depth: f64,
        nu: &Vector3<f64>,
    ) -> WallContact {
        let rate = nu.dot(udot);
        let (p, p_d, p_r) = self.normal_pressure(depth, rate);
        let energy = area * self.stiffness * depth * depth * depth.sqrt() / 2.5;
        let wall_point = tank.position + tank.rotation * (u - depth * nu);
        let phi = area * p;
        let mut force = -phi * nu;
        let vt = udot - rate * nu;
        let slip = if self.friction > 0.0 {
            (vt.norm_squared() + self.slip_speed * self.slip_speed).sqrt()
        } else {
            1.0
        };
        if self.friction > 0.0 {
            force -= self.friction * phi * vt / slip;
        }
        WallContact {
            pressed: p > 0.0,
            rate,
            phi,
            phi_depth: area * p_d,
            phi_rate: area * p_r,
            force,
            tangential: vt,
            slip,
            wall_point,
            energy,
        }
    }

    /// The forces of [`ContactLaw::point_contacts`] without the tangents, for a force
    /// evaluation: on fixed-size values instead of vectors of tangent-carrying contacts.
    pub fn point_forces(
        &self,
        shape: &TankShape,
        tank: &WallFrame,
        area: f64,
        r: &Vector3<f64>,
        rdot: impl FnOnce() -> Vector3<f64>,
    ) -> PointForces {
        let mut out = PointForces::default();
        let at = tank.rotation_t;
        let rel = r - tank.position;
        let u = at * rel;
        let walls = shape.wall_normals(&u);
        if walls.as_slice().is_empty() {
            return out;
        }
        let udot = at * (rdot() - tank.velocity) + tank.rotation_rate_t * rel;
        for &(depth, nu) in walls.as_slice() {
            let c = self.wall_contact(tank, area, &u, &udot, depth, &nu);
            let force = if c.pressed { tank.rotation * c.force } else { Vector3::zeros() };
            out.contacts[out.len] =
                PointForce { force, wall_point: c.wall_point, depth, energy: c.energy };
            out.len += 1;
        }
        out
    }

    /// Contacts of a sample point of tributary area `area` at r with the walls of the tank in
    /// `frame`; its velocity ṙ comes from `rdot`, called only for a point that penetrates a
    /// wall (the points inside the tank, near the free surface, skip it: up to 158 of the
    /// default mesh's 352 in the lateral scene); the tangents are computed when
    /// `with_tangent`.
    #[allow(clippy::too_many_arguments)]
    pub fn point_contacts(
        &self,
        shape: &TankShape,
        tank: &WallFrame,
        area: f64,
        r: &Vector3<f64>,
        rdot: impl FnOnce() -> Vector3<f64>,
        with_tangent: bool,
        walls: &mut Vec<Penetration>,
        out: &mut Vec<PointContact>,
    ) {
        out.clear();
        let at = tank.rotation_t;
        let rel = r - tank.position;
        let u = at * rel;
        shape.penetrations(&u, with_tangent, walls);
        if walls.is_empty() {
            return;
        }
        let adot_t = tank.rotation_rate_t;
        let udot = at * (rdot() - tank.velocity) + adot_t * rel;
        for wall in walls.iter() {
            let nu = wall.normal;
            let c = self.wall_contact(tank, area, &u, &udot, wall.depth, &nu);
            let (wall_point, energy) = (c.wall_point, c.energy);
            if !c.pressed {
                out.push(PointContact {
                    force: Vector3::zeros(),
                    wall_point,
                    depth: wall.depth,
                    energy,
                    stiffness: Matrix3::zeros(),
                    damping: Matrix3::zeros(),
                });
                continue;
            }
            let WallContact { rate, phi, phi_depth: phi_d, phi_rate: phi_r, .. } = c;
            let (f, vt, s) = (c.force, c.tangential, c.slip);
            let (mut k_u, mut k_udot) = (Matrix3::zeros(), Matrix3::zeros());
            if with_tangent {
                let h = wall.hessian;
                let drate_du = h * udot; // ∂δ̇/∂u (H symmetric)
                let dphi_du = phi_d * nu + phi_r * drate_du;
                let dphi_dudot = phi_r * nu;
                k_u = -nu * dphi_du.transpose() - phi * h;
                k_udot = -nu * dphi_dudot.transpose();
                if self.friction > 0.0 {
                    let mu = self.friction;
                    let proj = Matrix3::identity() - nu * nu.transpose();
                    // ∂v_t/∂u̇ = P; ∂v_t/∂u = −(ν (H u̇)ᵀ + δ̇ H)
                    let dvt_du = -(nu * drate_du.transpose() + rate * h);
                    let dir = vt / s;
                    let ddir_dvt = (Matrix3::identity() - dir * dir.transpose()) / s;
                    k_u -= mu * (dir * dphi_du.transpose() + phi * ddir_dvt * dvt_du);
                    k_udot -= mu * (dir * dphi_dudot.transpose() + phi * ddir_dvt * proj);
                }
            }
            let a = tank.rotation;
            // the world tangents only when asked for (a force evaluation skips the products)
            let (stiffness, damping) = if with_tangent {
                (a * (k_u * at + k_udot * adot_t), a * k_udot * at)
            } else {
                (Matrix3::zeros(), Matrix3::zeros())
            };
            out.push(PointContact {
                force: a * f,
                wall_point,
                depth: wall.depth,
                energy,
                stiffness,
                damping,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinematics() -> TankKinematics {
        TankKinematics::from_channels(
            &[0.3, -0.2, 0.1, 0.05, -0.03, 0.2],
            &[0.5, 1.0, -0.2, 0.3, 0.1, -0.4],
        )
    }

    fn total_force(
        law: &ContactLaw,
        shape: &TankShape,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> (Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
        let (mut walls, mut out) = (Vec::new(), Vec::new());
        law.point_contacts(
            shape,
            &WallFrame::new(&kinematics()),
            0.7,
            r,
            || *v,
            true,
            &mut walls,
            &mut out,
        );
        out.iter().fold((Vector3::zeros(), Matrix3::zeros(), Matrix3::zeros()), |acc, c| {
            (acc.0 + c.force, acc.1 + c.stiffness, acc.2 + c.damping)
        })
    }

    /// The force evaluation's lean path gives the contacts' numbers to the bit, for points
    /// inside, beyond the cylinder, at a flat end's corner (two walls) and in an ellipsoidal
    /// head, with and without damping and friction, the tank moving.
    #[test]
    fn point_forces_are_point_contacts_without_the_tangents() {
        let laws = [
            ContactLaw {
                stiffness: 1e8,
                damping: 0.0,
                hunt_crossley: 0.0,
                friction: 0.0,
                slip_speed: 1e-3,
            },
            ContactLaw {
                stiffness: 1e8,
                damping: 3e5,
                hunt_crossley: 300.0,
                friction: 0.3,
                slip_speed: 0.05,
            },
        ];
        let kin = kinematics();
        let frame = WallFrame::new(&kin);
        let (mut contacts, mut corners) = (0, 0);
        for law in &laws {
            for a in [0.0, 0.5] {
                let shape = TankShape { radius: 1.4, half_length: 6.0, head_depth: a };
                for k in 0..400 {
                    let t = k as f64;
                    // inside and up to 3 cm out, along the cylinder and past both ends
                    let local = Vector3::new(
                        6.2 * (0.37 * t).sin(),
                        1.43 * (0.91 * t).cos(),
                        1.43 * (1.3 * t).sin(),
                    );
                    let r = kin.position + kin.rotation * local;
                    let v = Vector3::new((0.3 * t).sin(), (0.7 * t).cos(), -0.2 * (1.1 * t).sin());
                    let (mut walls, mut reference) = (Vec::new(), Vec::new());
                    law.point_contacts(
                        &shape,
                        &frame,
                        0.7,
                        &r,
                        || v,
                        false,
                        &mut walls,
                        &mut reference,
                    );
                    let lean = law.point_forces(&shape, &frame, 0.7, &r, || v);
                    assert_eq!(lean.as_slice().len(), reference.len(), "point {k}");
                    corners += usize::from(reference.len() == 2);
                    for (l, c) in lean.as_slice().iter().zip(&reference) {
                        assert_eq!(
                            (l.force, l.wall_point, l.depth, l.energy),
                            (c.force, c.wall_point, c.depth, c.energy),
                            "point {k}"
                        );
                        contacts += 1;
                    }
                }
            }
        }
        assert!(contacts > 400 && corners > 10, "{contacts} contacts, {corners} corners");
    }

    /// The contact tangents agree with central differences of the contact force, for every
    /// wall and with all damping and friction terms on.
    #[test]
    fn contact_tangent_matches_finite_differences() {
        let law = ContactLaw {
            stiffness: 1e8,
            damping: 3e5,
            hunt_crossley: 0.4,
            friction: 0.3,
            slip_speed: 0.05,
        };
        let kin = kinematics();
        for (a, local) in [
            (0.0, Vector3::new(1.0, 0.9, -1.12)),
            (0.0, Vector3::new(6.01, 0.2, -0.5)),
            (0.5, Vector3::new(6.3, 0.7, -1.15)),
        ] {
            let shape = TankShape { radius: 1.4, half_length: 6.0, head_depth: a };
            let r = kin.position + kin.rotation * local;
            let v = kin.velocity
                + kin.angular_velocity.cross(&(r - kin.position))
                + Vector3::new(0.02, -0.04, 0.03);
            let (f, k, c) = total_force(&law, &shape, &r, &v);
            assert!(f.norm() > 0.0);
            let (h, hv) = (1e-7, 1e-6);
            for j in 0..3 {
                let mut rp = r;
                let mut rm = r;
                rp[j] += h;
                rm[j] -= h;
                let fd = (total_force(&law, &shape, &rp, &v).0
                    - total_force(&law, &shape, &rm, &v).0)
                    / (2.0 * h);
                assert!(
                    (fd - k.column(j)).norm() < 1e-5 * k.norm(),
                    "a {a}: dF/dr{j} {fd:?} vs {:?}",
                    k.column(j)
                );
                let mut vp = v;
                let mut vm = v;
                vp[j] += hv;
                vm[j] -= hv;
                let fd = (total_force(&law, &shape, &r, &vp).0
                    - total_force(&law, &shape, &r, &vm).0)
                    / (2.0 * hv);
                assert!((fd - c.column(j)).norm() < 1e-5 * c.norm().max(1.0), "a {a}: dF/dv{j}");
            }
        }
    }

    /// The elastic contact force is minus the gradient of the contact energy.
    #[test]
    fn velocity_is_asked_for_only_at_penetrating_points() {
        let law = ContactLaw {
            stiffness: 1e8,
            damping: 3e5,
            hunt_crossley: 0.4,
            friction: 0.0,
            slip_speed: 0.05,
        };
        let shape = TankShape { radius: 1.4, half_length: 6.0, head_depth: 0.5 };
        let tank = kinematics();
        let (mut walls, mut out) = (Vec::new(), Vec::new());
        for (local, penetrating) in [
            (Vector3::new(1.0, 0.3, -1.0), false),
            (Vector3::new(6.3, 0.0, -0.5), false),
            (Vector3::new(1.0, 0.9, -1.12), true),
            (Vector3::new(6.3, 0.7, -1.15), true),
        ] {
            let r = tank.position + tank.rotation * local;
            let mut asked = false;
            law.point_contacts(
                &shape,
                &WallFrame::new(&tank),
                0.7,
                &r,
                || {
                    asked = true;
                    tank.velocity
                },
                false,
                &mut walls,
                &mut out,
            );
            assert_eq!(asked, penetrating, "{local:?}");
            assert_eq!(out.is_empty(), !penetrating, "{local:?}");
        }
    }

    #[test]
    fn elastic_force_is_gradient_of_contact_energy() {
        let law = ContactLaw {
            stiffness: 1e8,
            damping: 0.0,
            hunt_crossley: 0.0,
            friction: 0.0,
            slip_speed: 1e-3,
        };
        let shape = TankShape { radius: 1.4, half_length: 6.0, head_depth: 0.5 };
        let tank = TankKinematics::at_rest(&[0.0, 0.0, 0.0, 0.1, 0.0, 0.0]);
        let energy = |r: &Vector3<f64>| {
            let (mut w, mut out) = (Vec::new(), Vec::new());
            law.point_contacts(
                &shape,
                &WallFrame::new(&tank),
                0.7,
                r,
                Vector3::zeros,
                false,
                &mut w,
                &mut out,
            );
            out.iter().map(|c| c.energy).sum::<f64>()
        };
        let r = tank.rotation * Vector3::new(6.2, 0.6, -1.2);
        let (mut w, mut out) = (Vec::new(), Vec::new());
        law.point_contacts(
            &shape,
            &WallFrame::new(&tank),
            0.7,
            &r,
            Vector3::zeros,
            false,
            &mut w,
            &mut out,
        );
        let h = 1e-7;
        for j in 0..3 {
            let mut p = r;
            let mut m = r;
            p[j] += h;
            m[j] -= h;
            let fd = -(energy(&p) - energy(&m)) / (2.0 * h);
            assert!((fd - out[0].force[j]).abs() < 1e-6 * out[0].force.norm());
        }
    }
}
