//! The dense kernels of the factorization (and the equilibration's square roots) compiled
//! twice: for the baseline x86-64 (SSE2, two `f64` per instruction) and for AVX2 (four), the
//! AVX2 copy chosen at run time when the CPU has it. A binary built here then runs on any x86-64 machine, which `-C target-cpu=native`
//! would not promise (a cluster's login node and its compute nodes can differ).
//!
//! Both copies compute the same bits: the kernels are element-wise products and differences
//! whose order the compiler keeps (Rust never contracts `a - b * c` into a fused multiply-add
//! and never reassociates floating-point sums), so only the vector width differs. Enabling
//! AVX2 alone, not FMA, keeps it that way.

/// Defines `fn name(args) -> ret { body }` whose body runs compiled for AVX2 when the CPU
/// supports it (std caches the CPU check: one atomic load per call) and for the baseline
/// otherwise. The body sees the arguments by their names; the function may not be generic.
macro_rules! with_avx2 {
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block
    ) => {
        $(#[$attr])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            {
                // `unsafe fn`: a safe `#[target_feature]` function needs Rust 1.86, the
                // workspace promises 1.85.
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) $(-> $ret)? {
                    body($($arg),*)
                }
                if std::arch::is_x86_feature_detected!("avx2")
                    && !$crate::linear::vector_width::baseline_forced()
                {
                    // SAFETY: the CPU supports AVX2, checked just above.
                    return unsafe { avx2($($arg),*) };
                }
            }
            body($($arg),*)
        }
    };
}

pub(crate) use with_avx2;

/// Whether the baseline copies are forced on this thread (tests only: the AVX2 copies are
/// checked against them bit for bit in `multifrontal.rs`).
#[cfg(not(test))]
#[inline(always)]
pub(crate) fn baseline_forced() -> bool {
    false
}

#[cfg(test)]
thread_local! {
    static BASELINE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

#[cfg(test)]
pub(crate) fn baseline_forced() -> bool {
    BASELINE.with(|b| b.get())
}

/// Runs `f` with the baseline copies of the kernels on this thread.
#[cfg(test)]
pub(crate) fn with_baseline<R>(f: impl FnOnce() -> R) -> R {
    BASELINE.with(|b| b.set(true));
    let r = f();
    BASELINE.with(|b| b.set(false));
    r
}
