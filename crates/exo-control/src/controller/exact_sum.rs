//! Dot products that skip known-zero terms and still give nalgebra's fixed-size products bit for
//! bit.
//!
//! nalgebra forms an entry of `A * B` as the sequential sum `a_0 b_0 + a_1 b_1 + ...` in k order
//! (its gemv: the first product, then each next one added). A term that is an exact zero (±0)
//! leaves a nonzero partial sum unchanged, and a zero partial sum plus a nonzero term is that
//! term, so the sum over the other terms alone, in the same order, is the same number whenever
//! it is nonzero. Only a zero sum's sign depends on the skipped terms: [`Terms::dot`] then says
//! so (`None`) and the caller sums in full ([`full_dot`]). Rust fuses no multiply-add, so the
//! products round as nalgebra's do.

use core::mem::MaybeUninit;

/// Up to `N` terms `(k, a_k)` of a sparse row, the zero ones left out, in k order.
#[derive(Clone, Copy)]
pub(crate) struct Terms<const N: usize> {
    k: [u8; N],
    /// The first `n` written; the rest never read (not cleared first: a tick makes ~60).
    a: [MaybeUninit<f64>; N],
    n: usize,
}

impl<const N: usize> Terms<N> {
    /// The nonzero entries of `row` (at most `N` entries read).
    #[inline]
    pub(crate) fn of(row: impl Iterator<Item = f64>) -> Self {
        let mut t = Terms { k: [0; N], a: [const { MaybeUninit::uninit() }; N], n: 0 };
        for (k, a) in row.take(N).enumerate() {
            if a != 0.0 {
                // k < N <= 255 for every caller (rows of at most 18 entries).
                (t.k[t.n], t.a[t.n]) = (k as u8, MaybeUninit::new(a));
                t.n += 1;
            }
        }
        t
    }

    /// The kept terms' values.
    #[inline]
    fn values(&self) -> &[f64] {
        let a = &self.a[..self.n];
        // SAFETY: `of` wrote the first `n` entries, and `MaybeUninit<f64>` has f64's layout.
        unsafe { core::slice::from_raw_parts(a.as_ptr().cast::<f64>(), a.len()) }
    }

    /// `sum_k a_k col[k]` over the kept terms in k order; `None` when it is zero (module docs).
    #[inline]
    pub(crate) fn dot(&self, col: &[f64]) -> Option<f64> {
        let mut terms = self.k[..self.n].iter().zip(self.values());
        let (&k, &a) = terms.next()?;
        let mut s = a * col[usize::from(k)];
        for (&k, &a) in terms {
            s += a * col[usize::from(k)];
        }
        (s != 0.0).then_some(s)
    }

    /// [`Terms::dot`] with two columns at once (sharing the loads of the terms).
    #[inline]
    pub(crate) fn dot2(&self, c0: &[f64], c1: &[f64]) -> (Option<f64>, Option<f64>) {
        let mut terms = self.k[..self.n].iter().zip(self.values());
        let Some((&k, &a)) = terms.next() else { return (None, None) };
        let k = usize::from(k);
        let (mut s0, mut s1) = (a * c0[k], a * c1[k]);
        for (&k, &a) in terms {
            let k = usize::from(k);
            s0 += a * c0[k];
            s1 += a * c1[k];
        }
        ((s0 != 0.0).then_some(s0), (s1 != 0.0).then_some(s1))
    }
}

/// `sum_k a_k b_k` in k order, summed as nalgebra's products sum (module docs); `a` and `b`
/// equally long, not empty.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut terms = a.iter().zip(b);
    let Some((x, y)) = terms.next() else { return 0.0 };
    let mut s = x * y;
    for (x, y) in terms {
        s += x * y;
    }
    s
}

/// `(dot(a0, b), dot(a1, b))`, sharing the loads of `b` (each sum's arithmetic as alone).
#[inline]
pub(crate) fn dot2(a0: &[f64], a1: &[f64], b: &[f64]) -> (f64, f64) {
    let mut terms = a0.iter().zip(a1).zip(b);
    let Some(((x0, x1), y)) = terms.next() else { return (0.0, 0.0) };
    let (mut s0, mut s1) = (x0 * y, x1 * y);
    for ((x0, x1), y) in terms {
        s0 += x0 * y;
        s1 += x1 * y;
    }
    (s0, s1)
}

/// `sum_k a(k) b(k)` for k in `0..len`, summed as nalgebra's products sum (module docs): for
/// strided operands.
#[inline]
pub(crate) fn full_dot(len: usize, a: impl Fn(usize) -> f64, b: impl Fn(usize) -> f64) -> f64 {
    let mut s = a(0) * b(0);
    for k in 1..len {
        s += a(k) * b(k);
    }
    s
}

/// The sum of the products `+0 * b_k` (k in order), as nalgebra's products sum them: each is a
/// zero of `b_k`'s sign, and a sum of zeros is -0 only when every one is.
#[inline]
pub(crate) fn zero_times(b: &[f64]) -> f64 {
    if b.iter().all(|v| v.is_sign_negative()) {
        -0.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::{dot, dot2, full_dot, zero_times, Terms};
    use nalgebra::{SMatrix, SVector};

    /// Entries with exact zeros of both signs, cancellations and ordinary values: every product
    /// bit for bit nalgebra's.
    #[test]
    fn sums_as_nalgebras_products_bit_for_bit() {
        let values = [0.0, -0.0, 1.5, -1.5, 3.0e-300, -2.25, 1e17, -1e17, 0.1, 7.0];
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            values[(seed >> 33) as usize % values.len()]
        };
        for _ in 0..2000 {
            let a = SMatrix::<f64, 1, 6>::from_fn(|_, _| next());
            let b = SVector::<f64, 6>::from_fn(|_, _| next());
            let expected = (a * b)[0];
            let t = Terms::<6>::of(a.iter().copied());
            let got = t.dot(b.as_slice()).unwrap_or_else(|| full_dot(6, |k| a[k], |k| b[k]));
            assert_eq!(got.to_bits(), expected.to_bits(), "{a} {b}");
            let b1 = SVector::<f64, 6>::from_fn(|_, _| next());
            let (d0, d1) = t.dot2(b.as_slice(), b1.as_slice());
            assert_eq!((d0, d1), (t.dot(b.as_slice()), t.dot(b1.as_slice())), "{a} {b} {b1}");
            assert_eq!(dot(a.as_slice(), b.as_slice()).to_bits(), expected.to_bits(), "{a} {b}");
            let (e0, e1) = dot2(a.as_slice(), b1.as_slice(), b.as_slice());
            assert_eq!((e0.to_bits(), e1.to_bits()), (expected.to_bits(), dot(b1.as_slice(), b.as_slice()).to_bits()));
            let zero = SMatrix::<f64, 1, 6>::zeros();
            assert_eq!(zero_times(b.as_slice()).to_bits(), (zero * b)[0].to_bits(), "{b}");
        }
    }
}
