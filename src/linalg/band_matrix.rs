//! Band storage for the Newton matrices of larger meshes, assembled directly (no dense
//! matrix in between), and the band LU that factorizes such a matrix when its symmetric part
//! is not positive definite.
//!
//! A [`BandLayout`] is a symmetric permutation P of the degrees of freedom under which every
//! nonzero a_ij of the matrices lies within the half-bandwidth b of the diagonal:
//! |P(i) − P(j)| ≤ b. For the structured mesh it orders the nodes with the axis of most nodes
//! slowest ([`BandLayout::for_grid`]), so that b is set by the two smaller node counts only.
//! A [`BandMatrix`] stores the 2b + 1 diagonals of P A Pᵀ column by column: n (2b + 1)
//! numbers instead of n².

use super::OutOfMemory;
use std::sync::Arc;

/// A permutation of the degrees of freedom and the half-bandwidth it gives (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct BandLayout {
    /// Order n of the matrices.
    pub order: usize,
    /// Half-bandwidth b: |P(i) − P(j)| ≤ b for every nonzero a_ij.
    pub bandwidth: usize,
    /// P: the band index of degree of freedom i is `position[i]`.
    pub position: Vec<usize>,
}

impl BandLayout {
    /// The layout of a structured grid of `counts` nodes (node (i, j, k) numbered
    /// k + c₂ (j + c₁ i), as `mesh` does), `per_node` degrees of freedom a node
    /// (consecutive), and cells that couple the 2×2×2 nodes of each grid box: the axis with
    /// the most nodes runs slowest, the one with the fewest fastest. A node then couples only
    /// to nodes within r = c_b c_c + c_c + 1 of its band position (c_b ≥ c_c the two smaller
    /// counts), so b = per_node (r + 1) − 1.
    pub fn for_grid(counts: [usize; 3], per_node: usize) -> Self {
        let mut axes = [0, 1, 2];
        // slowest first: most nodes; ties keep the mesh's own order
        axes.sort_by(|&a, &b| counts[b].cmp(&counts[a]));
        let nodes = counts[0] * counts[1] * counts[2];
        let order = per_node * nodes;
        let mut position = vec![0; order];
        let (ca, cb, cc) = (counts[axes[0]], counts[axes[1]], counts[axes[2]]);
        let mut index = [0usize; 3];
        let mut p = 0;
        for ia in 0..ca {
            for ib in 0..cb {
                for ic in 0..cc {
                    index[axes[0]] = ia;
                    index[axes[1]] = ib;
                    index[axes[2]] = ic;
                    let node = index[2] + counts[2] * (index[1] + counts[1] * index[0]);
                    for m in 0..per_node {
                        position[per_node * node + m] = per_node * p + m;
                    }
                    p += 1;
                }
            }
        }
        let reach = if nodes > 1 { cb * cc + cc + 1 } else { 0 };
        let reach = reach.min(nodes.saturating_sub(1));
        let bandwidth = (per_node * (reach + 1)).min(order).saturating_sub(1);
        BandLayout { order, bandwidth, position }
    }

    /// The bytes of one [`BandMatrix`] of this layout.
    pub fn matrix_bytes(&self) -> usize {
        self.order * (2 * self.bandwidth + 1) * std::mem::size_of::<f64>()
    }

    /// The inverse permutation: the degree of freedom at each band index.
    pub fn inverse(&self) -> Vec<usize> {
        let mut inv = vec![0; self.order];
        for (i, &p) in self.position.iter().enumerate() {
            inv[p] = i;
        }
        inv
    }
}

/// P A Pᵀ of a matrix A in a [`BandLayout`]: the diagonals −b..=b, column by column
/// (entry (r, c) of the permuted matrix at c (2b + 1) + b + r − c).
#[derive(Clone, Debug, PartialEq)]
pub struct BandMatrix {
    layout: Arc<BandLayout>,
    data: Vec<f64>,
}

impl BandMatrix {
    /// The zero matrix of a layout; an error if its memory cannot be had (the allocation is
    /// fallible: a mesh too large for the machine is an error, not an abort).
    pub fn zeros(layout: Arc<BandLayout>) -> Result<Self, OutOfMemory> {
        let bytes = layout.matrix_bytes();
        let len = bytes / std::mem::size_of::<f64>();
        let mut data = Vec::new();
        data.try_reserve_exact(len).map_err(|_| OutOfMemory { bytes: bytes as u64 })?;
        data.resize(len, 0.0);
        Ok(BandMatrix { layout, data })
    }

    /// The layout.
    pub fn layout(&self) -> &Arc<BandLayout> {
        &self.layout
    }

    /// Order n.
    pub fn order(&self) -> usize {
        self.layout.order
    }

    /// Half-bandwidth b.
    pub fn bandwidth(&self) -> usize {
        self.layout.bandwidth
    }

    /// Storage index of band entry (r, c) (band indices, |r − c| ≤ b).
    #[inline]
    fn slot(&self, r: usize, c: usize) -> usize {
        let b = self.layout.bandwidth;
        debug_assert!(r.abs_diff(c) <= b, "BandMatrix: ({r}, {c}) outside the band {b}");
        c * (2 * b + 1) + b + r - c
    }

    /// a_ij += v for degrees of freedom i, j (original numbering). Panics (debug) outside
    /// the band: the layout must hold every coupling.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = (self.layout.position[i], self.layout.position[j]);
        let s = self.slot(r, c);
        self.data[s] += v;
    }

    /// a_(i0+i, j0+j) += block(i, j), i, j < 3, for i0, j0 the first of three degrees of
    /// freedom that the layout keeps consecutive (the components of one coordinate vector):
    /// one position look-up per block.
    #[inline]
    pub fn add_block3(&mut self, i0: usize, j0: usize, block: impl Fn(usize, usize) -> f64) {
        let (r, c) = (self.layout.position[i0], self.layout.position[j0]);
        debug_assert!(
            (0..3)
                .all(|k| self.layout.position[i0 + k] == r + k
                    && self.layout.position[j0 + k] == c + k),
            "BandMatrix::add_block3: the block's degrees of freedom are not consecutive"
        );
        let base = self.slot(r, c);
        let step = 2 * self.layout.bandwidth;
        // (r + i, c + j) sits at base + j (2b + 1) + i − j = base + j · 2b + i
        for j in 0..3 {
            for i in 0..3 {
                self.data[base + j * step + i] += block(i, j);
            }
        }
    }

    /// a_ij (original numbering; 0 outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.band_entry(self.layout.position[i], self.layout.position[j])
    }

    /// Entry (r, c) of P A Pᵀ (band indices; 0 outside the band).
    #[inline]
    pub fn band_entry(&self, r: usize, c: usize) -> f64 {
        if r.abs_diff(c) > self.layout.bandwidth {
            0.0
        } else {
            self.data[self.slot(r, c)]
        }
    }

    /// self += α other (same layout).
    pub fn add_scaled(&mut self, alpha: f64, other: &BandMatrix) {
        assert_eq!(self.layout, other.layout, "BandMatrix::add_scaled: layouts differ");
        for (a, b) in self.data.iter_mut().zip(&other.data) {
            *a += alpha * b;
        }
    }

    /// The dense matrix A (original numbering), for tests and small checks.
    pub fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        let n = self.order();
        nalgebra::DMatrix::from_fn(n, n, |i, j| self.get(i, j))
    }
}

/// LU with partial pivoting of a band matrix (LAPACK's dgbtf2 scheme): P A Pᵀ = Π L U with
/// L unit lower of bandwidth b and U upper of bandwidth 2b (row interchanges widen it).
/// Work about 2 n b² multiply-adds, memory n (3b + 1). For the Newton matrices whose symmetric
/// part is not positive definite or that are not nearly symmetric (the band Cholesky takes
/// the others).
#[derive(Clone, Debug)]
pub struct BandLu {
    n: usize,
    b: usize,
    /// Column-major, 3b + 1 rows: entry (r, c) at c (3b + 1) + 2b + r − c.
    ab: Vec<f64>,
    pivots: Vec<usize>,
}

impl BandLu {
    /// Factorizes P A Pᵀ; None if it is singular (a zero pivot), not finite, or its memory
    /// cannot be had.
    pub fn new(a: &BandMatrix) -> Option<Self> {
        let n = a.order();
        let b = a.bandwidth();
        let ld = 3 * b + 1;
        let mut ab = Vec::new();
        ab.try_reserve_exact(n * ld).ok()?;
        ab.resize(n * ld, 0.0);
        let kv = 2 * b;
        for c in 0..n {
            for r in c.saturating_sub(b)..(c + b + 1).min(n) {
                ab[c * ld + kv + r - c] = a.band_entry(r, c);
            }
        }
        let idx = |r: usize, c: usize| c * ld + kv + r - c;
        let mut pivots = vec![0; n];
        let mut ju = 0;
        for j in 0..n {
            let km = b.min(n - 1 - j);
            let mut jp = 0;
            let mut best = ab[idx(j, j)].abs();
            for i in 1..=km {
                let v = ab[idx(j + i, j)].abs();
                if v > best {
                    best = v;
                    jp = i;
                }
            }
            pivots[j] = j + jp;
            // !(best > 0): a zero or NaN pivot
            if !(best > 0.0) || !best.is_finite() {
                return None;
            }
            ju = ju.max((j + b + jp).min(n - 1));
            if jp != 0 {
                for c in j..=ju {
                    ab.swap(idx(j, c), idx(j + jp, c));
                }
            }
            let inv = 1.0 / ab[idx(j, j)];
            for i in 1..=km {
                ab[idx(j + i, j)] *= inv;
            }
            for c in j + 1..=ju {
                let x = ab[idx(j, c)];
                if x != 0.0 {
                    for i in 1..=km {
                        let l = ab[idx(j + i, j)];
                        ab[idx(j + i, c)] -= l * x;
                    }
                }
            }
        }
        Some(BandLu { n, b, ab, pivots })
    }

    /// Solves P A Pᵀ x = y in place (band indices).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (n, b) = (self.n, self.b);
        let ld = 3 * b + 1;
        let kv = 2 * b;
        let idx = |r: usize, c: usize| c * ld + kv + r - c;
        for j in 0..n {
            let p = self.pivots[j];
            if p != j {
                x.swap(j, p);
            }
            let y = x[j];
            for i in 1..=b.min(n - 1 - j) {
                x[j + i] -= self.ab[idx(j + i, j)] * y;
            }
        }
        for j in (0..n).rev() {
            let y = x[j] / self.ab[idx(j, j)];
            x[j] = y;
            let first = j.saturating_sub(2 * b);
            for (i, xi) in x[first..j].iter_mut().enumerate() {
                *xi -= self.ab[idx(first + i, j)] * y;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A matrix coupling the nodes of each box of a grid (4 unknowns a node), in a layout.
    fn grid_matrix(counts: [usize; 3], symmetric: bool) -> (BandMatrix, DMatrix<f64>) {
        let layout = Arc::new(BandLayout::for_grid(counts, 4));
        let n = layout.order;
        let mut band = BandMatrix::zeros(layout).expect("memory");
        let mut dense = DMatrix::zeros(n, n);
        let node = |i: usize, j: usize, k: usize| k + counts[2] * (j + counts[1] * i);
        let mut seed = 0.3f64;
        for i in 0..counts[0] - 1 {
            for j in 0..counts[1] - 1 {
                for k in 0..counts[2] - 1 {
                    let nodes: Vec<usize> = (0..8)
                        .map(|c| node(i + ((c >> 2) & 1), j + ((c >> 1) & 1), k + (c & 1)))
                        .collect();
                    for &p in &nodes {
                        for &q in &nodes {
                            for (m, mm) in (0..4).flat_map(|m| (0..4).map(move |mm| (m, mm))) {
                                let (r, c) = (4 * p + m, 4 * q + mm);
                                seed = (seed * 7.3 + 0.11).fract();
                                let v = if symmetric && r > c { 0.0 } else { seed - 0.5 };
                                band.add(r, c, v);
                                dense[(r, c)] += v;
                                if symmetric && r < c {
                                    band.add(c, r, v);
                                    dense[(c, r)] += v;
                                }
                            }
                        }
                    }
                }
            }
        }
        for r in 0..n {
            band.add(r, r, 40.0);
            dense[(r, r)] += 40.0;
        }
        (band, dense)
    }

    #[test]
    fn the_grid_layout_holds_every_coupling_in_its_band() {
        for counts in [[2, 4, 3], [3, 7, 5], [5, 5, 5], [2, 2, 2], [6, 2, 3]] {
            let (band, dense) = grid_matrix(counts, false);
            assert_eq!(band.to_dense(), dense, "{counts:?}");
            let mut sorted = counts;
            sorted.sort();
            let expected = 4 * (sorted[1] * sorted[0] + sorted[0] + 2) - 1;
            assert_eq!(band.bandwidth(), expected, "{counts:?}");
            // the band is tight: some entry lies on its edge
            let b = band.bandwidth();
            let edge = (0..band.order() - b).any(|c| band.band_entry(c + b, c) != 0.0);
            assert!(edge, "{counts:?}");
        }
    }

    #[test]
    fn band_lu_solves_like_the_dense_lu() {
        for counts in [[2, 4, 3], [4, 3, 3], [2, 2, 2]] {
            let (band, dense) = grid_matrix(counts, false);
            // an indefinite diagonal and a weak pivot: the row interchanges matter
            let mut band = band;
            let mut dense = dense;
            band.add(5, 5, -80.0);
            dense[(5, 5)] -= 80.0;
            band.add(0, 0, -40.0);
            dense[(0, 0)] -= 40.0;
            let n = dense.nrows();
            let x: DVector<f64> = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
            let y = &dense * &x;
            let lu = BandLu::new(&band).expect("regular");
            let mut z = vec![0.0; n];
            for (i, &p) in band.layout().position.iter().enumerate() {
                z[p] = y[i];
            }
            lu.solve_in_place(&mut z);
            let err =
                (0..n).map(|i| (z[band.layout().position[i]] - x[i]).abs()).fold(0.0, f64::max);
            assert!(err < 1e-10, "{counts:?}: {err:e}");
        }
        let layout = Arc::new(BandLayout::for_grid([2, 2, 2], 4));
        assert!(BandLu::new(&BandMatrix::zeros(layout).unwrap()).is_none(), "singular");
    }

    /// A symmetric band matrix that is not definite gets the band LU only when it is allowed
    /// (the implicit integrator's shortest step); a definite one its Cholesky factor either way.
    #[test]
    fn an_indefinite_band_matrix_gets_its_lu_only_where_allowed() {
        use crate::linalg::{Factorization, NewtonMatrix};
        let (definite, _) = grid_matrix([2, 3, 2], true);
        for single in [true, false] {
            for allowed in [true, false] {
                let f = Factorization::with_band_lu(
                    NewtonMatrix::Band(definite.clone()),
                    single,
                    allowed,
                );
                assert!(matches!(f, Some(Factorization::LayoutCholesky(..))), "{single} {allowed}");
            }
        }
        let mut indefinite = definite;
        indefinite.add(7, 7, -200.0);
        for single in [true, false] {
            let band = || NewtonMatrix::Band(indefinite.clone());
            assert!(Factorization::with_band_lu(band(), single, false).is_none());
            let f = Factorization::with_band_lu(band(), single, true);
            assert!(matches!(f, Some(Factorization::LayoutLu(..))), "{single}");
        }
    }
}
