//! The `[n/n]` Padé approximant of a pure delay `e^{-s D}` as a real state-space system, a
//! cascade of first- and second-order all-pass sections.
//!
//! In the scaled variable `σ = s D` the approximant is `P(σ) = Q(-σ) / Q(σ)` with
//! `Q(σ) = sum_k c_k σ^k`, `c_k = (2n - k)! n! / ((2n)! k! (n - k)!)` (Baker & Graves-Morris,
//! *Padé Approximants*, 1996, §1.2). `Q` has all its roots `p_i` in the left half-plane, and
//! `P(σ) = prod_i (-σ - p_i) / (σ - p_i)`: a real root `-a` gives the section
//! `(a - σ) / (σ + a) = -1 + 2a / (σ + a)`, a pair `-α ± iβ` the section
//! `1 - 4 α σ / (σ^2 + 2 α σ + α^2 + β^2)`. A cascade of these keeps every pole as the eigenvalue
//! of its own small block (a companion form of `Q` would put coefficients up to `(2n)!/n!`
//! in one matrix and lose the poles to round-off).

use nalgebra::{Complex, DMatrix};

/// Highest order accepted: the roots of `Q` are found to about 1e-12 up to here.
pub const MAX_ORDER: usize = 12;

/// One section of the cascade, in the scaled variable `σ = s D`:
/// `ξ' = A ξ + B u`, `y = C ξ + D u`.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// `A` (1x1 or 2x2, row-major).
    pub a: Vec<f64>,
    /// `B`.
    pub b: Vec<f64>,
    /// `C`.
    pub c: Vec<f64>,
    /// `D` (-1 or 1).
    pub d: f64,
}

impl Section {
    /// Number of states (1 or 2).
    pub fn order(&self) -> usize {
        self.b.len()
    }
}

/// The coefficients `c_0 .. c_n` of `Q(σ)` (`c_0 = 1`).
pub fn denominator(n: usize) -> Vec<f64> {
    // c_{k+1} / c_k = (n - k) / ((2n - k) (k + 1)).
    let mut c = vec![1.0];
    for k in 0..n {
        let next = c[k] * (n - k) as f64 / ((2 * n - k) as f64 * (k + 1) as f64);
        c.push(next);
    }
    c
}

/// `Q(σ)` and `Q'(σ)` by Horner's rule.
fn eval(c: &[f64], s: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
    let (mut q, mut dq) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for &ck in c.iter().rev() {
        dq = dq * s + q;
        q = q * s + ck;
    }
    (q, dq)
}

/// The roots of `Q` with `Im >= 0` (one of each conjugate pair), from the companion matrix and
/// polished by Newton's method on `Q`; `None` if they cannot be found.
pub fn poles(n: usize) -> Option<Vec<Complex<f64>>> {
    if n == 0 {
        return Some(Vec::new());
    }
    let c = denominator(n);
    let lead = c[n];
    let comp = DMatrix::from_fn(n, n, |i, j| {
        if i == 0 {
            -c[n - 1 - j] / lead
        } else if j + 1 == i {
            1.0
        } else {
            0.0
        }
    });
    let schur = nalgebra::Schur::try_new(comp, f64::EPSILON, crate::linear::MAX_EIGEN_ITERATIONS)?;
    let mut roots: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    for r in &mut roots {
        for _ in 0..50 {
            let (q, dq) = eval(&c, *r);
            if dq.norm() == 0.0 {
                break;
            }
            let step = q / dq;
            *r -= step;
            if step.norm() <= 1e-15 * r.norm() {
                break;
            }
        }
    }
    let mut out: Vec<Complex<f64>> = Vec::new();
    let mut real = 0;
    for r in roots {
        if !(r.re.is_finite() && r.im.is_finite()) || r.re >= 0.0 {
            return None;
        }
        // Q has odd-order real root only for odd n; a pair's member with Im < 0 is dropped.
        if r.im.abs() <= 1e-9 * r.norm() {
            real += 1;
            out.push(Complex::new(r.re, 0.0));
        } else if r.im > 0.0 {
            out.push(r);
        }
    }
    let pairs = out.len() - real;
    (real + 2 * pairs == n).then_some(out)
}

/// The sections of the `[n/n]` approximant in `σ = s D`, real roots first; `None` if the
/// poles cannot be found (`n` above [`MAX_ORDER`]).
pub fn sections(n: usize) -> Option<Vec<Section>> {
    if n > MAX_ORDER {
        return None;
    }
    let mut out: Vec<Section> = poles(n)?
        .into_iter()
        .map(|p| {
            if p.im == 0.0 {
                let a = -p.re;
                Section {
                    a: vec![-a],
                    b: vec![1.0],
                    c: vec![2.0 * a],
                    d: -1.0,
                }
            } else {
                let (al, w2) = (-p.re, p.norm_sqr());
                Section {
                    a: vec![0.0, 1.0, -w2, -2.0 * al],
                    b: vec![0.0, 1.0],
                    c: vec![0.0, -4.0 * al],
                    d: 1.0,
                }
            }
        })
        .collect();
    out.sort_by_key(|s| s.order());
    Some(out)
}

/// The transfer function of `sections` at `σ` (for tests): the product of the sections'.
pub fn response(sections: &[Section], s: Complex<f64>) -> Complex<f64> {
    sections
        .iter()
        .map(|sec| {
            let g = if sec.order() == 1 {
                Complex::new(sec.c[0] * sec.b[0], 0.0) / (s - sec.a[0])
            } else {
                // (sI - A)^-1 B for the companion form [[0, 1], [-w2, -2 al]], B = [0, 1]:
                // [1, s] / (s^2 - a11 s - a10).
                let den = s * s - s * sec.a[3] - sec.a[2];
                (s * sec.c[1] + sec.c[0]) / den
            };
            g + sec.d
        })
        .product()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cascade is `Q(-σ) / Q(σ)` with the coefficients of the closed form, all-pass on the
    /// imaginary axis, and approaches `e^{-σ}` there as the order grows.
    #[test]
    fn cascade_is_the_pade_approximant() {
        for n in 1..=MAX_ORDER {
            let c = denominator(n);
            let secs = sections(n).unwrap_or_else(|| panic!("order {n}"));
            assert_eq!(secs.iter().map(Section::order).sum::<usize>(), n);
            for &(re, im) in &[(0.0, 0.3), (0.0, 2.0), (0.5, 1.0), (-0.2, 5.0), (1.5, -0.7)] {
                let s = Complex::new(re, im);
                let (q, _) = eval(&c, s);
                let (qm, _) = eval(&c, -s);
                let want = qm / q;
                let got = response(&secs, s);
                assert!(
                    (got - want).norm() <= 1e-10 * want.norm(),
                    "n {n} at {s}: {got} vs {want}"
                );
                if re == 0.0 {
                    assert!(
                        (got.norm() - 1.0).abs() < 1e-10,
                        "all-pass: n {n} |P| {}",
                        got.norm()
                    );
                }
            }
        }
        // Order 8 at σ = 2i: error of the [8/8] approximant ~ (σ^17 (8!)^2 / (16! 17!)) ~ 1e-12.
        let e = Complex::new(0.0, -2.0).exp();
        let p = response(&sections(8).unwrap(), Complex::new(0.0, 2.0));
        assert!((p - e).norm() < 1e-9, "{p} vs {e}");
        assert!(sections(MAX_ORDER + 1).is_none());
    }
}
