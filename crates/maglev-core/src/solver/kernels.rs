//! Dense matrix-vector products of the time step, laid out for SIMD: a matrix is stored by
//! columns in groups of four rows (`[f64; 4]`), so `A x` is a sequence of four-wide
//! multiply-adds held in registers. Each entry is summed column by column in a fixed order, so
//! results do not depend on the instruction set the code was compiled for.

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
        // Every group count the fixed kernels cover, and two beyond (the general loop).
        for rows in [1, 3, 4, 5, 8, 11, 21, 32, 33, 40] {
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
