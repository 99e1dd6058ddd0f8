//! The 32 scalar shape functions of the ANCF 8-node brick ("3843") and their derivatives.
//!
//! Paper eq. 12 (Olshevskiy, Dmitrochenko & Kim 2014), with ξ = x/a, η = y/b, ζ = z/c ∈ \[0,1\]
//! and (ξ_k, η_k, ζ_k) ∈ {0,1}³ the corner of node k:
//!
//! ```text
//! S^{k,1} = (−1)^{1+ξk+ηk+ζk} (ξ+ξk−1)(η+ηk−1)(ζ+ζk−1)
//!           · (1 + (ξ−ξk)(1−2ξ) + (η−ηk)(1−2η) + (ζ−ζk)(1−2ζ))
//! S^{k,2} = (−1)^{ηk+ζk} a ξ^{ξk+1}(ξ−1)^{2−ξk} η^{ηk}(η−1)^{1−ηk} ζ^{ζk}(ζ−1)^{1−ζk}
//! S^{k,3} = (−1)^{ξk+ζk} b ξ^{ξk}(ξ−1)^{1−ξk} η^{ηk+1}(η−1)^{2−ηk} ζ^{ζk}(ζ−1)^{1−ζk}
//! S^{k,4} = (−1)^{ξk+ηk} c ξ^{ξk}(ξ−1)^{1−ξk} η^{ηk}(η−1)^{1−ηk} ζ^{ζk+1}(ζ−1)^{2−ζk}
//! ```
//!
//! Erratum (docs/method.md §1): the paper prints (−1)^{ηk+ξk} for S^{k,2}; the correct sign is
//! (−1)^{ηk+ζk}, the pattern of S^{k,3} and S^{k,4}. The Hermite property test below fails
//! with the printed sign.
//!
//! Each factor is a 1D polynomial of one coordinate, so every function and derivative is a
//! product of three 1D factors; the code evaluates the 1D factors and their derivatives once.

use super::{NODE_CORNERS, SHAPE_FUNCTIONS};
use nalgebra::SMatrix;

/// 32 shape-function values.
pub type ShapeValues = [f64; SHAPE_FUNCTIONS];
/// Derivatives ∂s_a/∂x_j with respect to the element's parameter coordinates (x = aξ, …).
pub type ShapeGradients = SMatrix<f64, SHAPE_FUNCTIONS, 3>;

/// 1D factors of one coordinate t ∈ [0,1] for a node at t_k ∈ {0,1}:
/// `lin` = t^{tk}(t−1)^{1−tk} (times (−1)^{…} handled by the caller),
/// `cub` = t^{tk+1}(t−1)^{2−tk}, and `pos` = (t + tk − 1) for S^{k,1}.
#[derive(Clone, Copy)]
struct Factors {
    lin: f64,
    dlin: f64,
    cub: f64,
    dcub: f64,
}

fn factors(t: f64, tk: u8) -> Factors {
    if tk == 0 {
        // lin = t − 1, cub = t (t − 1)²
        Factors {
            lin: t - 1.0,
            dlin: 1.0,
            cub: t * (t - 1.0) * (t - 1.0),
            dcub: (t - 1.0) * (3.0 * t - 1.0),
        }
    } else {
        // lin = t, cub = t² (t − 1)
        Factors { lin: t, dlin: 1.0, cub: t * t * (t - 1.0), dcub: t * (3.0 * t - 2.0) }
    }
}

fn sign(exponent: u8) -> f64 {
    if exponent.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }
}

/// Values and parameter-coordinate derivatives of the 32 shape functions at natural
/// coordinates (ξ, η, ζ) of an element with edge lengths `size` = (a, b, c).
/// Shape function index: 4 k + m for node k and m = 0 (position), 1, 2, 3 (gradients x, y, z).
pub fn shape_functions(
    xi: [f64; 3],
    size: [f64; 3],
    values: &mut ShapeValues,
    gradients: &mut ShapeGradients,
) {
    let [a, b, c] = size;
    let [x, y, z] = xi;
    for (k, corner) in NODE_CORNERS.iter().enumerate() {
        let [xk, yk, zk] = *corner;
        let fx = factors(x, xk);
        let fy = factors(y, yk);
        let fz = factors(z, zk);
        // S^{k,1}: product p = (ξ+ξk−1)(η+ηk−1)(ζ+ζk−1), blend q = 1 + Σ (t−tk)(1−2t)
        let s1 = sign(1 + xk + yk + zk);
        let (px, py, pz) = (x + xk as f64 - 1.0, y + yk as f64 - 1.0, z + zk as f64 - 1.0);
        let q = 1.0
            + (x - xk as f64) * (1.0 - 2.0 * x)
            + (y - yk as f64) * (1.0 - 2.0 * y)
            + (z - zk as f64) * (1.0 - 2.0 * z);
        let dq = |t: f64, tk: u8| (1.0 - 2.0 * t) - 2.0 * (t - tk as f64);
        let p = px * py * pz;
        values[4 * k] = s1 * p * q;
        gradients[(4 * k, 0)] = s1 * (py * pz * q + p * dq(x, xk)) / a;
        gradients[(4 * k, 1)] = s1 * (px * pz * q + p * dq(y, yk)) / b;
        gradients[(4 * k, 2)] = s1 * (px * py * q + p * dq(z, zk)) / c;
        // S^{k,2}: a · cub(ξ) lin(η) lin(ζ)
        // sign (−1)^{ηk+ζk} (the erratum), factors exactly as printed
        let g2 = sign(yk + zk) * a;
        values[4 * k + 1] = g2 * fx.cub * fy.lin * fz.lin;
        gradients[(4 * k + 1, 0)] = g2 * fx.dcub * fy.lin * fz.lin / a;
        gradients[(4 * k + 1, 1)] = g2 * fx.cub * fy.dlin * fz.lin / b;
        gradients[(4 * k + 1, 2)] = g2 * fx.cub * fy.lin * fz.dlin / c;
        // S^{k,3}: b · lin(ξ) cub(η) lin(ζ)
        let g3 = sign(xk + zk) * b;
        values[4 * k + 2] = g3 * fx.lin * fy.cub * fz.lin;
        gradients[(4 * k + 2, 0)] = g3 * fx.dlin * fy.cub * fz.lin / a;
        gradients[(4 * k + 2, 1)] = g3 * fx.lin * fy.dcub * fz.lin / b;
        gradients[(4 * k + 2, 2)] = g3 * fx.lin * fy.cub * fz.dlin / c;
        // S^{k,4}: c · lin(ξ) lin(η) cub(ζ)
        let g4 = sign(xk + yk) * c;
        values[4 * k + 3] = g4 * fx.lin * fy.lin * fz.cub;
        gradients[(4 * k + 3, 0)] = g4 * fx.dlin * fy.lin * fz.cub / a;
        gradients[(4 * k + 3, 1)] = g4 * fx.lin * fy.dlin * fz.cub / b;
        gradients[(4 * k + 3, 2)] = g4 * fx.lin * fy.lin * fz.dcub / c;
    }
}

/// Shape-function values only.
pub fn shape_values(xi: [f64; 3], size: [f64; 3]) -> ShapeValues {
    let mut v = [0.0; SHAPE_FUNCTIONS];
    let mut g = ShapeGradients::zeros();
    shape_functions(xi, size, &mut v, &mut g);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    const SIZE: [f64; 3] = [1.3, 0.7, 2.1];

    fn eval(xi: [f64; 3]) -> (ShapeValues, ShapeGradients) {
        let mut v = [0.0; SHAPE_FUNCTIONS];
        let mut g = ShapeGradients::zeros();
        shape_functions(xi, SIZE, &mut v, &mut g);
        (v, g)
    }

    /// At node k: S^{k,1} = 1, ∂S^{k,2}/∂x = ∂S^{k,3}/∂y = ∂S^{k,4}/∂z = 1, all others 0.
    #[test]
    fn hermite_property_at_every_node() {
        for (k, corner) in NODE_CORNERS.iter().enumerate() {
            let xi = corner.map(|c| c as f64);
            let (v, g) = eval(xi);
            for a in 0..SHAPE_FUNCTIONS {
                let expect_v = if a == 4 * k { 1.0 } else { 0.0 };
                assert!((v[a] - expect_v).abs() < 1e-14, "value of s_{a} at node {k}");
                for j in 0..3 {
                    let expect = if a == 4 * k + 1 + j { 1.0 } else { 0.0 };
                    assert!(
                        (g[(a, j)] - expect).abs() < 1e-13,
                        "d s_{a}/dx_{j} at node {k}: {}",
                        g[(a, j)]
                    );
                }
            }
        }
    }

    #[test]
    fn position_functions_sum_to_one() {
        for xi in [[0.3, 0.6, 0.1], [0.9, 0.2, 0.55], [0.5, 0.5, 0.5]] {
            let (v, g) = eval(xi);
            let sum: f64 = (0..8).map(|k| v[4 * k]).sum();
            assert!((sum - 1.0).abs() < 1e-14);
            for j in 0..3 {
                let ds: f64 = (0..8).map(|k| g[(4 * k, j)]).sum();
                assert!(ds.abs() < 1e-13);
            }
        }
    }

    /// A linear field r = x is interpolated exactly (completeness of the gradient functions).
    #[test]
    fn linear_field_is_exact() {
        let xi = [0.21, 0.77, 0.42];
        let (v, _) = eval(xi);
        let x = [xi[0] * SIZE[0], xi[1] * SIZE[1], xi[2] * SIZE[2]];
        for j in 0..3 {
            // nodal value x_j at the corner, gradient e_j
            let mut r = 0.0;
            for (k, corner) in NODE_CORNERS.iter().enumerate() {
                r += v[4 * k] * corner[j] as f64 * SIZE[j] + v[4 * k + 1 + j];
            }
            assert!((r - x[j]).abs() < 1e-13);
        }
    }

    #[test]
    fn gradients_are_derivatives_of_values() {
        let xi = [0.31, 0.47, 0.83];
        let (_, g) = eval(xi);
        let h = 1e-6;
        for j in 0..3 {
            let mut p = xi;
            let mut m = xi;
            p[j] += h;
            m[j] -= h;
            let (vp, _) = eval(p);
            let (vm, _) = eval(m);
            for a in 0..SHAPE_FUNCTIONS {
                let fd = (vp[a] - vm[a]) / (2.0 * h * SIZE[j]);
                assert!((fd - g[(a, j)]).abs() < 1e-8, "a {a} j {j}");
            }
        }
    }
}
