//! Dot-product kernels of descriptor matching, one per instruction set, all computing every dot
//! product in the same order so that their results are the same bits:
//!
//! ```text
//!   lane l (0..8) accumulates a[k]·b[k] for k ≡ l (mod 8), k < ⌊n/8⌋·8, in increasing k
//!   dot = ((l0 + l4) + (l1 + l5)) + ((l2 + l6) + (l3 + l7)) + Σ tail (k ≥ ⌊n/8⌋·8, in order)
//! ```
//!
//! AVX holds the eight lanes in one register, SSE2 in two, the portable kernel in an array; none
//! fuses the multiply and the add. The hot loops are written once, generic over [`DotKernel`],
//! and entered through [`with_best_kernel`], which picks AVX where the CPU has it (checked at
//! run time) and compiles the loop for it.

/// A way of computing dot products.
pub trait DotKernel: Copy {
    /// a·b.
    fn dot(self, a: &[f32], b: &[f32]) -> f32;
    /// q·t₀, q·t₁, q·t₂, q·t₃ (the query is read once for four rows).
    fn dot_1x4(self, q: &[f32], t: [&[f32]; 4]) -> [f32; 4];
}

/// Plain Rust on eight-lane arrays (the kernel off x86-64; the reference in tests).
#[derive(Debug, Clone, Copy)]
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
pub struct Portable;

#[inline(always)]
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
fn reduce(l: [f32; 8]) -> f32 {
    ((l[0] + l[4]) + (l[1] + l[5])) + ((l[2] + l[6]) + (l[3] + l[7]))
}

#[inline(always)]
fn tail(a: &[f32], b: &[f32], from: usize) -> f32 {
    let mut s = 0.0f32;
    for (x, y) in a[from..].iter().zip(&b[from..]) {
        s += x * y;
    }
    s
}

impl DotKernel for Portable {
    #[inline(always)]
    fn dot(self, a: &[f32], b: &[f32]) -> f32 {
        assert_eq!(a.len(), b.len());
        let n = a.len() / 8 * 8;
        let mut lanes = [0.0f32; 8];
        for (x, y) in a[..n].chunks_exact(8).zip(b[..n].chunks_exact(8)) {
            for l in 0..8 {
                lanes[l] += x[l] * y[l];
            }
        }
        reduce(lanes) + tail(a, b, n)
    }

    #[inline(always)]
    fn dot_1x4(self, q: &[f32], t: [&[f32]; 4]) -> [f32; 4] {
        t.map(|row| self.dot(q, row))
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx, Sse2};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    use super::{DotKernel, tail};

    /// Two 128-bit registers per eight lanes (every x86-64 CPU has SSE2).
    #[derive(Debug, Clone, Copy)]
    pub struct Sse2;

    /// One 256-bit register per eight lanes; only constructed where the CPU has AVX.
    #[derive(Debug, Clone, Copy)]
    pub struct Avx(());

    impl Avx {
        /// The kernel, where the CPU has AVX.
        pub fn detect() -> Option<Self> {
            std::arch::is_x86_feature_detected!("avx").then_some(Avx(()))
        }
    }

    /// ((l0 + l4) + (l1 + l5)) + ((l2 + l6) + (l3 + l7)) of lanes lo = l0..l3, hi = l4..l7.
    #[inline(always)]
    fn reduce_halves(lo: __m128, hi: __m128) -> f32 {
        let mut v = [0.0f32; 4];
        // SAFETY: SSE2 is part of x86-64; `v` holds four floats.
        unsafe { _mm_storeu_ps(v.as_mut_ptr(), _mm_add_ps(lo, hi)) };
        (v[0] + v[1]) + (v[2] + v[3])
    }

    impl DotKernel for Sse2 {
        #[inline(always)]
        fn dot(self, a: &[f32], b: &[f32]) -> f32 {
            assert_eq!(a.len(), b.len());
            let n = a.len() / 8 * 8;
            // SAFETY: SSE2 is part of x86-64; every load reads 4 floats at k or k + 4 < n.
            unsafe {
                let (mut lo, mut hi) = (_mm_setzero_ps(), _mm_setzero_ps());
                let (pa, pb) = (a.as_ptr(), b.as_ptr());
                let mut k = 0;
                while k < n {
                    lo = _mm_add_ps(
                        lo,
                        _mm_mul_ps(_mm_loadu_ps(pa.add(k)), _mm_loadu_ps(pb.add(k))),
                    );
                    hi = _mm_add_ps(
                        hi,
                        _mm_mul_ps(_mm_loadu_ps(pa.add(k + 4)), _mm_loadu_ps(pb.add(k + 4))),
                    );
                    k += 8;
                }
                reduce_halves(lo, hi) + tail(a, b, n)
            }
        }

        #[inline(always)]
        fn dot_1x4(self, q: &[f32], t: [&[f32]; 4]) -> [f32; 4] {
            for row in &t {
                assert_eq!(row.len(), q.len());
            }
            let n = q.len() / 8 * 8;
            // SAFETY: as in `dot`, for the query and each of the four rows of its length.
            unsafe {
                let mut lo = [_mm_setzero_ps(); 4];
                let mut hi = [_mm_setzero_ps(); 4];
                let pq = q.as_ptr();
                let pt = t.map(|r| r.as_ptr());
                let mut k = 0;
                while k < n {
                    let (ql, qh) = (_mm_loadu_ps(pq.add(k)), _mm_loadu_ps(pq.add(k + 4)));
                    for r in 0..4 {
                        lo[r] = _mm_add_ps(lo[r], _mm_mul_ps(ql, _mm_loadu_ps(pt[r].add(k))));
                        hi[r] = _mm_add_ps(hi[r], _mm_mul_ps(qh, _mm_loadu_ps(pt[r].add(k + 4))));
                    }
                    k += 8;
                }
                let mut out = [0.0f32; 4];
                for r in 0..4 {
                    out[r] = reduce_halves(lo[r], hi[r]) + tail(q, t[r], n);
                }
                out
            }
        }
    }

    impl DotKernel for Avx {
        #[inline(always)]
        fn dot(self, a: &[f32], b: &[f32]) -> f32 {
            assert_eq!(a.len(), b.len());
            let n = a.len() / 8 * 8;
            // SAFETY: an `Avx` exists only where the CPU has AVX; loads read 8 floats at k < n.
            unsafe {
                let mut acc = _mm256_setzero_ps();
                let (pa, pb) = (a.as_ptr(), b.as_ptr());
                let mut k = 0;
                while k < n {
                    acc = _mm256_add_ps(
                        acc,
                        _mm256_mul_ps(_mm256_loadu_ps(pa.add(k)), _mm256_loadu_ps(pb.add(k))),
                    );
                    k += 8;
                }
                reduce_halves(_mm256_castps256_ps128(acc), _mm256_extractf128_ps(acc, 1))
                    + tail(a, b, n)
            }
        }

        #[inline(always)]
        fn dot_1x4(self, q: &[f32], t: [&[f32]; 4]) -> [f32; 4] {
            for row in &t {
                assert_eq!(row.len(), q.len());
            }
            let n = q.len() / 8 * 8;
            // SAFETY: as in `dot`, for the query and each of the four rows of its length.
            unsafe {
                let mut acc = [_mm256_setzero_ps(); 4];
                let pq = q.as_ptr();
                let pt = t.map(|r| r.as_ptr());
                let mut k = 0;
                while k < n {
                    let qv = _mm256_loadu_ps(pq.add(k));
                    for r in 0..4 {
                        acc[r] =
                            _mm256_add_ps(acc[r], _mm256_mul_ps(qv, _mm256_loadu_ps(pt[r].add(k))));
                    }
                    k += 8;
                }
                let mut out = [0.0f32; 4];
                for r in 0..4 {
                    out[r] = reduce_halves(
                        _mm256_castps256_ps128(acc[r]),
                        _mm256_extractf128_ps(acc[r], 1),
                    ) + tail(q, t[r], n);
                }
                out
            }
        }
    }

    /// Runs `task` compiled for AVX (its `run` is inlined here).
    #[target_feature(enable = "avx")]
    pub fn run_avx<T: super::KernelTask>(kernel: Avx, task: T) -> T::Output {
        task.run(kernel)
    }
}

/// A loop over dot products, written once for any kernel. Implementations mark `run`
/// `#[inline(always)]`, so that [`with_best_kernel`] compiles it for the chosen instruction set,
/// and call the kernel from plain loops, not closures (a closure is compiled without the
/// instruction set, and the kernel's calls inside it would not inline).
pub trait KernelTask {
    /// What the loop returns.
    type Output;
    /// Runs the loop with `kernel`.
    fn run<K: DotKernel>(self, kernel: K) -> Self::Output;
}

/// Runs `task` with the fastest kernel this CPU has. Every kernel gives the same bits.
pub fn with_best_kernel<T: KernelTask>(task: T) -> T::Output {
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(avx) = Avx::detect() {
            // SAFETY: `Avx::detect` found AVX on this CPU.
            return unsafe { x86::run_avx(avx, task) };
        }
        task.run(Sse2)
    }
    #[cfg(not(target_arch = "x86_64"))]
    task.run(Portable)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(n: usize, seed: usize) -> Vec<f32> {
        (0..n)
            .map(|k| (((k * 7919 + seed * 104_729) % 1009) as f32 / 1009.0) - 0.5)
            .collect()
    }

    #[test]
    fn every_kernel_gives_the_same_bits() {
        for n in [1usize, 7, 8, 64, 100, 128] {
            let q = data(n, 1);
            let rows: Vec<Vec<f32>> = (2..6).map(|s| data(n, s)).collect();
            let t = [&rows[0][..], &rows[1][..], &rows[2][..], &rows[3][..]];
            let want: Vec<u32> = t.iter().map(|r| Portable.dot(&q, r).to_bits()).collect();
            let four: Vec<u32> = Portable
                .dot_1x4(&q, t)
                .iter()
                .map(|v| v.to_bits())
                .collect();
            assert_eq!(four, want, "portable 1×4, n = {n}");
            #[cfg(target_arch = "x86_64")]
            {
                let sse: Vec<u32> = t.iter().map(|r| Sse2.dot(&q, r).to_bits()).collect();
                assert_eq!(sse, want, "SSE2, n = {n}");
                let sse4: Vec<u32> = Sse2.dot_1x4(&q, t).iter().map(|v| v.to_bits()).collect();
                assert_eq!(sse4, want, "SSE2 1×4, n = {n}");
                if let Some(avx) = Avx::detect() {
                    struct Task<'a>(&'a [f32], [&'a [f32]; 4]);
                    impl KernelTask for Task<'_> {
                        type Output = ([f32; 4], f32);
                        #[inline(always)]
                        fn run<K: DotKernel>(self, k: K) -> Self::Output {
                            (k.dot_1x4(self.0, self.1), k.dot(self.0, self.1[0]))
                        }
                    }
                    // SAFETY: AVX was detected.
                    let (four, one) = unsafe { x86::run_avx(avx, Task(&q, t)) };
                    let four: Vec<u32> = four.iter().map(|v| v.to_bits()).collect();
                    assert_eq!(four, want, "AVX 1×4, n = {n}");
                    assert_eq!(one.to_bits(), want[0], "AVX, n = {n}");
                }
            }
        }
    }
}
