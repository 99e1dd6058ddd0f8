//! The rigid tank in its own frame: a cylinder of radius R along x, |x| ≤ L/2, closed by
//! semi-ellipsoidal heads of semi-axes (a, R, R) (flat ends for a = 0), and the penetration
//! of a point into its wall (paper §4, eq. 22, 26).
//!
//! Queries are written in the tank frame (rapier/parry style); [`contact`] applies the pose.
//! For each wall the query returns the penetration depth δ > 0 (the distance outside the
//! wall), the outward unit normal ν = ∇δ, and the Hessian ∇²δ = ∂ν/∂u used by the tangent:
//! - cylinder (paper eq. 22): δ = ρ − R, ρ = √(u₂² + u₃²), ν = (0, u₂, u₃)/ρ,
//!   ∇²δ = (P_⊥ − ννᵀ)/ρ with P_⊥ = diag(0, 1, 1);
//! - flat end at x = ±L/2: δ = ±u₁ − L/2, ν = ±e_x, ∇²δ = 0;
//! - ellipsoidal head: the paper projects radially from the head centre (eq. 26); that is
//!   neither the distance nor consistent with its normal for flat heads, so we use the exact
//!   closest point on the ellipse in the meridian plane (safeguarded Newton), for which
//!   ν = ∇δ holds and the contact force is conservative. ∇²δ = Σ κ_i/(1 + κ_i δ) t_i t_iᵀ
//!   over the principal directions (meridian and parallel) with curvatures κ_i.

pub mod contact;
pub mod motion;

use nalgebra::{Matrix3, Vector3};

/// The tank's inner surface in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TankShape {
    /// R \[m\].
    pub radius: f64,
    /// L/2 \[m\].
    pub half_length: f64,
    /// a \[m\] (0 = flat ends).
    pub head_depth: f64,
}

/// A point outside the wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penetration {
    /// δ > 0 \[m\].
    pub depth: f64,
    /// Outward unit normal ν = ∇δ (tank frame).
    pub normal: Vector3<f64>,
    /// ∇²δ = ∂ν/∂u [1/m].
    pub hessian: Matrix3<f64>,
}

/// At most two penetrated walls of one point, depth δ and outward normal ν each
/// ([`TankShape::wall_normals`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct WallNormals {
    walls: [(f64, Vector3<f64>); 2],
    len: usize,
}

impl WallNormals {
    fn push(&mut self, depth: f64, normal: Vector3<f64>) {
        self.walls[self.len] = (depth, normal);
        self.len += 1;
    }

    /// The walls, in the order of [`TankShape::penetrations`].
    pub fn as_slice(&self) -> &[(f64, Vector3<f64>)] {
        &self.walls[..self.len]
    }
}

impl TankShape {
    /// The walls that the point u (tank frame) penetrates: at most two (the cylinder and a
    /// flat end, at the corner of a flat-ended tank). The cylinder's Hessian only
    /// `with_hessian` (a force needs depth and normal alone; the flat ends and heads always
    /// carry theirs).
    pub fn penetrations(&self, u: &Vector3<f64>, with_hessian: bool, out: &mut Vec<Penetration>) {
        out.clear();
        let beyond = u.x.abs() - self.half_length;
        if self.head_depth > 0.0 && beyond > 0.0 {
            let rho = (u.y * u.y + u.z * u.z).sqrt();
            out.extend(self.head_penetration(u, beyond, rho));
            return;
        }
        for &(depth, normal) in self.wall_normals(u).as_slice() {
            // the cylinder's normal is radial (no axial part), a flat end's axial
            let hessian = if with_hessian && normal.x == 0.0 {
                let rho = (u.y * u.y + u.z * u.z).sqrt();
                let perp = Matrix3::from_diagonal(&Vector3::new(0.0, 1.0, 1.0));
                (perp - normal * normal.transpose()) / rho
            } else {
                Matrix3::zeros()
            };
            out.push(Penetration { depth, normal, hessian });
        }
    }

    /// The walls that the point u (tank frame) penetrates, depth and normal only (what a
    /// force evaluation needs; [`TankShape::penetrations`] adds the Hessians), without a
    /// vector.
    pub fn wall_normals(&self, u: &Vector3<f64>) -> WallNormals {
        let mut out = WallNormals::default();
        let rho = (u.y * u.y + u.z * u.z).sqrt();
        let beyond = u.x.abs() - self.half_length;
        if self.head_depth <= 0.0 || beyond <= 0.0 {
            if rho > self.radius {
                out.push(rho - self.radius, Vector3::new(0.0, u.y / rho, u.z / rho));
            }
            if self.head_depth <= 0.0 && beyond > 0.0 {
                out.push(beyond, Vector3::new(u.x.signum(), 0.0, 0.0));
            }
        } else if let Some(p) = self.head_penetration(u, beyond, rho) {
            out.push(p.depth, p.normal);
        }
        out
    }

    /// The largest depth δ over the walls the point u (tank frame) penetrates, 0 inside: the
    /// largest `depth` of [`TankShape::penetrations`], without the normals and Hessians (for
    /// measuring many points, [`crate::output::surface`]).
    pub fn largest_depth(&self, u: &Vector3<f64>) -> f64 {
        let beyond = u.x.abs() - self.half_length;
        let rho = (u.y * u.y + u.z * u.z).sqrt();
        if self.head_depth <= 0.0 || beyond <= 0.0 {
            let cylinder = (rho - self.radius).max(0.0);
            if self.head_depth <= 0.0 {
                cylinder.max(beyond)
            } else {
                cylinder
            }
        } else {
            self.head_penetration(u, beyond, rho).map_or(0.0, |p| p.depth)
        }
    }

    /// Closest point on the head ellipse (a along x, R radial) in the meridian plane.
    fn head_penetration(&self, u: &Vector3<f64>, xp: f64, rho: f64) -> Option<Penetration> {
        let (a, r) = (self.head_depth, self.radius);
        if (xp / a).powi(2) + (rho / r).powi(2) <= 1.0 {
            return None;
        }
        // parameter t of P(t) = (a cos t, R sin t), t ∈ [0, π/2]; root of
        // g(t) = (R² − a²) sin t cos t + a x' sin t − R ρ cos t (g(0) ≤ 0 ≤ g(π/2))
        let g = |t: f64| (r * r - a * a) * t.sin() * t.cos() + a * xp * t.sin() - r * rho * t.cos();
        let dg = |t: f64| (r * r - a * a) * (2.0 * t).cos() + a * xp * t.cos() + r * rho * t.sin();
        let (mut lo, mut hi) = (0.0f64, std::f64::consts::FRAC_PI_2);
        let mut t = (rho * a).atan2(xp * r).clamp(lo, hi);
        for _ in 0..60 {
            let gt = g(t);
            if gt < 0.0 {
                lo = t
            } else {
                hi = t
            }
            let d = dg(t);
            let mut next = if d != 0.0 { t - gt / d } else { 0.5 * (lo + hi) };
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - t).abs() < 1e-15 {
                t = next;
                break;
            }
            t = next;
        }
        let (st, ct) = t.sin_cos();
        let (xc, rc) = (a * ct, r * st);
        // meridian-plane outward normal ∝ (x/a², ρ/R²)
        let (nx, nr) = (xc / (a * a), rc / (r * r));
        let nn = (nx * nx + nr * nr).sqrt();
        let (nx, nr) = (nx / nn, nr / nn);
        let depth = (xp - xc) * nx + (rho - rc) * nr;
        let radial = if rho > 0.0 {
            Vector3::new(0.0, u.y / rho, u.z / rho)
        } else {
            Vector3::new(0.0, 0.0, -1.0)
        };
        let sx = u.x.signum();
        let normal = Vector3::new(sx * nx, 0.0, 0.0) + nr * radial;
        // principal curvatures: meridian κ1 = aR / (a² sin²t + R² cos²t)^{3/2}; parallel κ2 = n_ρ/ρ_c
        let k1 = a * r / (a * a * st * st + r * r * ct * ct).powf(1.5);
        let tangent_meridian = Vector3::new(-sx * nr, 0.0, 0.0) + nx * radial;
        let mut hessian = k1 / (1.0 + k1 * depth) * tangent_meridian * tangent_meridian.transpose();
        if rho > 0.0 && rc > 0.0 {
            let k2 = nr / rc;
            let azimuth = Vector3::new(0.0, -radial.z, radial.y);
            hessian += k2 / (1.0 + k2 * depth) * azimuth * azimuth.transpose();
        }
        Some(Penetration { depth, normal, hessian })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(a: f64) -> TankShape {
        TankShape { radius: 1.4, half_length: 6.0, head_depth: a }
    }

    fn single(s: &TankShape, u: Vector3<f64>) -> Option<Penetration> {
        let mut v = Vec::new();
        s.penetrations(&u, true, &mut v);
        v.first().copied()
    }

    /// ν = ∇δ and ∂ν/∂u = ∇²δ, by central differences, on every wall.
    #[test]
    fn normal_and_hessian_are_derivatives_of_depth() {
        let cases = [
            (shape(0.0), Vector3::new(1.0, 0.9, -1.2)),
            (shape(0.0), Vector3::new(6.05, 0.2, -0.5)),
            (shape(0.5), Vector3::new(6.3, 0.7, -1.15)),
            (shape(0.5), Vector3::new(-6.55, -0.1, -0.3)),
            (shape(0.13), Vector3::new(6.1, 0.4, -1.37)),
        ];
        for (s, u) in cases {
            let p = single(&s, u).expect("penetrating");
            let h = 1e-6;
            for j in 0..3 {
                let mut up = u;
                let mut um = u;
                up[j] += h;
                um[j] -= h;
                let (pp, pm) = (single(&s, up).unwrap(), single(&s, um).unwrap());
                let fd = (pp.depth - pm.depth) / (2.0 * h);
                assert!(
                    (fd - p.normal[j]).abs() < 1e-7,
                    "dδ/du{j} at {u:?}: {fd} vs {}",
                    p.normal[j]
                );
                let dn = (pp.normal - pm.normal) / (2.0 * h);
                assert!(
                    (dn - p.hessian.column(j)).norm() < 1e-6,
                    "dν/du{j} at {u:?}: {dn:?} vs {:?}",
                    p.hessian.column(j)
                );
            }
        }
    }

    #[test]
    fn heads_meet_the_cylinder_continuously() {
        let s = shape(0.5);
        let inside = Vector3::new(6.0 - 1e-9, 0.0, -1.41);
        let outside = Vector3::new(6.0 + 1e-9, 0.0, -1.41);
        let (a, b) = (single(&s, inside).unwrap(), single(&s, outside).unwrap());
        assert!((a.depth - b.depth).abs() < 1e-7 && (a.normal - b.normal).norm() < 1e-6);
        assert!(single(&s, Vector3::new(6.4, 0.0, -0.5)).is_none(), "inside the head");
        assert!(single(&s, Vector3::new(0.0, 0.3, -1.3)).is_none(), "inside the cylinder");
    }

    /// largest_depth is the largest depth of penetrations (0 inside) on a grid of points
    /// around both ends, the cylinder and the corners, for flat ends and heads.
    #[test]
    fn largest_depth_is_the_deepest_penetration() {
        let mut walls = Vec::new();
        for s in [shape(0.0), shape(0.5), shape(0.13)] {
            for i in 0..=40 {
                for j in 0..=12 {
                    for k in 0..=12 {
                        let u = Vector3::new(
                            -7.0 + 0.35 * i as f64,
                            -1.6 + 0.27 * j as f64,
                            -1.55 + 0.26 * k as f64,
                        );
                        s.penetrations(&u, false, &mut walls);
                        let deepest = walls.iter().map(|w| w.depth).fold(0.0, f64::max);
                        assert_eq!(s.largest_depth(&u), deepest, "{s:?} at {u:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn flat_corner_touches_two_walls() {
        let mut v = Vec::new();
        shape(0.0).penetrations(&Vector3::new(-6.01, 0.0, -1.45), true, &mut v);
        assert_eq!(v.len(), 2);
    }
}
