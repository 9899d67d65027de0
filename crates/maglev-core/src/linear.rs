//! Linear algebra beyond nalgebra's own: eigenvalues and eigenvectors of a real, non-symmetric
//! matrix (the state matrix of a damped or controlled system).
//!
//! [`eigenvalues`] balances the matrix, reduces it to Hessenberg form (nalgebra) and runs the
//! shifted double-step QR iteration of EISPACK's `hqr` (Wilkinson & Reinsch, *Handbook for
//! Automatic Computation II*, 1971; Press et al., *Numerical Recipes*, 2nd ed., §11.6) with its
//! exceptional shifts, which nalgebra's `Schur` lacks: that one stalls on some state matrices
//! of stiff controlled systems (a fast filter pole beside slow mechanics).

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

/// Most QR iterations spent on one eigenvalue (or pair) before giving up; exceptional shifts
/// every 10.
const HQR_ITERATIONS: usize = 60;

/// The eigenvalues of `a` (all `n`, conjugate pairs adjacent): balanced (Parlett-Reinsch),
/// reduced to Hessenberg form and deflated by the shifted QR iteration of `hqr` (see the module
/// docs); `None` if `a` is empty or not finite, or the iteration does not converge.
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = a.nrows();
    if n == 0 || !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    let mut b = a.clone();
    balance(&mut b);
    let h = b.hessenberg().h();
    hqr(h)
}

/// Most sweeps of [`balance`].
const BALANCE_SWEEPS: usize = 100;

/// Balance `m` in place as `D^-1 m D` (Parlett & Reinsch, Numer. Math. 13 (1969) 293: each
/// row and column scaled by powers of 2 until their off-diagonal 1-norms are within a factor
/// 2, which is exact in floating point) and return `D`. Bounded where nalgebra's
/// `balance_parlett_reinsch` is not (it loops forever when a norm overflows): at most
/// 100 sweeps, factors within `2^+-500`, rows or columns with a zero or
/// non-finite norm left alone.
pub fn balance(m: &mut DMatrix<f64>) -> DVector<f64> {
    let n = m.nrows();
    let mut d = DVector::from_element(n, 1.0);
    for _ in 0..BALANCE_SWEEPS {
        let mut converged = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for k in (0..n).filter(|&k| k != i) {
                c += m[(k, i)].abs();
                r += m[(i, k)].abs();
            }
            if !(c.is_finite() && r.is_finite()) || c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let (mut c2, mut r2, mut f) = (c, r, 1.0f64);
            let mut steps = 0;
            while c2 < r2 / 2.0 && steps < 500 {
                c2 *= 2.0;
                r2 /= 2.0;
                f *= 2.0;
                steps += 1;
            }
            while c2 >= r2 * 2.0 && steps > -500 {
                c2 /= 2.0;
                r2 *= 2.0;
                f /= 2.0;
                steps -= 1;
            }
            if c2 + r2 < 0.95 * s {
                converged = false;
                d[i] *= f;
                m.column_mut(i).scale_mut(f);
                m.row_mut(i).scale_mut(1.0 / f);
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// EISPACK's `hqr` on the upper Hessenberg matrix `h` (entries below the subdiagonal ignored).
#[allow(clippy::many_single_char_names)]
fn hqr(h: DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let n = h.nrows();
    // 1-based as in the published algorithm: a[(i, j)] is h[(i - 1, j - 1)].
    let mut a = DMatrix::zeros(n + 1, n + 1);
    a.view_mut((1, 1), (n, n)).copy_from(&h);
    let mut wr = vec![0.0; n + 1];
    let mut wi = vec![0.0; n + 1];
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += f64::abs(a[(i, j)]);
        }
    }
    let sign = |a: f64, b: f64| if b >= 0.0 { a.abs() } else { -a.abs() };
    let mut nn = n;
    let mut t = 0.0;
    while nn >= 1 {
        let mut its = 0;
        loop {
            let mut l = nn;
            while l >= 2 {
                let mut s = a[(l - 1, l - 1)].abs() + a[(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[(l, l - 1)].abs() + s == s {
                    a[(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[(nn, nn)];
            if l == nn {
                wr[nn] = x + t;
                wi[nn] = 0.0;
                nn -= 1;
            } else {
                let mut y = a[(nn - 1, nn - 1)];
                let mut w = a[(nn, nn - 1)] * a[(nn - 1, nn)];
                if l == nn - 1 {
                    let p = 0.5 * (y - x);
                    let q = p * p + w;
                    let mut z = q.abs().sqrt();
                    x += t;
                    if q >= 0.0 {
                        z = p + sign(z, p);
                        wr[nn - 1] = x + z;
                        wr[nn] = x + z;
                        if z != 0.0 {
                            wr[nn] = x - w / z;
                        }
                        wi[nn - 1] = 0.0;
                        wi[nn] = 0.0;
                    } else {
                        wr[nn - 1] = x + p;
                        wr[nn] = x + p;
                        wi[nn - 1] = -z;
                        wi[nn] = z;
                    }
                    nn -= 2;
                } else {
                    if its == HQR_ITERATIONS {
                        return None;
                    }
                    if its > 0 && its % 10 == 0 {
                        // Exceptional shift.
                        t += x;
                        for i in 1..=nn {
                            a[(i, i)] -= x;
                        }
                        let s = a[(nn, nn - 1)].abs() + a[(nn - 1, nn - 2)].abs();
                        x = 0.75 * s;
                        y = x;
                        w = -0.4375 * s * s;
                    }
                    its += 1;
                    let (mut p, mut q, mut r): (f64, f64, f64);
                    let mut m = nn - 2;
                    loop {
                        let z = a[(m, m)];
                        r = x - z;
                        let s = y - z;
                        p = (r * s - w) / a[(m + 1, m)] + a[(m, m + 1)];
                        q = a[(m + 1, m + 1)] - z - r - s;
                        r = a[(m + 2, m + 1)];
                        let s = p.abs() + q.abs() + r.abs();
                        p /= s;
                        q /= s;
                        r /= s;
                        if m == l {
                            break;
                        }
                        let u = a[(m, m - 1)].abs() * (q.abs() + r.abs());
                        let v = p.abs() * (a[(m - 1, m - 1)].abs() + z.abs() + a[(m + 1, m + 1)].abs());
                        if u + v == v {
                            break;
                        }
                        m -= 1;
                    }
                    for i in m + 2..=nn {
                        a[(i, i - 2)] = 0.0;
                        if i != m + 2 {
                            a[(i, i - 3)] = 0.0;
                        }
                    }
                    let mut k = m;
                    while k < nn {
                        if k != m {
                            p = a[(k, k - 1)];
                            q = a[(k + 1, k - 1)];
                            r = 0.0;
                            if k != nn - 1 {
                                r = a[(k + 2, k - 1)];
                            }
                            x = p.abs() + q.abs() + r.abs();
                            if x != 0.0 {
                                p /= x;
                                q /= x;
                                r /= x;
                            }
                        }
                        let s = sign((p * p + q * q + r * r).sqrt(), p);
                        if s != 0.0 {
                            if k == m {
                                if l != m {
                                    a[(k, k - 1)] = -a[(k, k - 1)];
                                }
                            } else {
                                a[(k, k - 1)] = -s * x;
                            }
                            p += s;
                            x = p / s;
                            y = q / s;
                            let z = r / s;
                            q /= p;
                            r /= p;
                            for j in k..=nn {
                                p = a[(k, j)] + q * a[(k + 1, j)];
                                if k != nn - 1 {
                                    p += r * a[(k + 2, j)];
                                    a[(k + 2, j)] -= p * z;
                                }
                                a[(k + 1, j)] -= p * y;
                                a[(k, j)] -= p * x;
                            }
                            let mmin = if nn < k + 3 { nn } else { k + 3 };
                            for i in l..=mmin {
                                p = x * a[(i, k)] + y * a[(i, k + 1)];
                                if k != nn - 1 {
                                    p += z * a[(i, k + 2)];
                                    a[(i, k + 2)] -= p * r;
                                }
                                a[(i, k + 1)] -= p * q;
                                a[(i, k)] -= p;
                            }
                        }
                        k += 1;
                    }
                }
            }
            if nn < 2 || l + 1 >= nn {
                break;
            }
        }
    }
    let out: Vec<Complex<f64>> = (1..=n).map(|i| Complex::new(wr[i], wi[i])).collect();
    out.iter()
        .all(|v| v.re.is_finite() && v.im.is_finite())
        .then_some(out)
}

/// A complex vector (an eigenvector).
pub type ComplexVector = DVector<Complex<f64>>;

/// A unit eigenvector of `a` for its eigenvalue `value`, by three steps of inverse iteration
/// from a shift a hair off it (1e-10 of `|value|`, or of 1e-6 of the largest entry for a
/// value near zero: close enough to tell apart eigenvalues 1e-8 apart relatively); `None` if
/// the solve fails.
pub fn eigenvector(a: &DMatrix<f64>, value: Complex<f64>) -> Option<DVector<Complex<f64>>> {
    eigenvectors(a, value).map(|(r, _)| r)
}

/// The right and the left unit eigenvectors of `a` for its eigenvalue `value` (`A r = lambda r`,
/// `l^T A = lambda l^T`), by inverse iteration as [`eigenvector`], both from one LU
/// factorisation of `A - shift`; `None` if a solve fails.
pub fn eigenvectors(a: &DMatrix<f64>, value: Complex<f64>) -> Option<(ComplexVector, ComplexVector)> {
    let n = a.nrows();
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    let hair = 1e-10 * value.norm().max(1e-6 * scale);
    let shift = value + Complex::new(hair, hair);
    let mut m: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    for i in 0..n {
        m[(i, i)] -= shift;
    }
    let lu = m.lu();
    let start = || {
        DVector::from_fn(n, |i, _| {
            Complex::new(1.0 + 0.1 * i as f64, 0.05 * (i % 3) as f64)
        })
    };
    let unit = |w: DVector<Complex<f64>>| {
        let norm = w.norm();
        (norm.is_finite() && norm > 0.0).then(|| w.unscale(norm))
    };
    let mut r = start();
    for _ in 0..3 {
        r = unit(lu.solve(&r)?)?;
    }
    // P (A - shift) = L U, so (A - shift)^T x = b is U^T L^T P x = b.
    let (l, u) = (lu.l(), lu.u());
    let mut left = start();
    for _ in 0..3 {
        let z = u.tr_solve_upper_triangular(&left)?;
        let mut w = l.tr_solve_lower_triangular(&z)?;
        lu.p().inv_permute_rows(&mut w);
        left = unit(w)?;
    }
    Some((r, left))
}

/// The participation factors of the mode of eigenvalue `value` of `a`:
/// `p_k = |l_k r_k| / sum_i |l_i r_i|` with `r`, `l` its right and left eigenvectors (Pérez-Arriaga,
/// Verghese, Schweppe, IEEE Trans. PAS 101 (1982) 3117), a share per state that does not
/// depend on the states' scaling; `None` if the eigenvectors cannot be found.
pub fn participation(a: &DMatrix<f64>, value: Complex<f64>) -> Option<Vec<f64>> {
    let (r, l) = eigenvectors(a, value)?;
    participation_of(&r, &l)
}

/// The participation factors of a mode of right and left eigenvectors `r`, `l`.
pub fn participation_of(r: &DVector<Complex<f64>>, l: &DVector<Complex<f64>>) -> Option<Vec<f64>> {
    let p: Vec<f64> = r.iter().zip(l.iter()).map(|(ri, li)| (ri * li).norm()).collect();
    let total: f64 = p.iter().sum();
    (total.is_finite() && total > 0.0).then(|| p.iter().map(|x| x / total).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `eigenvalues` finds the roots of a polynomial from its companion matrix (known roots,
    /// real and complex, a double root), and agrees with nalgebra's Schur form on a random
    /// matrix.
    #[test]
    fn hqr_eigenvalues_of_known_spectra() {
        // (s - 1)(s + 2)(s + 3 - 4i)(s + 3 + 4i)(s + 0.5)^2
        let roots = [
            Complex::new(1.0, 0.0),
            Complex::new(-2.0, 0.0),
            Complex::new(-3.0, 4.0),
            Complex::new(-3.0, -4.0),
            Complex::new(-0.5, 0.0),
            Complex::new(-0.5, 0.0),
        ];
        let mut c = vec![Complex::new(1.0, 0.0)];
        for r in roots {
            let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
            for (k, ck) in c.iter().enumerate() {
                next[k + 1] += ck;
                next[k] -= ck * r;
            }
            c = next;
        }
        let n = roots.len();
        let comp = DMatrix::from_fn(n, n, |i, j| {
            if i == 0 {
                -c[n - 1 - j].re
            } else if j + 1 == i {
                1.0
            } else {
                0.0
            }
        });
        let mut got = eigenvalues(&comp).unwrap();
        assert_eq!(got.len(), n);
        for r in roots {
            let (k, d) = got
                .iter()
                .enumerate()
                .map(|(k, g)| (k, (g - r).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            // The double root is found to sqrt(eps).
            assert!(d < 1e-7, "root {r}: nearest {} at {d}", got[k]);
            got.remove(k);
        }
        let m = DMatrix::from_fn(9, 9, |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + 0.1 * (i as f64 - j as f64)
        });
        let mut ours = eigenvalues(&m).unwrap();
        let mut theirs: Vec<Complex<f64>> = m.clone().schur().complex_eigenvalues().iter().copied().collect();
        let key = |a: &Complex<f64>, b: &Complex<f64>| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im));
        ours.sort_by(key);
        theirs.sort_by(key);
        for (a, b) in ours.iter().zip(&theirs) {
            assert!((a - b).norm() < 1e-9 * b.norm().max(1.0), "{a} vs {b}");
        }
        // Balancing ends on extreme entries (nalgebra's loops forever when a norm overflows)
        // and is a similarity: the eigenvalues of a graded matrix are kept.
        let mut huge = DMatrix::from_fn(4, 4, |i, j| {
            if i == j {
                1.0
            } else {
                10f64.powi(300 - 150 * ((i + j) % 3) as i32)
            }
        });
        balance(&mut huge);
        assert!(huge.iter().all(|x| x.is_finite()));
        let graded = DMatrix::from_row_slice(3, 3, &[1.0, 1e6, 0.0, 1e-6, 2.0, 1e8, 0.0, 1e-8, 3.0]);
        let mut b = graded.clone();
        let d = balance(&mut b);
        let back = DMatrix::from_fn(3, 3, |i, j| b[(i, j)] * d[j].recip() * d[i]);
        assert!((back - &graded).norm() <= 1e-12 * graded.norm());
        // Right and left eigenvectors: A r = lambda r, A^T l = lambda l.
        let mc = m.map(|x| Complex::new(x, 0.0));
        for &lambda in &ours {
            let (r, l) = eigenvectors(&m, lambda).unwrap();
            let rr = &mc * &r - r.map(|x| x * lambda);
            let rl = mc.transpose() * &l - l.map(|x| x * lambda);
            assert!(
                rr.norm() < 1e-8 && rl.norm() < 1e-8,
                "{lambda}: {} {}",
                rr.norm(),
                rl.norm()
            );
        }
    }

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
