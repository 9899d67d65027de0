//! EMS levitation: magnet force laws with per-magnet PD gap control, bias currents and the
//! linearised levitation stiffness and damping.
//!
//! The air gap of a magnet is `gap = g0 + w_up(x) - u` with `w_up` the guideway's upward
//! displacement under the magnet and `u` the magnet's upward displacement; the attractive force
//! `F` pulls the magnet up and the guideway down. Force laws ([`ForceLaw`]):
//!
//! * `Nonlinear` (default): `F = C (I / gap)^2`, `I = max(0, I0 + kp (gap - g0) + kd gap')`,
//!   with the bias current `I0` set from the magnet's static share of the weight,
//!   `C (I0 / g0)^2 = F0`.
//! * `Linearized`: the tangent of the above at `(g0, I0)`:
//!   `F = F0 + (k_c - k_n) (gap - g0) + c gap'` with control stiffness `k_c = 2 C I0 kp / g0^2`,
//!   open-loop negative stiffness `k_n = 2 C I0^2 / g0^3` and damping `c = 2 C I0 kd / g0^2`.
//! * `Paper`: the seed paper's Eqs. 4-7 as written: `F = F0 + C kp^2 e|e| / gap^2 +
//!   C kd^2 e'|e'| / gap^2`, `e = gap - g0`, keeping the sign of each error (the paper squares
//!   the errors, which loses it). Its linearisation about `g0` has zero stiffness and damping,
//!   so small motions are held only by the higher-order terms.

use crate::problem::Checker;
use crate::solver::{forces_one_by_one, ConnectorLaw, ConnectorLaws};

/// Which magnet force law to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceLaw {
    /// `F = C (I / gap)^2` with PD current control about a bias current.
    Nonlinear,
    /// Tangent of the nonlinear law at the nominal gap.
    Linearized,
    /// The seed paper's "PD controller equivalence", Eqs. 4-7, signs kept.
    Paper,
}

/// Levitation parameters shared by every magnet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Levitation {
    /// Force law.
    pub force_law: ForceLaw,
    /// Nominal (desired) air gap g0 (m).
    pub nominal_gap: f64,
    /// Magnet constant C = mu0 N^2 A / 4 (N m^2 / A^2).
    pub magnet_constant: f64,
    /// Proportional gain kp (A/m).
    pub proportional_gain: f64,
    /// Derivative gain kd (A s/m).
    pub derivative_gain: f64,
    /// Spread each magnet's force (and sensed gap) over its length instead of its centre.
    pub spread_over_length: bool,
    /// Gap above which a magnet has lost levitation (m).
    pub max_gap: f64,
    /// Current above which the run fails (A).
    pub max_current: f64,
}

impl Levitation {
    /// Check parameters, adding each problem to `c`.
    pub fn validate(&self, c: &mut Checker) {
        c.positive("levitation.nominal_gap", self.nominal_gap);
        c.positive("levitation.magnet_constant", self.magnet_constant);
        c.non_negative("levitation.proportional_gain", self.proportional_gain);
        c.non_negative("levitation.derivative_gain", self.derivative_gain);
        c.positive("levitation.max_gap", self.max_gap);
        c.positive("levitation.max_current", self.max_current);
        if self.max_gap <= self.nominal_gap {
            c.push(
                "levitation.max_gap",
                format!("must exceed levitation.nominal_gap ({} m)", self.nominal_gap),
            );
        }
    }

    /// Operating point of a magnet carrying the static force `f0` (N) at the nominal gap.
    pub fn operating_point(&self, f0: f64) -> OperatingPoint {
        let (c, g0) = (self.magnet_constant, self.nominal_gap);
        let i0 = g0 * (f0.max(0.0) / c).sqrt();
        let negative = 2.0 * c * i0 * i0 / (g0 * g0 * g0);
        let control = 2.0 * c * i0 * self.proportional_gain / (g0 * g0);
        let damping = 2.0 * c * i0 * self.derivative_gain / (g0 * g0);
        let (k, d) = match self.force_law {
            ForceLaw::Nonlinear | ForceLaw::Linearized => (control - negative, damping),
            ForceLaw::Paper => (0.0, 0.0),
        };
        OperatingPoint {
            static_force: f0,
            bias_current: i0,
            negative_stiffness: negative,
            control_stiffness: control,
            control_damping: damping,
            stiffness: k,
            damping: d,
        }
    }

    /// The connector law of a magnet with operating point `op`.
    pub fn magnet_law(&self, op: &OperatingPoint) -> MagnetLaw {
        MagnetLaw {
            law: self.force_law,
            c: self.magnet_constant,
            g0: self.nominal_gap,
            i0: op.bias_current,
            kp: self.proportional_gain,
            kd: self.derivative_gain,
            f0: op.static_force,
            k_lin: op.stiffness,
            c_lin: op.damping,
        }
    }
}

/// Linearised figures of one magnet at the nominal gap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    /// Static force carried (N).
    pub static_force: f64,
    /// Bias current I0 (A).
    pub bias_current: f64,
    /// Open-loop negative stiffness `2 C I0^2 / g0^3` (N/m).
    pub negative_stiffness: f64,
    /// Control stiffness `2 C I0 kp / g0^2` (N/m).
    pub control_stiffness: f64,
    /// Control damping `2 C I0 kd / g0^2` (N s/m).
    pub control_damping: f64,
    /// Net closed-loop levitation stiffness of the selected law at g0 (N/m).
    pub stiffness: f64,
    /// Closed-loop levitation damping of the selected law at g0 (N s/m).
    pub damping: f64,
}

/// Force law of one magnet as a connector: `lambda` = attractive force (N), `r` = gap (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagnetLaw {
    law: ForceLaw,
    c: f64,
    g0: f64,
    i0: f64,
    kp: f64,
    kd: f64,
    f0: f64,
    k_lin: f64,
    c_lin: f64,
}

impl MagnetLaw {
    /// Nominal gap g0 (m).
    pub fn nominal_gap(&self) -> f64 {
        self.g0
    }
    /// Coil current (A) at gap `gap` (m) and gap rate `rate` (m/s); for the linearized and
    /// paper laws, the current of the nonlinear law that gives the same force.
    pub fn current(&self, gap: f64, rate: f64) -> f64 {
        match self.law {
            ForceLaw::Nonlinear => (self.i0 + self.kp * (gap - self.g0) + self.kd * rate).max(0.0),
            _ => {
                let (f, _, _) = self.force(gap, rate);
                gap.max(0.0) * (f.max(0.0) / self.c).sqrt()
            }
        }
    }
}

impl ConnectorLaw for MagnetLaw {
    fn force(&self, r: f64, rdot: f64) -> (f64, f64, f64) {
        // Keep the law finite for a closed gap; the model reports the failure.
        let g = r.max(1e-6 * self.g0);
        match self.law {
            ForceLaw::Nonlinear => {
                let i = self.i0 + self.kp * (g - self.g0) + self.kd * rdot;
                if i <= 0.0 {
                    return (0.0, 0.0, 0.0);
                }
                let f = self.c * i * i / (g * g);
                let df_di = 2.0 * self.c * i / (g * g);
                (f, df_di * self.kp - 2.0 * f / g, df_di * self.kd)
            }
            ForceLaw::Linearized => (
                self.f0 + self.k_lin * (r - self.g0) + self.c_lin * rdot,
                self.k_lin,
                self.c_lin,
            ),
            ForceLaw::Paper => {
                let e = g - self.g0;
                let a = self.c * self.kp * self.kp;
                let b = self.c * self.kd * self.kd;
                let g2 = g * g;
                let fs = a * e * e.abs() / g2;
                let fd = b * rdot * rdot.abs() / g2;
                let f = self.f0 + fs + fd;
                (
                    f,
                    2.0 * a * e.abs() / g2 - 2.0 * (fs + fd) / g,
                    2.0 * b * rdot.abs() / g2,
                )
            }
        }
    }
}

/// The laws of a vehicle's magnets, field by field: when all follow the nonlinear law (the
/// default) and connector `j` uses law `j`, the solver's per-iteration evaluation of all
/// magnets is one branch-free pass that vectorises. The results are those of
/// [`MagnetLaw::force`] magnet by magnet, bit for bit (the same operations in the same order).
#[derive(Debug, Clone)]
pub struct MagnetBank {
    laws: Vec<MagnetLaw>,
    /// Whether every law is the nonlinear one.
    nonlinear: bool,
    /// The parameters four magnets at a time (the last quad padded with the last law).
    quads: Vec<LawQuad>,
}

impl MagnetBank {
    /// The bank of `laws`, law `k` at index `k`.
    pub fn new(laws: Vec<MagnetLaw>) -> Self {
        let quads = (0..laws.len().div_ceil(4))
            .map(|q| {
                let law = |k: usize| laws[(4 * q + k).min(laws.len() - 1)];
                let lanes = |f: fn(&MagnetLaw) -> f64| [0, 1, 2, 3].map(|k| f(&law(k)));
                LawQuad {
                    c: lanes(|l| l.c),
                    g0: lanes(|l| l.g0),
                    g_min: lanes(|l| 1e-6 * l.g0),
                    i0: lanes(|l| l.i0),
                    kp: lanes(|l| l.kp),
                    kd: lanes(|l| l.kd),
                }
            })
            .collect();
        Self {
            nonlinear: laws.iter().all(|l| l.law == ForceLaw::Nonlinear),
            quads,
            laws,
        }
    }

    /// The laws, magnet by magnet.
    pub fn laws(&self) -> &[MagnetLaw] {
        &self.laws
    }

    /// Number of magnets.
    pub fn len(&self) -> usize {
        self.laws.len()
    }

    /// Whether the bank has no magnet.
    pub fn is_empty(&self) -> bool {
        self.laws.is_empty()
    }

    /// Nominal gap g0 (m), the same for every magnet (0 for an empty bank).
    pub fn nominal_gap(&self) -> f64 {
        self.laws.first().map_or(0.0, |l| l.nominal_gap())
    }

    /// Coil currents (A) of magnets `0..gap.len()` at gaps `gap` (m) and gap rates `rate`
    /// (m/s): [`MagnetLaw::current`] of each, in one pass for the nonlinear law.
    pub fn currents(&self, gap: &[f64], rate: &[f64], out: &mut [f64]) {
        let n = gap.len();
        if !self.nonlinear {
            for (j, o) in out[..n].iter_mut().enumerate() {
                *o = self.laws[j].current(gap[j], rate[j]);
            }
            return;
        }
        for ((o, l), (&g, &r)) in out[..n].iter_mut().zip(&self.laws).zip(gap.iter().zip(rate)) {
            let i = l.i0 + l.kp * (g - l.g0) + l.kd * r;
            *o = if i > 0.0 { i } else { 0.0 };
        }
    }

    /// Whether every magnet `0..gap.len()` of a bank of nonlinear laws is plainly within the
    /// limits: finite gap rate, gap in `(0, max_gap]` (m), current at most `max_current` (A).
    /// `false` says only "look closer" (and is the answer for the other laws).
    pub fn all_within_limits(&self, gap: &[f64], rate: &[f64], max_gap: f64, max_current: f64) -> bool {
        let n = gap.len();
        if !self.nonlinear || n > self.laws.len() || rate.len() < n {
            return false;
        }
        let mut ok = true;
        for (l, (&g, &r)) in self.laws.iter().zip(gap.iter().zip(rate)) {
            let i = l.i0 + l.kp * (g - l.g0) + l.kd * r;
            // Each comparison is false for a NaN; a current <= max_current (> 0) stays so
            // when cut at zero.
            ok &= (g > 0.0) & (g <= max_gap) & (r.abs() < f64::INFINITY) & (i <= max_current);
        }
        ok
    }

    /// [`MagnetBank::nonlinear`] compiled for AVX2 (the same results bit for bit: no operation
    /// is fused or reordered).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn nonlinear_avx2(&self, r: &[f64], rdot: &[f64], out: (&mut [f64], &mut [f64], &mut [f64])) {
        self.nonlinear(r, rdot, out)
    }

    /// The nonlinear law of magnets `0..r.len()`, in one pass.
    #[inline(always)]
    fn nonlinear(&self, r: &[f64], rdot: &[f64], out: (&mut [f64], &mut [f64], &mut [f64])) {
        let n = r.len();
        let (f, kr, kv) = out;
        for (q, p) in self.quads.iter().enumerate() {
            let b = 4 * q;
            if b >= n {
                break;
            }
            let m = (n - b).min(4);
            // Lanes past the last magnet repeat its law at the nominal gap (discarded); the
            // copies are lane by lane, so that whole quads need no call to memcpy.
            let (mut rq, mut vq) = (p.g0, [0.0; 4]);
            for k in 0..m {
                (rq[k], vq[k]) = (r[b + k], rdot[b + k]);
            }
            let (fq, krq, kvq) = p.nonlinear(rq, vq);
            for k in 0..m {
                (f[b + k], kr[b + k], kv[b + k]) = (fq[k], krq[k], kvq[k]);
            }
        }
    }
}

impl ConnectorLaws for MagnetBank {
    fn force(&self, k: usize, r: f64, rdot: f64) -> (f64, f64, f64) {
        self.laws[k].force(r, rdot)
    }

    fn forces(&self, law: &[usize], r: &[f64], rdot: &[f64], out: (&mut [f64], &mut [f64], &mut [f64])) {
        let n = law.len();
        let in_order = n <= self.laws.len() && law.iter().enumerate().all(|(j, &k)| j == k);
        if !(self.nonlinear && in_order) {
            return forces_one_by_one(self, law, r, rdot, out);
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { self.nonlinear_avx2(&r[..n], rdot, out) };
        }
        self.nonlinear(&r[..n], rdot, out)
    }
}

/// Four magnets' nonlinear-law parameters, lane by lane.
#[derive(Debug, Clone, Copy)]
struct LawQuad {
    c: [f64; 4],
    g0: [f64; 4],
    /// `1e-6 g0` (m): the smallest gap the law is evaluated at.
    g_min: [f64; 4],
    i0: [f64; 4],
    kp: [f64; 4],
    kd: [f64; 4],
}

impl LawQuad {
    /// [`MagnetLaw::force`] of the four magnets, nonlinear law, statement by statement over
    /// the lanes (so each is one vector operation), its branches as selects: `max` as a
    /// comparison gives the same value, a NaN gap included, `g_min` being positive.
    #[inline(always)]
    fn nonlinear(&self, r: [f64; 4], rdot: [f64; 4]) -> ([f64; 4], [f64; 4], [f64; 4]) {
        let lanes = |f: &dyn Fn(usize) -> f64| -> [f64; 4] { [f(0), f(1), f(2), f(3)] };
        let g = lanes(&|k| if r[k] > self.g_min[k] { r[k] } else { self.g_min[k] });
        let i = lanes(&|k| self.i0[k] + self.kp[k] * (g[k] - self.g0[k]) + self.kd[k] * rdot[k]);
        let f = lanes(&|k| self.c[k] * i[k] * i[k] / (g[k] * g[k]));
        let df_di = lanes(&|k| 2.0 * self.c[k] * i[k] / (g[k] * g[k]));
        let kr = lanes(&|k| df_di[k] * self.kp[k] - 2.0 * f[k] / g[k]);
        let kv = lanes(&|k| df_di[k] * self.kd[k]);
        let on = |x: [f64; 4]| lanes(&|k| if i[k] <= 0.0 { 0.0 } else { x[k] });
        (on(f), on(kr), on(kv))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn odu(law: ForceLaw) -> Levitation {
        Levitation {
            force_law: law,
            nominal_gap: 0.00762,
            magnet_constant: 0.002168,
            proportional_gain: 110.0 / 0.0254,
            derivative_gain: 1.5 / 0.0254,
            spread_over_length: false,
            max_gap: 0.02,
            max_current: 200.0,
        }
    }

    /// Derived figures from the notes: I0 ~ 15.4 A for W/12 of 10,890 kg.
    #[test]
    fn odu_operating_point() {
        let lev = odu(ForceLaw::Nonlinear);
        let op = lev.operating_point(10_890.0 * 9.80665 / 12.0);
        assert!((op.bias_current - 15.4).abs() < 0.1, "{}", op.bias_current);
        let law = lev.magnet_law(&op);
        let (f, _, _) = law.force(0.00762, 0.0);
        assert!((f - op.static_force).abs() < 1e-9 * f);
        assert!(op.stiffness > 0.0);
    }

    /// The analytic derivatives of every law match finite differences.
    #[test]
    fn law_derivatives_match_finite_differences() {
        for law in [ForceLaw::Nonlinear, ForceLaw::Linearized, ForceLaw::Paper] {
            let lev = odu(law);
            let l = lev.magnet_law(&lev.operating_point(8000.0));
            for &(g, gd) in &[(0.0070, 0.01), (0.0080, -0.02), (0.0076, 0.0)] {
                let (_, kr, kv) = l.force(g, gd);
                let h = 1e-8;
                let nr = (l.force(g + h, gd).0 - l.force(g - h, gd).0) / (2.0 * h);
                let hv = 1e-6;
                let nv = (l.force(g, gd + hv).0 - l.force(g, gd - hv).0) / (2.0 * hv);
                assert!(
                    (kr - nr).abs() <= 1e-5 * nr.abs().max(1e3),
                    "{law:?} kr {kr} {nr}"
                );
                // (+1: the paper law is quadratic in the rate, so the central difference at rate 0 is off by C kd^2 hv / g^2 ~ 0.1)
                assert!((kv - nv).abs() <= 1e-5 * nv.abs() + 1.0, "{law:?} kv {kv} {nv}");
            }
        }
    }

    /// Linearized law equals the tangent of the nonlinear law.
    #[test]
    fn linearized_is_tangent_of_nonlinear() {
        let nl = odu(ForceLaw::Nonlinear);
        let li = odu(ForceLaw::Linearized);
        let op = nl.operating_point(8000.0);
        let (_, kr, kv) = nl.magnet_law(&op).force(0.00762, 0.0);
        let (_, lr, lv) = li.magnet_law(&li.operating_point(8000.0)).force(0.00762, 0.0);
        assert!((kr - lr).abs() < 1e-6 * kr.abs() && (kv - lv).abs() < 1e-9 * kv);
    }

    /// The bank's currents are each magnet's [`MagnetLaw::current`]; its quick limit check
    /// passes a state within every limit and refers each single violation (a closed, a lost
    /// or a non-finite gap, a non-finite rate, too much current) to the detailed check.
    #[test]
    fn magnet_bank_currents_and_limit_check() {
        let lev = odu(ForceLaw::Nonlinear);
        let laws: Vec<MagnetLaw> = (0..5)
            .map(|k| lev.magnet_law(&lev.operating_point(7000.0 + 300.0 * k as f64)))
            .collect();
        let bank = MagnetBank::new(laws.clone());
        let gap = [0.0070, 0.0076, 0.0081, 0.0150, 0.0001];
        let rate = [0.01, 0.0, -0.02, 0.3, -2.0];
        let mut cur = [f64::NAN; 5];
        bank.currents(&gap, &rate, &mut cur);
        for j in 0..5 {
            assert_eq!(cur[j], laws[j].current(gap[j], rate[j]), "magnet {j}");
        }
        // The last magnet's current is cut to zero (a gap closing fast).
        assert_eq!(cur[4], 0.0);
        let (max_gap, max_current) = (lev.max_gap, lev.max_current);
        let fine = [0.0070, 0.0076, 0.0081, 0.0079, 0.0075];
        let still = [0.0; 5];
        assert!(bank.all_within_limits(&fine, &still, max_gap, max_current));
        let i_max = cur.iter().copied().fold(0.0, f64::max);
        assert!(
            i_max < max_current,
            "the cases stay below the current limit: {i_max} A"
        );
        let faults: [(usize, f64, f64); 6] = [
            (1, 0.0, 0.0),
            (2, -1e-4, 0.0),
            (3, max_gap * 1.01, 0.0),
            (0, f64::NAN, 0.0),
            (4, 0.0076, f64::INFINITY),
            // A gap opening fast: the controller asks for more current than the limit.
            (2, 0.0079, 1e3),
        ];
        for (j, g, r) in faults {
            let (mut gap, mut rate) = (fine, still);
            (gap[j], rate[j]) = (g, r);
            assert!(
                !bank.all_within_limits(&gap, &rate, max_gap, max_current),
                "magnet {j}: gap {g}, rate {r}"
            );
        }
        // Another law: always the detailed check.
        let paper = odu(ForceLaw::Paper);
        let bank = MagnetBank::new(vec![paper.magnet_law(&paper.operating_point(8000.0)); 5]);
        assert!(!bank.all_within_limits(&fine, &still, max_gap, max_current));
    }

    /// The bank's one-pass evaluation gives every magnet's own law bit for bit: gaps about the
    /// nominal one, a current cut to zero, a closed and a negative gap, non-finite inputs; with
    /// the connectors in order (the vectorised pass) and out of order (one by one), for every law.
    #[test]
    fn magnet_bank_equals_each_law_bit_for_bit() {
        let cases = [
            (0.00762, 0.0),
            (0.0070, 0.013),
            (0.0081, -0.021),
            (0.0150, 0.0),
            (0.0010, -0.5),
            (0.0, 0.0),
            (-0.001, 0.2),
            (1e-12, 0.0),
            (f64::NAN, 0.0),
            (0.0076, f64::NAN),
            (f64::INFINITY, 0.0),
        ];
        for law in [ForceLaw::Nonlinear, ForceLaw::Linearized, ForceLaw::Paper] {
            let lev = odu(law);
            // Different static shares, so the bias currents differ from magnet to magnet.
            let laws: Vec<MagnetLaw> = (0..cases.len())
                .map(|k| lev.magnet_law(&lev.operating_point(7000.0 + 150.0 * k as f64)))
                .collect();
            let bank = MagnetBank::new(laws.clone());
            let n = cases.len();
            let (r, rd): (Vec<f64>, Vec<f64>) = cases.iter().copied().unzip();
            for order in [(0..n).collect::<Vec<_>>(), (0..n).rev().collect()] {
                let (mut f, mut kr, mut kv) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                bank.forces(&order, &r, &rd, (&mut f, &mut kr, &mut kv));
                for j in 0..n {
                    let want = laws[order[j]].force(r[j], rd[j]);
                    let got = (f[j], kr[j], kv[j]);
                    let bits = |t: (f64, f64, f64)| [t.0.to_bits(), t.1.to_bits(), t.2.to_bits()];
                    assert_eq!(bits(got), bits(want), "{law:?} case {j}: {got:?} vs {want:?}");
                }
            }
            // The portable pass too (`forces` takes the AVX2 one on CPUs that have it).
            if law == ForceLaw::Nonlinear {
                let (mut f, mut kr, mut kv) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                bank.nonlinear(&r, &rd, (&mut f, &mut kr, &mut kv));
                for j in 0..n {
                    let want = laws[j].force(r[j], rd[j]);
                    assert_eq!(
                        [f[j], kr[j], kv[j]].map(f64::to_bits),
                        [want.0, want.1, want.2].map(f64::to_bits),
                        "portable pass, case {j}"
                    );
                }
            }
        }
    }
}
