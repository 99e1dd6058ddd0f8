//! A smooth map of the parameter box \[0,1\]³ onto the liquid of a partially filled tank.
//!
//! Tank frame: origin at the tank centre on its axis, x along the axis, z up. The liquid at
//! rest fills the tank below the free surface z_f = h − R.
//!
//! Cross-section (v, w) ↦ (y, z): a Coons patch (transfinite interpolation) of four boundary
//! curves of the circular segment {y² + z² ≤ R², z ≤ z_f}, with the fill half-angle α,
//! cos α = (R − h)/R, and arc points a(θ) = (R sin θ, −R cos θ) (θ from the bottom):
//! - bottom w = 0: a(θ), θ = −β + 2βv, with β = α/2;
//! - left v = 0: a(θ), θ = −β − (α − β)w; right v = 1: θ = β + (α − β)w;
//! - top w = 1 (the free surface): the chord y = R sin α (2v − 1), z = z_f.
//!
//! The segment has only two corners (the chord ends); the two lower corners of the box sit on
//! the smooth arc at θ = ±β, where the map's Jacobian is singular (the boundary turns by 180°
//! there). Only quadrature points, all interior, must have det J_0 > 0; the mesh checks it.
//!
//! Along the axis, x = (2u − 1)(L/2 + a g(y, z)): the liquid spans the cylinder and reaches
//! into both heads, whose surface is x = ±(L/2 + a√(1 − ρ²)), ρ² = (y² + z²)/R². The square
//! root has an infinite slope at the wall (ρ = 1), which no finite nodal gradient can carry,
//! so g is regularized, g = s (√(1 − ρ² + ε²) − ε)/(√(1 + ε²) − ε) with ε = 0.2, and the scale
//! s makes the liquid volume inside the heads exact (the mesh recalibrates s so that the
//! volume of its interpolated ANCF field is exact: the cubic field overshoots the steep
//! profile near the wall). Near the head–cylinder junction the mesh
//! then lies slightly inside the head; the static equilibrium solve lets the liquid settle
//! there against the wall before t = 0. With flat heads (a = 0) the map is exact.

use nalgebra::{Matrix3, Vector3};

/// Regularization of the head-depth profile (see the module doc).
const HEAD_EPSILON: f64 = 0.2;

/// The map of the parameter box onto the liquid region.
#[derive(Clone, Debug)]
pub struct LiquidMap {
    radius: f64,
    half_length: f64,
    head_depth: f64,
    free_surface: f64,
    alpha: f64,
    beta: f64,
    head_scale: f64,
}

impl LiquidMap {
    /// The map for radius R, cylinder length L, head semi-axis a and fill height h.
    pub fn new(radius: f64, cylinder_length: f64, head_depth: f64, fill_height: f64) -> Self {
        let alpha = ((radius - fill_height) / radius).clamp(-1.0, 1.0).acos();
        let mut map = LiquidMap {
            radius,
            half_length: 0.5 * cylinder_length,
            head_depth,
            free_surface: fill_height - radius,
            alpha,
            beta: 0.5 * alpha,
            head_scale: 1.0,
        };
        if head_depth > 0.0 {
            map.head_scale = map.exact_head_integral() / map.regularized_head_integral();
        }
        map
    }

    /// The same map with the head profile scaled by `scale` (1 = the exact-volume scale of the
    /// smooth map; the mesh recalibrates it for the volume of its interpolated field).
    pub fn with_head_scale(&self, scale: f64) -> Self {
        let mut map = self.clone();
        map.head_scale = scale;
        map
    }

    /// The scale of the regularized head profile.
    pub fn head_scale(&self) -> f64 {
        self.head_scale
    }

    /// Free-surface height z_f = h − R in the tank frame \[m\].
    pub fn free_surface(&self) -> f64 {
        self.free_surface
    }

    fn arc(&self, theta: f64) -> (Vector3<f64>, Vector3<f64>) {
        let r = self.radius;
        // (y, z) and d/dθ, embedded as (0, y, z)
        (
            Vector3::new(0.0, r * theta.sin(), -r * theta.cos()),
            Vector3::new(0.0, r * theta.cos(), r * theta.sin()),
        )
    }

    /// Cross-section point (0, y, z) and its derivatives with respect to v and w.
    pub fn section(&self, v: f64, w: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (a, b) = (self.alpha, self.beta);
        let half_chord = self.radius * a.sin();
        let (bot, dbot) = self.arc(-b + 2.0 * b * v);
        let dbot = dbot * 2.0 * b;
        let top = Vector3::new(0.0, half_chord * (2.0 * v - 1.0), self.free_surface);
        let dtop = Vector3::new(0.0, 2.0 * half_chord, 0.0);
        let (left, dleft) = self.arc(-b - (a - b) * w);
        let dleft = -dleft * (a - b);
        let (right, dright) = self.arc(b + (a - b) * w);
        let dright = dright * (a - b);
        let b0 = self.arc(-b).0;
        let b1 = self.arc(b).0;
        let t0 = Vector3::new(0.0, -half_chord, self.free_surface);
        let t1 = Vector3::new(0.0, half_chord, self.free_surface);
        let p = (1.0 - w) * bot + w * top + (1.0 - v) * left + v * right
            - ((1.0 - v) * (1.0 - w) * b0 + v * (1.0 - w) * b1 + (1.0 - v) * w * t0 + v * w * t1);
        let pv = (1.0 - w) * dbot + w * dtop - left + right
            - (-(1.0 - w) * b0 + (1.0 - w) * b1 - w * t0 + w * t1);
        let pw = -bot + top + (1.0 - v) * dleft + v * dright
            - (-(1.0 - v) * b0 - v * b1 + (1.0 - v) * t0 + v * t1);
        (p, pv, pw)
    }

    /// Unscaled regularized head profile g̃(ρ²) and dg̃/d(ρ²).
    fn head_profile(&self, rho2: f64) -> (f64, f64) {
        let e = HEAD_EPSILON;
        let norm = (1.0 + e * e).sqrt() - e;
        let root = (1.0 - rho2 + e * e).max(e * e * 1e-6).sqrt();
        ((root - e) / norm, -0.5 / (root * norm))
    }

    /// ∫∫ over the section of f(point) dA, by a 24×24 Gauss rule on the Coons patch.
    fn section_integral(&self, f: impl Fn(&Vector3<f64>) -> f64) -> f64 {
        let (x, w) = crate::element::quadrature::gauss_legendre_01(5);
        let n = 6; // 6 panels × 5 points per direction
        let mut sum = 0.0;
        for pi in 0..n {
            for pj in 0..n {
                for (xi, wi) in x.iter().zip(&w) {
                    for (xj, wj) in x.iter().zip(&w) {
                        let v = (pi as f64 + xi) / n as f64;
                        let ww = (pj as f64 + xj) / n as f64;
                        let (p, pv, pw) = self.section(v, ww);
                        let det = pv.y * pw.z - pv.z * pw.y;
                        sum += f(&p) * det.abs() * wi * wj / (n * n) as f64;
                    }
                }
            }
        }
        sum
    }

    fn exact_head_integral(&self) -> f64 {
        let r2 = self.radius * self.radius;
        self.section_integral(|p| (1.0 - (p.y * p.y + p.z * p.z) / r2).max(0.0).sqrt())
    }

    fn regularized_head_integral(&self) -> f64 {
        let r2 = self.radius * self.radius;
        self.section_integral(|p| self.head_profile((p.y * p.y + p.z * p.z) / r2).0)
    }

    /// Area of the liquid cross-section \[m²\] (by the same quadrature).
    pub fn section_area(&self) -> f64 {
        self.section_integral(|_| 1.0)
    }

    /// Point r(u, v, w) and its derivatives [r_u, r_v, r_w] (columns of ∂r/∂(u,v,w)).
    pub fn point(&self, u: f64, v: f64, w: f64) -> (Vector3<f64>, Matrix3<f64>) {
        let (p, pv, pw) = self.section(v, w);
        let r2 = self.radius * self.radius;
        let (mut g, mut dg) = (0.0, 0.0);
        if self.head_depth > 0.0 {
            let (g0, dg0) = self.head_profile((p.y * p.y + p.z * p.z) / r2);
            g = self.head_scale * g0;
            dg = self.head_scale * dg0;
        }
        let extent = self.half_length + self.head_depth * g;
        let s = 2.0 * u - 1.0;
        // d(extent)/dv = a dg/dρ² · 2 (y y_v + z z_v)/R²
        let dext_dv = self.head_depth * dg * 2.0 * (p.y * pv.y + p.z * pv.z) / r2;
        let dext_dw = self.head_depth * dg * 2.0 * (p.y * pw.y + p.z * pw.z) / r2;
        let point = Vector3::new(s * extent, p.y, p.z);
        let ru = Vector3::new(2.0 * extent, 0.0, 0.0);
        let rv = Vector3::new(s * dext_dv, pv.y, pv.z);
        let rw = Vector3::new(s * dext_dw, pw.y, pw.z);
        (point, Matrix3::from_columns(&[ru, rv, rw]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circular_segment_area(r: f64, h: f64) -> f64 {
        let alpha = ((r - h) / r).acos();
        r * r * (alpha - alpha.sin() * alpha.cos())
    }

    #[test]
    fn section_fills_the_circular_segment() {
        for h_over_d in [0.05, 0.3, 0.5, 0.7, 0.95] {
            let map = LiquidMap::new(1.4, 12.0, 0.0, h_over_d * 2.8);
            let exact = circular_segment_area(1.4, h_over_d * 2.8);
            let area = map.section_area();
            assert!(((area - exact) / exact).abs() < 1e-9, "h/D {h_over_d}: {area} vs {exact}");
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let map = LiquidMap::new(1.4, 12.0, 0.5, 1.0);
        let (u, v, w) = (0.8, 0.3, 0.6);
        let (_, d) = map.point(u, v, w);
        let h = 1e-6;
        for (j, (du, dv, dw)) in [(h, 0.0, 0.0), (0.0, h, 0.0), (0.0, 0.0, h)].iter().enumerate() {
            let (p, _) = map.point(u + du, v + dv, w + dw);
            let (m, _) = map.point(u - du, v - dv, w - dw);
            let fd = (p - m) / (2.0 * h);
            assert!((fd - d.column(j)).norm() < 1e-7, "column {j}");
        }
    }

    #[test]
    fn boundary_lies_on_the_wall_and_free_surface() {
        let map = LiquidMap::new(1.4, 12.0, 0.0, 1.9);
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            for (v, w) in [(t, 0.0), (0.0, t), (1.0, t)] {
                let (p, _, _) = map.section(v, w);
                assert!(((p.y * p.y + p.z * p.z).sqrt() - 1.4).abs() < 1e-12);
            }
            let (p, _, _) = map.section(t, 1.0);
            assert!((p.z - map.free_surface()).abs() < 1e-12);
        }
    }
}
