//! Linear algebra beyond nalgebra's own: eigenvalues and eigenvectors of a real, non-symmetric
//! matrix (the state matrix of a damped or controlled system).

use nalgebra::{Complex, DMatrix, DVector};

/// Iteration budget of the eigenvalue solvers: nalgebra's default is unbounded, which loops
/// forever on matrices with extreme entries.
pub const MAX_EIGEN_ITERATIONS: usize = 10_000;

/// One eigenvalue of a real matrix and its (unit) eigenvector.
#[derive(Debug, Clone, PartialEq)]
pub struct EigenPair {
    /// The eigenvalue `lambda` (1/s for a state matrix).
    pub value: Complex<f64>,
    /// A unit eigenvector (`A v = lambda v`, `|v| = 1`).
    pub vector: DVector<Complex<f64>>,
}

impl EigenPair {
    /// Frequency of oscillation `|Im lambda| / 2 pi` (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.value.im.abs() / (2.0 * std::f64::consts::PI)
    }
    /// Damping ratio `-Re lambda / |lambda|` (-): 1 or more for a real decaying root, negative
    /// for a growing one.
    pub fn damping_ratio(&self) -> f64 {
        let m = self.value.norm();
        if m > 0.0 {
            -self.value.re / m
        } else {
            0.0
        }
    }
}

/// The eigenvalues of `a` with `Im >= 0` from its real Schur form (one of each conjugate pair,
/// and the real ones: `a` is real, so the other of a pair is the conjugate value with the
/// conjugate vector) and an eigenvector of each by inverse iteration; `None` if the Schur form
/// does not converge or a value is not finite.
pub fn eigen_pairs(a: &DMatrix<f64>) -> Option<Vec<EigenPair>> {
    let n = a.nrows();
    if n == 0 || !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    let schur = nalgebra::Schur::try_new(a.clone(), f64::EPSILON, MAX_EIGEN_ITERATIONS)?;
    let values = schur.complex_eigenvalues();
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    let mut out = Vec::with_capacity(n);
    if !values.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
        return None;
    }
    for &value in values.iter().filter(|v| v.im >= 0.0) {
        // Shifted a hair off the eigenvalue so that the solve is not exactly singular; a few
        // steps of inverse iteration then converge to the eigenvector.
        let shift = value + Complex::new(1e-10 * scale, 1e-10 * scale);
        let mut m = ac.clone();
        for i in 0..n {
            m[(i, i)] -= shift;
        }
        let lu = m.lu();
        let mut v = DVector::from_fn(n, |i, _| {
            Complex::new(1.0 + 0.1 * i as f64, 0.05 * (i % 3) as f64)
        });
        for _ in 0..3 {
            let w = lu.solve(&v)?;
            let norm = w.norm();
            if !(norm.is_finite() && norm > 0.0) {
                return None;
            }
            v = w.unscale(norm);
        }
        out.push(EigenPair { value, vector: v });
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped oscillator's state matrix `[[0, 1], [-k, -c]]` has the roots
    /// `-zeta w +- i w sqrt(1 - zeta^2)`, and each vector satisfies `A v = lambda v`.
    #[test]
    fn damped_oscillator_roots_and_vectors() {
        let (w, zeta): (f64, f64) = (12.0, 0.1);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w]);
        let pairs = eigen_pairs(&a).unwrap();
        // One of the conjugate pair: the root with Im > 0.
        assert_eq!(pairs.len(), 1);
        assert!(pairs[0].value.im > 0.0);
        for p in &pairs {
            assert!(
                (p.frequency_hz() - w * (1.0 - zeta * zeta).sqrt() / (2.0 * std::f64::consts::PI)).abs()
                    < 1e-12
            );
            assert!((p.damping_ratio() - zeta).abs() < 1e-12);
            let ac = a.map(|x| Complex::new(x, 0.0));
            let r = &ac * &p.vector - p.vector.scale(1.0).map(|x| x * p.value);
            assert!(r.norm() < 1e-9, "residual {}", r.norm());
        }
    }
}
