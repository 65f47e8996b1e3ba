//! [`LowerFactor`]: the Cholesky factor L (A = L L^T) of a fixed-size SPD matrix and its
//! triangular solves over many right-hand sides at once, in place and allocation-free.
//!
//! Column-major throughout, and L^T kept beside L, so that both solves are column sweeps
//! (x -= column * x_k) down contiguous memory: no dot product's chain of dependent additions.
//! The forward solve skips a right-hand side's leading zeros (the selection columns of B, the
//! padded rows of J), which nalgebra's generic `Cholesky::solve` cannot know about.

use nalgebra::SMatrix;

/// The lower Cholesky factor of an N x N SPD matrix (module docs).
#[derive(Debug, Clone)]
pub(crate) struct LowerFactor<const N: usize> {
    l: SMatrix<f64, N, N>,
    /// L^T.
    lt: SMatrix<f64, N, N>,
}

impl<const N: usize> LowerFactor<N> {
    /// A factor of the identity (until [`LowerFactor::factor`]).
    pub fn new() -> Self {
        LowerFactor { l: SMatrix::identity(), lt: SMatrix::identity() }
    }

    /// Factors `a` (its lower triangle is read; right-looking, column by column). False, and the
    /// factor unusable, when a pivot is not positive (not positive definite, or not finite).
    /// Only the lower triangles of L and (as L^T) of `lt`'s upper one are written: nothing reads
    /// the others. The first step reads `a` in place (no copy of it first), and each column of L
    /// goes into L^T once final.
    pub fn factor(&mut self, a: &SMatrix<f64, N, N>) -> bool {
        let a = a.as_slice();
        let (l, lt) = (self.l.as_mut_slice(), self.lt.as_mut_slice());
        l[..N].copy_from_slice(&a[..N]);
        for k in 0..N {
            let pivot = l[k * N + k];
            if !(pivot > 0.0 && pivot.is_finite()) {
                return false;
            }
            let d = crate::sqrt::sqrt(pivot);
            l[k * N + k] = d;
            for v in &mut l[k * N + k + 1..(k + 1) * N] {
                *v /= d;
            }
            for i in k..N {
                lt[i * N + k] = l[k * N + i];
            }
            for j in k + 1..N {
                let ljk = l[k * N + j];
                let (head, tail) = l.split_at_mut(j * N);
                let col_k = &head[k * N + j..(k + 1) * N];
                let col_j = &mut tail[j..N];
                if k == 0 {
                    // Column j's first update reads `a` (the same arithmetic as on a copy).
                    let a_j = &a[j * N + j..(j + 1) * N];
                    if ljk == 0.0 {
                        col_j.copy_from_slice(a_j);
                    } else {
                        for ((x, &aij), &lik) in col_j.iter_mut().zip(a_j).zip(col_k) {
                            *x = aij - lik * ljk;
                        }
                    }
                    continue;
                }
                if ljk == 0.0 {
                    continue;
                }
                for (x, &lik) in col_j.iter_mut().zip(col_k) {
                    *x -= lik * ljk;
                }
            }
        }
        true
    }

    /// b <- L^-1 b, each of the C columns of `b`, two columns at a time (each column's
    /// arithmetic as alone: the pair shares only the loads of L).
    pub fn forward<const C: usize>(&self, b: &mut SMatrix<f64, N, C>) {
        let l = self.l.as_slice();
        let mut pairs = b.as_mut_slice().chunks_exact_mut(2 * N);
        for pair in pairs.by_ref() {
            let (x, y) = pair.split_at_mut(N);
            for k in 0..N {
                let col = &l[k * N + k + 1..(k + 1) * N];
                let d = l[k * N + k];
                match (x[k] == 0.0, y[k] == 0.0) {
                    (true, true) => {}
                    (false, true) => forward_step(x, k, d, col),
                    (true, false) => forward_step(y, k, d, col),
                    (false, false) => {
                        let (xk, yk) = (x[k] / d, y[k] / d);
                        (x[k], y[k]) = (xk, yk);
                        for ((xi, yi), &lik) in x[k + 1..].iter_mut().zip(&mut y[k + 1..]).zip(col) {
                            *xi -= lik * xk;
                            *yi -= lik * yk;
                        }
                    }
                }
            }
        }
        for x in pairs.into_remainder().chunks_exact_mut(N) {
            for k in 0..N {
                if x[k] != 0.0 {
                    forward_step(x, k, l[k * N + k], &l[k * N + k + 1..(k + 1) * N]);
                }
            }
        }
    }

    /// b <- L^-T b, each of the C columns of `b`, two columns at a time (as [`LowerFactor::forward`]).
    pub fn backward<const C: usize>(&self, b: &mut SMatrix<f64, N, C>) {
        let lt = self.lt.as_slice();
        let mut pairs = b.as_mut_slice().chunks_exact_mut(2 * N);
        for pair in pairs.by_ref() {
            let (x, y) = pair.split_at_mut(N);
            for k in (0..N).rev() {
                let d = lt[k * N + k];
                let (xk, yk) = (x[k] / d, y[k] / d);
                (x[k], y[k]) = (xk, yk);
                for ((xj, yj), &ljk) in x[..k].iter_mut().zip(&mut y[..k]).zip(&lt[k * N..k * N + k]) {
                    *xj -= ljk * xk;
                    *yj -= ljk * yk;
                }
            }
        }
        for x in pairs.into_remainder().chunks_exact_mut(N) {
            for k in (0..N).rev() {
                let xk = x[k] / lt[k * N + k];
                x[k] = xk;
                for (xj, &ljk) in x[..k].iter_mut().zip(&lt[k * N..k * N + k]) {
                    *xj -= ljk * xk;
                }
            }
        }
    }

    /// b <- A^-1 b = L^-T L^-1 b.
    pub fn solve<const C: usize>(&self, b: &mut SMatrix<f64, N, C>) {
        self.forward(b);
        self.backward(b);
    }
}

/// One column's step k of the forward solve: x_k /= L_kk, then x_i -= L_ik x_k below it
/// (`col`: L's column k below the diagonal, `d`: L_kk).
#[inline]
fn forward_step(x: &mut [f64], k: usize, d: f64, col: &[f64]) {
    let xk = x[k] / d;
    x[k] = xk;
    for (xi, &lik) in x[k + 1..].iter_mut().zip(col) {
        *xi -= lik * xk;
    }
}

#[cfg(test)]
mod tests {
    use super::LowerFactor;
    use nalgebra::{Cholesky, SMatrix};

    #[test]
    fn solves_as_nalgebras_cholesky_and_refuses_an_indefinite_matrix() {
        // A fixed SPD matrix from a deterministic non-symmetric one: A = G G^T + I.
        let g = SMatrix::<f64, 6, 6>::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 - 1.5 + 0.1 * j as f64);
        let a = g * g.transpose() + SMatrix::<f64, 6, 6>::identity();
        let mut b = SMatrix::<f64, 6, 3>::from_fn(|i, j| if i < j { 0.0 } else { (i + 2 * j) as f64 - 2.0 });
        let expected = Cholesky::new(a).expect("SPD").solve(&b);
        let mut f = LowerFactor::<6>::new();
        assert!(f.factor(&a));
        f.solve(&mut b);
        assert!((b - expected).abs().max() <= 1e-12 * expected.abs().max());
        let mut indefinite = a;
        indefinite[(3, 3)] = -1.0;
        assert!(!f.factor(&indefinite));
        indefinite[(3, 3)] = f64::NAN;
        assert!(!f.factor(&indefinite));
    }

    #[test]
    fn solves_columns_in_pairs_bit_for_bit_as_one_at_a_time() {
        let g = SMatrix::<f64, 6, 6>::from_fn(|i, j| ((i * 5 + j * 3) % 7) as f64 - 2.5 + 0.3 * i as f64);
        let a = g * g.transpose() + SMatrix::<f64, 6, 6>::identity();
        let mut f = LowerFactor::<6>::new();
        assert!(f.factor(&a));
        // Leading zeros in some columns only, so a pair mixes skipped and computed steps.
        let b = SMatrix::<f64, 6, 5>::from_fn(|i, j| if i < j % 3 { 0.0 } else { (i * 3 + j) as f64 * 0.7 - 4.1 });
        let (mut pairs, mut back) = (b, b);
        f.forward(&mut pairs);
        f.backward(&mut back);
        for j in 0..5 {
            let (mut one, mut one_back) = (b.fixed_columns::<1>(j).into_owned(), b.fixed_columns::<1>(j).into_owned());
            f.forward(&mut one);
            f.backward(&mut one_back);
            for i in 0..6 {
                assert_eq!(pairs[(i, j)].to_bits(), one[i].to_bits(), "forward ({i}, {j})");
                assert_eq!(back[(i, j)].to_bits(), one_back[i].to_bits(), "backward ({i}, {j})");
            }
        }
    }
}
