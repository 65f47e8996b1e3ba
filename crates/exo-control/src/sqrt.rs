//! The square root of the real-time core: correctly rounded (IEEE 754) on every build, so every
//! build gives the same bits.
//!
//! With the `hard-sqrt` feature on an Arm target with a double-precision FPU (a Cortex-M7 built
//! with `-C target-cpu=cortex-m7`), the FPU's `vsqrt.f64`; otherwise the `libm` crate's (SSE2's
//! `sqrtsd` on x86-64, a software routine on 32-bit Arm: ~200 instructions a call on the M7).
//! Both are correctly rounded in round-to-nearest (the FPU's mode at reset), so the feature
//! changes the instructions, not the numbers. The feature on an Arm target without the
//! double-precision FPU does not assemble.

/// sqrt(x), correctly rounded (module docs).
#[inline]
pub(crate) fn sqrt(x: f64) -> f64 {
    #[cfg(all(feature = "hard-sqrt", target_arch = "arm"))]
    {
        let r: f64;
        // SAFETY: `vsqrt.f64` reads one double register and writes one; no memory, no stack,
        // no flags (it may set FPSCR's cumulative exception bits, which nothing here reads).
        unsafe {
            core::arch::asm!(
                "vsqrt.f64 {r}, {x}",
                r = lateout(dreg_low16) r,
                x = in(dreg_low16) x,
                options(pure, nomem, nostack, preserves_flags)
            );
        }
        r
    }
    #[cfg(not(all(feature = "hard-sqrt", target_arch = "arm")))]
    {
        libm::sqrt(x)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn is_libms_square_root() {
        for x in [0.0, 1e-310, 0.5, 2.0, 3.0, 1e300, f64::MAX, 12345.678] {
            assert_eq!(super::sqrt(x).to_bits(), libm::sqrt(x).to_bits());
        }
    }
}
