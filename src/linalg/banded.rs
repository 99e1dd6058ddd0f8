//! Linear algebra the solver needs beyond nalgebra: a banded Cholesky factorization of the
//! symmetric positive definite scalar mass matrix M̄ (factorized once; every step solves
//! with 3 right-hand sides, one per component, since M = M̄ ⊗ I3).
//!
//! The mesh numbers nodes so that M̄ has a bandwidth of about 4 (ny+1)(nz+1) + 4; the band
//! factorization costs n b² and each solve 4 n b instead of n³/3 and 2n².

use nalgebra::DMatrix;

/// L Lᵀ of a symmetric positive definite band matrix.
#[derive(Clone, Debug)]
pub struct SymmetricBandedCholesky {
    n: usize,
    bandwidth: usize,
    /// The matrix's lower band, row-major: a[i (b+1) + (j − i + b)] for i − b ≤ j ≤ i.
    matrix: Vec<f64>,
    /// The factor's lower band, same layout.
    factor: Vec<f64>,
    /// The matrix's nonzero entries row by row (both triangles, compressed rows): row i holds
    /// `values[row_start[i]..row_start[i + 1]]` in the columns `columns[..]` of the same
    /// range. Inside the band most entries are zero (nodes that share no element), so the
    /// products skip them without branches.
    row_start: Vec<usize>,
    columns: Vec<usize>,
    values: Vec<f64>,
    /// The same nonzeros in 4×4 blocks (a node's four scalar DOFs couple with all four of
    /// every node it shares an element with), block row by block row: block row I holds the
    /// blocks `block_values[block_start[I]..block_start[I + 1]]` (row-major, zeros included) in
    /// the block columns `block_columns[..]`. Empty unless n is a multiple of 4.
    block_start: Vec<usize>,
    block_columns: Vec<usize>,
    block_values: Vec<[f64; BLOCK * BLOCK]>,
}

/// Rows and columns per block of the blocked product.
const BLOCK: usize = 4;

impl SymmetricBandedCholesky {
    /// Assembles (summing duplicates) from (row, column, value) entries of the full symmetric
    /// matrix and factorizes; None if not positive definite.
    pub fn from_entries(n: usize, entries: &[(usize, usize, f64)]) -> Option<Self> {
        let bandwidth = entries.iter().map(|(i, j, _)| i.abs_diff(*j)).max().unwrap_or(0);
        let w = bandwidth + 1;
        let mut matrix = vec![0.0; n * w];
        for &(i, j, v) in entries {
            if j <= i {
                matrix[i * w + (j + bandwidth - i)] += v;
            }
        }
        let (mut row_start, mut columns, mut values) = (vec![0], Vec::new(), Vec::new());
        for i in 0..n {
            for j in i.saturating_sub(bandwidth)..(i + bandwidth + 1).min(n) {
                let (r, c) = if j <= i { (i, j) } else { (j, i) };
                let v = matrix[r * w + (c + bandwidth - r)];
                if v != 0.0 {
                    columns.push(j);
                    values.push(v);
                }
            }
            row_start.push(columns.len());
        }
        let (mut block_start, mut block_columns, mut block_values) =
            (Vec::new(), Vec::new(), Vec::new());
        if n.is_multiple_of(BLOCK) {
            block_start.push(0);
            for bi in 0..n / BLOCK {
                let mut blocks: Vec<(usize, [f64; BLOCK * BLOCK])> = Vec::new();
                for r in 0..BLOCK {
                    let i = BLOCK * bi + r;
                    for k in row_start[i]..row_start[i + 1] {
                        let bj = columns[k] / BLOCK;
                        let slot = match blocks.iter().position(|(c, _)| *c == bj) {
                            Some(slot) => slot,
                            None => {
                                blocks.push((bj, [0.0; BLOCK * BLOCK]));
                                blocks.len() - 1
                            }
                        };
                        blocks[slot].1[BLOCK * r + columns[k] % BLOCK] = values[k];
                    }
                }
                blocks.sort_by_key(|(c, _)| *c);
                for (c, v) in blocks {
                    block_columns.push(c);
                    block_values.push(v);
                }
                block_start.push(block_columns.len());
            }
        }
        let mut chol = SymmetricBandedCholesky {
            n,
            bandwidth,
            factor: matrix.clone(),
            matrix,
            row_start,
            columns,
            values,
            block_start,
            block_columns,
            block_values,
        };
        chol.factorize().then_some(chol)
    }

    /// Bandwidth b.
    pub fn bandwidth(&self) -> usize {
        self.bandwidth
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        i * (self.bandwidth + 1) + (j + self.bandwidth - i)
    }

    fn factorize(&mut self) -> bool {
        let b = self.bandwidth;
        for i in 0..self.n {
            let lo = i.saturating_sub(b);
            for j in lo..=i {
                let mut sum = self.factor[self.idx(i, j)];
                let kmin = lo.max(j.saturating_sub(b));
                for k in kmin..j {
                    sum -= self.factor[self.idx(i, k)] * self.factor[self.idx(j, k)];
                }
                if i == j {
                    if !(sum > 0.0) {
                        return false;
                    }
                    let id = self.idx(i, i);
                    self.factor[id] = sum.sqrt();
                } else {
                    let id = self.idx(i, j);
                    self.factor[id] = sum / self.factor[self.idx(j, j)];
                }
            }
        }
        true
    }

    /// Solves A X = B in place for an n×k matrix B.
    pub fn solve_in_place(&self, rhs: &mut DMatrix<f64>) {
        let b = self.bandwidth;
        for c in 0..rhs.ncols() {
            let mut col = rhs.column_mut(c);
            for i in 0..self.n {
                let mut s = col[i];
                for k in i.saturating_sub(b)..i {
                    s -= self.factor[self.idx(i, k)] * col[k];
                }
                col[i] = s / self.factor[self.idx(i, i)];
            }
            for i in (0..self.n).rev() {
                let mut s = col[i];
                for k in (i + 1)..(i + b + 1).min(self.n) {
                    s -= self.factor[self.idx(k, i)] * col[k];
                }
                col[i] = s / self.factor[self.idx(i, i)];
            }
        }
    }

    /// X Aᵀ (= (A Xᵀ)ᵀ, A symmetric) for a 3×n matrix X whose columns are the 3 components of
    /// one DOF: the mass times the state in the solver's layout, without transposing it. By
    /// 4×4 blocks when n allows (one column index per 16 entries, the 4 columns of X a block
    /// needs contiguous), else row by row over the nonzero entries
    /// ([`Self::multiply_components_by_rows`], the reference). Both add each row's terms in the
    /// same order (increasing column), so they give the same numbers.
    pub fn multiply_components(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        if self.block_start.is_empty() {
            return self.multiply_components_by_rows(x);
        }
        assert_eq!(x.ncols(), self.n, "multiply_components: X must be 3×n");
        assert_eq!(x.nrows(), 3, "multiply_components: X must be 3×n");
        const W: usize = 3 * BLOCK;
        let xs = x.as_slice();
        let mut out = vec![0.0; 3 * self.n];
        for (bi, o) in out.chunks_exact_mut(W).enumerate() {
            let mut acc = [[0.0; 3]; BLOCK];
            for k in self.block_start[bi]..self.block_start[bi + 1] {
                let xb: &[f64; W] =
                    xs[W * self.block_columns[k]..][..W].try_into().expect("a block of X");
                let v = &self.block_values[k];
                for (r, acc_r) in acc.iter_mut().enumerate() {
                    for c in 0..BLOCK {
                        let w = v[BLOCK * r + c];
                        acc_r[0] += w * xb[3 * c];
                        acc_r[1] += w * xb[3 * c + 1];
                        acc_r[2] += w * xb[3 * c + 2];
                    }
                }
            }
            for (r, acc_r) in acc.iter().enumerate() {
                o[3 * r..3 * r + 3].copy_from_slice(acc_r);
            }
        }
        DMatrix::from_vec(3, self.n, out)
    }

    /// [`Self::multiply_components`] row by row over the nonzero entries only (a gather of
    /// contiguous 3-vectors).
    pub fn multiply_components_by_rows(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        assert_eq!(x.ncols(), self.n, "multiply_components: X must be 3×n");
        assert_eq!(x.nrows(), 3, "multiply_components: X must be 3×n");
        let xs = x.as_slice();
        let mut out = vec![0.0; 3 * self.n];
        for (i, o) in out.chunks_exact_mut(3).enumerate() {
            let range = self.row_start[i]..self.row_start[i + 1];
            let mut s = [0.0; 3];
            for (&j, &a) in self.columns[range.clone()].iter().zip(&self.values[range]) {
                let xj = &xs[3 * j..3 * j + 3];
                s[0] += a * xj[0];
                s[1] += a * xj[1];
                s[2] += a * xj[2];
            }
            o.copy_from_slice(&s);
        }
        DMatrix::from_vec(3, self.n, out)
    }

    /// The nonzero entries (i, j, value), both triangles, row by row.
    pub fn nonzeros(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..self.n).flat_map(move |i| {
            let range = self.row_start[i]..self.row_start[i + 1];
            self.columns[range.clone()]
                .iter()
                .zip(&self.values[range])
                .map(move |(&j, &v)| (i, j, v))
        })
    }

    /// The matrix entry (i, j).
    pub fn entry(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if j <= i { (i, j) } else { (j, i) };
        if i - j > self.bandwidth {
            0.0
        } else {
            self.matrix[self.idx(i, j)]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocked_product_gives_the_numbers_of_the_row_product() {
        // a node-structured pattern like the mass matrix's (4 DOFs a node, nodes coupled in
        // groups) with exact zeros inside some blocks; n = 42 has no block layout
        for n in [40, 42, 96] {
            let mut entries = Vec::new();
            for i in 0..n {
                entries.push((i, i, 5.0 + i as f64 * 0.01));
                for j in 0..i {
                    let (ni, nj) = (i / 4, j / 4);
                    if ni - nj <= 2 && (i + j) % 5 != 0 {
                        let v =
                            0.2 / (1 + i - j) as f64 * if (i * j) % 3 == 0 { -1.0 } else { 1.0 };
                        entries.push((i, j, v));
                        entries.push((j, i, v));
                    }
                }
            }
            let m = SymmetricBandedCholesky::from_entries(n, &entries).expect("positive definite");
            assert_eq!(m.block_start.is_empty(), n % 4 != 0);
            let x = DMatrix::from_fn(3, n, |c, a| ((3 * a + c) as f64 * 0.37).sin() * 1e3);
            let (blocked, rows) = (m.multiply_components(&x), m.multiply_components_by_rows(&x));
            assert_eq!(blocked, rows, "n {n}");
            let mut dense = DMatrix::zeros(n, n);
            for &(i, j, v) in &entries {
                dense[(i, j)] += v;
            }
            let expected = &x * &dense;
            assert!((&rows - &expected).norm() <= 1e-13 * expected.norm(), "n {n}");
        }
    }

    #[test]
    fn multiply_components_is_the_transposed_product() {
        let n = 40;
        let mut entries = Vec::new();
        for i in 0..n {
            entries.push((i, i, 4.0 + i as f64 * 0.01));
            for d in 1..6usize {
                if i >= d {
                    let v = 0.3 / d as f64 + 0.001 * i as f64;
                    entries.push((i, i - d, v));
                    entries.push((i - d, i, v));
                }
            }
        }
        let m = SymmetricBandedCholesky::from_entries(n, &entries).expect("positive definite");
        let x = DMatrix::from_fn(3, n, |c, a| ((3 * a + c) as f64 * 0.37).sin());
        let mut dense = DMatrix::zeros(n, n);
        for &(i, j, v) in &entries {
            dense[(i, j)] += v;
        }
        let expected = &x * &dense;
        let got = m.multiply_components(&x);
        assert!((got - &expected).norm() <= 1e-14 * expected.norm());
        let mut from_nonzeros = DMatrix::zeros(n, n);
        for (i, j, v) in m.nonzeros() {
            from_nonzeros[(i, j)] += v;
        }
        assert_eq!(from_nonzeros, dense);
    }

    #[test]
    fn banded_cholesky_solves_and_multiplies() {
        let n = 12;
        let mut entries = Vec::new();
        for i in 0..n {
            entries.push((i, i, 4.0 + i as f64));
            for d in 1..=3 {
                if i + d < n {
                    let v = 0.3 / d as f64;
                    entries.push((i, i + d, v));
                    entries.push((i + d, i, v));
                }
            }
        }
        let chol = SymmetricBandedCholesky::from_entries(n, &entries).unwrap();
        assert_eq!(chol.bandwidth(), 3);
        let x = DMatrix::from_fn(n, 3, |i, j| (i as f64 * 0.7 - j as f64).sin());
        let ax = chol.multiply_components(&x.transpose()).transpose();
        let mut dense = DMatrix::zeros(n, n);
        for &(i, j, v) in &entries {
            dense[(i, j)] += v;
        }
        assert!((&dense * &x - &ax).norm() < 1e-12);
        let mut y = ax.clone();
        chol.solve_in_place(&mut y);
        assert!((y - x).norm() < 1e-12);
    }
}
