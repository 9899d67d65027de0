//! The numerical kernels of the time step, and the one place where the step is dispatched to
//! code compiled for AVX2.
//!
//! Everything here is plain arithmetic on slices, written so that it vectorises, with every sum
//! in a fixed order: the results do not depend on the instruction set the code was compiled for
//! (no operation is fused into a multiply-add or reordered), which the tests check bit for bit.
//!
//! Dense matrix-vector products are laid out for SIMD: a matrix is stored by columns in groups
//! of four rows (`[f64; 4]`), so `A x` is a sequence of four-wide multiply-adds held in
//! registers.
//!
//! ## AVX2
//! [`Simd::run`] runs a [`Kernel`] compiled for AVX2 when the CPU has it (four-wide vectors
//! instead of two). It covers what the kernel's `run` inlines: the time loop runs each whole
//! step (the interaction's update and the solver step) as one kernel, and the functions of the
//! step are marked `#[inline(always)]` so that they are compiled into it. (A closure would not
//! do: its body is a function of its own that the compiler may leave out of line, and then
//! portable.) The benchmark `odu_maglev_5.5s_portable` times the same run on the portable path,
//! so that a lost annotation shows as a lost gain rather than silently.
//!
//! One kernel outside the step is written in AVX2 intrinsics and chosen by [`Simd::detect`]
//! on its own: the random profile's cubic lookups along a load point's positions
//! (`guideway::profile::random`), which do not vectorise as plain code. Its values are `at`'s
//! bit for bit, and it runs on either path of the step.

/// Work that [`Simd::run`] compiles for AVX2: `run` must be `#[inline(always)]`, and so must
/// everything hot it calls.
pub trait Kernel {
    /// What the work returns.
    type Output;
    /// Do the work.
    fn run(self) -> Self::Output;
}

/// Which code a step runs as: compiled for AVX2 (when the CPU has it) or portable. The results
/// are the same bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Simd {
    avx2: bool,
}

impl Simd {
    /// AVX2 if this CPU has it, else portable.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let avx2 = false;
        Self { avx2 }
    }
    /// Portable code only (for comparison and tests).
    pub fn portable() -> Self {
        Self { avx2: false }
    }
    /// Whether [`Simd::run`] takes the AVX2 path.
    pub fn is_avx2(self) -> bool {
        self.avx2
    }
    /// Run `k`, compiled for AVX2 if this is the AVX2 path.
    #[inline(always)]
    pub fn run<K: Kernel>(self, k: K) -> K::Output {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is true only when the CPU has AVX2 (`Simd::detect`).
            return unsafe { in_avx2(k) };
        }
        k.run()
    }
}

/// `k.run()` compiled for AVX2.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn in_avx2<K: Kernel>(k: K) -> K::Output {
    k.run()
}

/// Dot product with four accumulators (vectorises; fixed order, so deterministic).
#[inline(always)]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let ca = a.chunks_exact(4);
    let cb = b.chunks_exact(4);
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        acc[0] += x[0] * y[0];
        acc[1] += x[1] * y[1];
        acc[2] += x[2] * y[2];
        acc[3] += x[3] * y[3];
    }
    let mut s = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// `(a . x, a . y)` in one pass, four accumulators each (the order of [`dot`]).
#[inline(always)]
pub fn dot2(a: &[f64], x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = a.len().min(x.len()).min(y.len());
    let (a, x, y) = (&a[..n], &x[..n], &y[..n]);
    let mut p = [0.0; 4];
    let mut q = [0.0; 4];
    let (ca, cx, cy) = (a.chunks_exact(4), x.chunks_exact(4), y.chunks_exact(4));
    let (ra, rx, ry) = (ca.remainder(), cx.remainder(), cy.remainder());
    for ((a, x), y) in ca.zip(cx).zip(cy) {
        for k in 0..4 {
            p[k] += a[k] * x[k];
            q[k] += a[k] * y[k];
        }
    }
    let (mut s, mut t) = ((p[0] + p[2]) + (p[1] + p[3]), (q[0] + q[2]) + (q[1] + q[3]));
    for ((a, x), y) in ra.iter().zip(rx).zip(ry) {
        s += a * x;
        t += a * y;
    }
    (s, t)
}

/// `y += alpha x`.
#[inline(always)]
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &mut y[..n]);
    for i in 0..n {
        y[i] += alpha * x[i];
    }
}

/// `sum c[i] * y[i]` over the overlap of a coefficient run starting at DOF `cs` and a run of
/// `y` starting at DOF `ys`.
#[inline(always)]
pub fn overlap_dot(c: &[f64], cs: usize, y: &[f64], ys: usize) -> f64 {
    let lo = cs.max(ys);
    let hi = (cs + c.len()).min(ys + y.len());
    if lo >= hi {
        return 0.0;
    }
    dot(&c[lo - cs..hi - cs], &y[lo - ys..hi - ys])
}

/// `(x, v) <- R (x, v)` entry by entry, `R` the 2 x 2 maps `r` (`[r00, r01, r10, r11]`, one
/// entry per DOF). The slices arrive as arguments, so the compiler knows they do not overlap
/// and vectorises without run-time overlap checks.
#[inline(always)]
pub fn map2(r: &[Vec<f64>; 4], x: &mut [f64], v: &mut [f64]) {
    let len = x.len().min(v.len());
    let (x, v) = (&mut x[..len], &mut v[..len]);
    let (r00, r01, r10, r11) = (&r[0][..len], &r[1][..len], &r[2][..len], &r[3][..len]);
    for i in 0..len {
        let (xi, vi) = (x[i], v[i]);
        x[i] = r00[i] * xi + r01[i] * vi;
        v[i] = r10[i] * xi + r11[i] * vi;
    }
}

/// Row-major copy of a matrix.
pub fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let (r, c) = m.shape();
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(m[(i, j)]);
        }
    }
    v
}

/// Four rows of one column.
pub(crate) type Quad = [f64; 4];

/// `acc += col * s`, four rows at once.
#[inline(always)]
fn fma4(acc: &mut Quad, col: &Quad, s: f64) {
    for i in 0..4 {
        acc[i] += col[i] * s;
    }
}

/// A dense `rows x cols` matrix stored by columns, each column as `groups = ceil(rows / 4)`
/// quads (the padding rows are zero).
#[derive(Debug, Clone, Default)]
pub(crate) struct ColumnQuads {
    pub cols: usize,
    pub groups: usize,
    /// `data[col * groups + g][i]` is entry `(4 g + i, col)`.
    data: Vec<Quad>,
}

impl ColumnQuads {
    /// From a row-major `rows x cols` matrix.
    pub fn from_row_major(rows: usize, cols: usize, a: &[f64]) -> Self {
        let groups = rows.div_ceil(4);
        let mut data = vec![[0.0; 4]; groups * cols];
        for r in 0..rows {
            for c in 0..cols {
                data[c * groups + r / 4][r % 4] = a[r * cols + c];
            }
        }
        Self { cols, groups, data }
    }

    /// `acc = A x` (`acc` holds `groups` quads, row `r` in `acc[r / 4][r % 4]`; `x` has
    /// `cols` entries).
    #[inline(always)]
    pub fn mul_into(&self, x: &[f64], acc: &mut [Quad]) {
        self.mul_parts_into(&[x], acc)
    }

    /// [`ColumnQuads::mul_into`] with `x` given in consecutive parts (the first part's entries
    /// multiply the first columns, and so on), so that it need not be copied together.
    #[inline(always)]
    pub fn mul_parts_into(&self, x: &[&[f64]], acc: &mut [Quad]) {
        match self.groups {
            1 => self.mul_fixed::<1>(x, acc),
            2 => self.mul_fixed::<2>(x, acc),
            3 => self.mul_fixed::<3>(x, acc),
            4 => self.mul_fixed::<4>(x, acc),
            5 => self.mul_fixed::<5>(x, acc),
            6 => self.mul_fixed::<6>(x, acc),
            7 => self.mul_fixed::<7>(x, acc),
            8 => self.mul_fixed::<8>(x, acc),
            // A 3-car train: its 36 connectors and its 63-DOF vehicle block (every other size
            // takes the general loop: each fixed size is compiled into every product's caller).
            9 => self.mul_fixed::<9>(x, acc),
            16 => self.mul_fixed::<16>(x, acc),
            g => {
                let acc = &mut acc[..g];
                acc.iter_mut().for_each(|q| *q = [0.0; 4]);
                let xs = x.iter().flat_map(|p| p.iter()).take(self.cols);
                for (col, &s) in self.data.chunks_exact(g).zip(xs) {
                    for (a, c) in acc.iter_mut().zip(col) {
                        fma4(a, c, s);
                    }
                }
            }
        }
    }

    /// [`ColumnQuads::mul_parts_into`] with the group count known, so the accumulators stay
    /// in registers (the same sums in the same order).
    #[inline(always)]
    fn mul_fixed<const G: usize>(&self, x: &[&[f64]], acc: &mut [Quad]) {
        let mut a = [[0.0; 4]; G];
        let mut data = &self.data[..self.cols * G];
        for part in x {
            let n = part.len().min(data.len() / G);
            for (col, &s) in data[..n * G].chunks_exact(G).zip(&part[..n]) {
                for g in 0..G {
                    fma4(&mut a[g], &col[g], s);
                }
            }
            data = &data[n * G..];
        }
        // Stored through an opaque copy of the destination, so that the caller reads the
        // quads back from memory: left to see the stores, LLVM splits the last accumulators
        // into scalar and two-wide parts to suit the caller's reads of single entries.
        std::hint::black_box(acc)[..G].copy_from_slice(&a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Row `r` of `A x`, summed column by column as the kernel does.
    fn plain(a: &[f64], cols: usize, x: &[f64], r: usize) -> f64 {
        (0..cols).fold(0.0, |s, c| s + a[r * cols + c] * x[c])
    }

    #[test]
    fn column_quads_product_is_the_plain_product_bit_for_bit() {
        // Every group count the fixed kernels cover (1 to 8, 9, 16), and the general loop.
        for rows in [1, 3, 4, 5, 8, 11, 21, 32, 33, 40, 48, 63, 64, 65, 70] {
            let cols = rows + 3;
            let a: Vec<f64> = (0..rows * cols)
                .map(|i| ((i * 37 % 101) as f64 - 50.0) / 7.0)
                .collect();
            let x: Vec<f64> = (0..cols).map(|i| (i as f64 * 0.37).sin()).collect();
            let m = ColumnQuads::from_row_major(rows, cols, &a);
            let mut acc = vec![[f64::NAN; 4]; m.groups];
            m.mul_into(&x, &mut acc);
            for r in 0..rows {
                assert_eq!(
                    acc[r / 4][r % 4].to_bits(),
                    plain(&a, cols, &x, r).to_bits(),
                    "{rows} rows, row {r}"
                );
            }
            for r in rows..4 * m.groups {
                assert_eq!(acc[r / 4][r % 4], 0.0, "{rows} rows, padding row {r}");
            }
            // The same product with `x` in two parts, split anywhere.
            for split in [0, 1, cols / 2, cols] {
                let (x1, x2) = x.split_at(split);
                let mut parts = vec![[f64::NAN; 4]; m.groups];
                m.mul_parts_into(&[x1, x2], &mut parts);
                let bits = |a: &[Quad]| a.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&parts), bits(&acc), "{rows} rows, split at {split}");
            }
        }
    }
}
