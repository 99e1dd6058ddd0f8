//! One brick element with its reference geometry: quadrature data, mass matrix, gravity.
//!
//! Curved reference configuration (paper §1.3, Fig. 1): the element lives on a straight
//! parameter box with edge lengths (a, b, c); its reference shape is r0 = ē0 s, with
//! J_0 = ∂r0/∂x. The deformation gradient is F = J_e J_0⁻¹ with J_e = ∂r/∂x = ē ∇_x s, so
//! F = ē (∇_x s J_0⁻¹) = ē ∇_X s, and dV0 = det J_0 dx. Each quadrature point stores
//! ∇_X s (32×3) and its weight w det J_0 a b c, so that every volume integral is a plain sum.

use super::quadrature::gauss_cube;
use super::shape::{shape_functions, ShapeGradients, ShapeValues};
use super::{ElementCoordinates, NODES, SHAPE_FUNCTIONS};
use nalgebra::{Matrix3, SMatrix};

/// Data of one quadrature point.
#[derive(Clone, Debug)]
pub struct QuadraturePoint {
    /// Reference-volume weight: Gauss weight × det J_0 × a b c \[m³\].
    pub weight: f64,
    /// ∇_X s: derivatives of the shape functions w.r.t. the reference position (32×3) [1/m].
    pub gradient: ShapeGradients,
    /// T = diag(1/a, 1/b, 1/c) J_0⁻¹ [1/m]: with the parent-domain gradients Φ = ∂φ/∂ξ of the
    /// unit box and the vector scales c_a (1, a, b, c per node), ∇_X s = diag(c) Φ T (the
    /// shape functions are c_a φ_a(ξ), shape.rs). Used by `batched_mesh`.
    pub parent_map: Matrix3<f64>,
}

/// The reference geometry of one brick and the quadrature data of its fluid forces.
#[derive(Clone, Debug)]
pub struct BrickElement {
    /// Global node numbers of the element's 8 nodes (in the order of `NODE_CORNERS`).
    pub nodes: [usize; NODES],
    /// Parameter-box edge lengths (a, b, c).
    pub size: [f64; 3],
    /// Points of the main quadrature (viscous stress; penalty unless `reduced` is used).
    pub points: Vec<QuadraturePoint>,
    /// 2×2×2 points for the reduced penalty rule.
    pub reduced_points: Vec<QuadraturePoint>,
    /// Reference volume V0 = ∫dV0 \[m³\] by the main quadrature.
    pub volume: f64,
    /// The element's linear pressure functions φ_i (1, X, Y, Z made orthonormal in
    /// L²(V0): Σ_q w_q φ_i φ_j = δ_ij) at each main point, for
    /// `FluidMaterial::dilatation_modulus`.
    pub pressure_basis: Vec<[f64; PRESSURE_FUNCTIONS]>,
}

/// Number of pressure functions per element of the linear-pressure rule.
pub const PRESSURE_FUNCTIONS: usize = 4;

/// Gram–Schmidt in the quadrature's inner product: rows (1, X, Y, Z) at each point become
/// orthonormal functions, Σ_q w_q φ_i(q) φ_j(q) = δ_ij.
fn orthonormal_linear_basis(
    weights: &[f64],
    positions: &[[f64; 3]],
) -> Vec<[f64; PRESSURE_FUNCTIONS]> {
    let mut basis: Vec<[f64; PRESSURE_FUNCTIONS]> =
        positions.iter().map(|x| [1.0, x[0], x[1], x[2]]).collect();
    for i in 0..PRESSURE_FUNCTIONS {
        for j in 0..i {
            let dot: f64 = basis.iter().zip(weights).map(|(b, w)| w * b[i] * b[j]).sum();
            for b in basis.iter_mut() {
                b[i] -= dot * b[j];
            }
        }
        let norm = basis.iter().zip(weights).map(|(b, w)| w * b[i] * b[i]).sum::<f64>().sqrt();
        for b in basis.iter_mut() {
            b[i] /= norm;
        }
    }
    basis
}

/// Why an element cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub struct DegenerateElement {
    pub natural_coordinates: [f64; 3],
    pub det_j0: f64,
}

/// det J_0 and ∇_X s at natural coordinates of a reference configuration.
pub fn reference_gradient(
    reference: &ElementCoordinates,
    size: [f64; 3],
    xi: [f64; 3],
) -> (f64, ShapeValues, ShapeGradients) {
    let mut values = [0.0; SHAPE_FUNCTIONS];
    let mut grad_x = ShapeGradients::zeros();
    shape_functions(xi, size, &mut values, &mut grad_x);
    let j0: Matrix3<f64> = reference * grad_x;
    let det = j0.determinant();
    let grad = match j0.try_inverse() {
        Some(inv) => grad_x * inv,
        None => ShapeGradients::zeros(),
    };
    (det, values, grad)
}

/// T = diag(1/a, 1/b, 1/c) J_0⁻¹ at natural coordinates (zero where J_0 is singular; such an
/// element is rejected by `BrickElement::new`).
fn parent_map(reference: &ElementCoordinates, size: [f64; 3], xi: [f64; 3]) -> Matrix3<f64> {
    let mut values = [0.0; SHAPE_FUNCTIONS];
    let mut grad_x = ShapeGradients::zeros();
    shape_functions(xi, size, &mut values, &mut grad_x);
    let j0: Matrix3<f64> = reference * grad_x;
    let inv = j0.try_inverse().unwrap_or_else(Matrix3::zeros);
    Matrix3::from_fn(|alpha, beta| inv[(alpha, beta)] / size[alpha])
}

impl BrickElement {
    /// Builds the quadrature data (n×n×n main rule, plus 2×2×2 points when `with_reduced`).
    /// Fails if det J_0 ≤ 0 at any quadrature point.
    pub fn new(
        nodes: [usize; NODES],
        size: [f64; 3],
        reference: &ElementCoordinates,
        quadrature: usize,
        with_reduced: bool,
    ) -> Result<Self, DegenerateElement> {
        let box_volume = size[0] * size[1] * size[2];
        let build = |n: usize| -> Result<Vec<QuadraturePoint>, DegenerateElement> {
            gauss_cube(n)
                .into_iter()
                .map(|(xi, w)| {
                    let (det, _, gradient) = reference_gradient(reference, size, xi);
                    if !(det > 0.0) {
                        return Err(DegenerateElement { natural_coordinates: xi, det_j0: det });
                    }
                    Ok(QuadraturePoint {
                        weight: w * det * box_volume,
                        gradient,
                        parent_map: parent_map(reference, size, xi),
                    })
                })
                .collect()
        };
        let points = build(quadrature)?;
        let reduced_points = if with_reduced { build(2)? } else { Vec::new() };
        // V0 with the force quadrature, so that J̄ = V/V0 is exactly 1 in the reference state
        let volume = points.iter().map(|p| p.weight).sum();
        let weights: Vec<f64> = points.iter().map(|p| p.weight).collect();
        // positions relative to the element's first node keep the Gram–Schmidt well scaled
        let origin = reference.column(0).into_owned();
        let positions: Vec<[f64; 3]> = gauss_cube(quadrature)
            .into_iter()
            .map(|(xi, _)| {
                let (_, values, _) = reference_gradient(reference, size, xi);
                let r =
                    reference * nalgebra::SVector::<f64, SHAPE_FUNCTIONS>::from(values) - origin;
                [r.x, r.y, r.z]
            })
            .collect();
        let pressure_basis = orthonormal_linear_basis(&weights, &positions);
        Ok(BrickElement { nodes, size, points, reduced_points, volume, pressure_basis })
    }
}

/// Scalar mass matrix M̄_ab = ∫ρ s_a s_b dV0 (32×32; M = M̄ ⊗ I3, paper eq. 1) and the vector
/// m_a = ∫ρ s_a dV0 (gravity is m ⊗ g, the centroid Σ m_a ē_a / m), with the 4×4×4 rule.
pub fn mass_integrals(
    reference: &ElementCoordinates,
    size: [f64; 3],
    density: f64,
) -> (SMatrix<f64, SHAPE_FUNCTIONS, SHAPE_FUNCTIONS>, [f64; SHAPE_FUNCTIONS]) {
    let box_volume = size[0] * size[1] * size[2];
    let mut mass = SMatrix::<f64, SHAPE_FUNCTIONS, SHAPE_FUNCTIONS>::zeros();
    let mut first = [0.0; SHAPE_FUNCTIONS];
    for (xi, w) in gauss_cube(4) {
        let (det, s, _) = reference_gradient(reference, size, xi);
        let dm = density * w * det.abs() * box_volume;
        for a in 0..SHAPE_FUNCTIONS {
            first[a] += dm * s[a];
            for b in 0..SHAPE_FUNCTIONS {
                mass[(a, b)] += dm * s[a] * s[b];
            }
        }
    }
    (mass, first)
}

/// Reference coordinates of a straight box with edge lengths `size` at the origin:
/// positions at the corners, gradients equal to the unit vectors.
pub fn straight_box(size: [f64; 3]) -> ElementCoordinates {
    let mut e = ElementCoordinates::zeros();
    for (k, corner) in super::NODE_CORNERS.iter().enumerate() {
        for i in 0..3 {
            e[(i, 4 * k)] = corner[i] as f64 * size[i];
            e[(i, 4 * k + 1 + i)] = 1.0;
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/method.md §2: exact entries for a unit cube of unit mass, and the 1 m steel cube.
    #[test]
    fn mass_matrix_of_unit_cube_has_exact_entries() {
        let e0 = straight_box([1.0, 1.0, 1.0]);
        let (m, first) = mass_integrals(&e0, [1.0, 1.0, 1.0], 7850.0);
        let rel = |x: f64, exact: f64| ((x - exact) / exact).abs();
        assert!(rel(m[(0, 0)], 394.784391534388) < 1e-9, "M(1,1) = {}", m[(0, 0)]);
        let unit = 1.0 / 7850.0;
        assert!(rel(m[(0, 0)] * unit, 1901.0 / 37800.0) < 1e-9);
        // same-node position–gradient: |241/37800| (sign depends on the gradient direction)
        assert!(rel(m[(0, 1)].abs() * unit, 241.0 / 37800.0) < 1e-9);
        assert!(rel(m[(1, 1)] * unit, 1.0 / 945.0) < 1e-9);
        // node 1 – node 2 positions, node 1 – node 7 positions
        assert!(rel(m[(0, 4)] * unit, 197.0 / 10800.0) < 1e-9);
        assert!(rel(m[(0, 24)] * unit, 131.0 / 75600.0) < 1e-9);
        let total: f64 = (0..8).map(|k| first[4 * k]).sum();
        assert!(rel(total, 7850.0) < 1e-12);
    }

    #[test]
    fn quadrature_weights_sum_to_volume() {
        let size = [2.0, 0.5, 1.5];
        let e = BrickElement::new([0; 8], size, &straight_box(size), 3, true).unwrap();
        let v: f64 = e.points.iter().map(|p| p.weight).sum();
        let vr: f64 = e.reduced_points.iter().map(|p| p.weight).sum();
        assert!(
            (v - 1.5).abs() < 1e-12 && (vr - 1.5).abs() < 1e-12 && (e.volume - 1.5).abs() < 1e-12
        );
    }

    #[test]
    fn inverted_reference_is_rejected() {
        let size = [1.0, 1.0, 1.0];
        let mut e0 = straight_box(size);
        for k in 0..8 {
            e0[(0, 4 * k)] *= -1.0;
            e0[(0, 4 * k + 1)] *= -1.0;
        }
        assert!(BrickElement::new([0; 8], size, &e0, 2, false).is_err());
    }
}
