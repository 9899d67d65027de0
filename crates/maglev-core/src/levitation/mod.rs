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

mod bank;
mod coil;
mod lanes;
mod law;

pub use bank::MagnetBank;
pub use coil::{CoilBank, CoilLaw, CoilState};
pub use law::MagnetLaw;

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

/// The electrical model of a magnet's coil.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoilModel {
    /// The coil current follows the controller's command at once (the paper's model).
    IdealCurrent,
    /// A coil of inductance `L(gap) = L_s + 2 C / gap` and resistance `R`, driven through a
    /// proportional current loop by a supply limited to `|V| <= V_max`; the current cannot
    /// reverse.
    Voltage,
}

/// Coil, current loop and supply of a magnet (used by [`CoilModel::Voltage`]).
///
/// `V = R I + d(L I)/dt`, `V = R I + k_I (I_ref - I)` saturated at `+-V_max`, `I >= 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coil {
    /// Electrical model.
    pub model: CoilModel,
    /// Leakage inductance `L_s` in series, not gap dependent (H).
    pub leakage_inductance: f64,
    /// Coil resistance `R` (ohm), fed forward by the current loop.
    pub resistance: f64,
    /// Current-loop gain `k_I` (V/A).
    pub current_gain: f64,
    /// Supply limit `V_max` (V).
    pub max_voltage: f64,
}

impl Coil {
    /// The ideal current source (the paper's model), with the other figures at their defaults.
    pub const IDEAL: Coil = Coil {
        model: CoilModel::IdealCurrent,
        leakage_inductance: 0.0,
        resistance: 1.0,
        current_gain: 360.0,
        max_voltage: 300.0,
    };

    /// Inductance `L_s + 2 C / gap` (H) of a magnet of constant `c` (N m^2/A^2) at `gap` (m).
    pub fn inductance(&self, c: f64, gap: f64) -> f64 {
        self.leakage_inductance + 2.0 * c / gap
    }
}

/// The terms of the gap controller beyond PD:
/// `I_ref(t) = [I0 + kp e + kd e_f' + ki int(e) + kv v_abs + ka a_abs](t - delay)`, with
/// `e = gap - g0`, `e_f'` the gap rate through a first-order low-pass filter of time constant
/// `rate_filter`, and `v_abs`, `a_abs` the magnet's absolute vertical velocity and acceleration,
/// positive downward (away from the guideway). All zero is the PD law.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controller {
    /// Integral gain `ki` (A/(m s)); the integrator holds while the current is at a limit.
    pub integral_gain: f64,
    /// Absolute-velocity gain `kv` (A s/m).
    pub velocity_gain: f64,
    /// Absolute-acceleration gain `ka` (A s^2/m).
    pub acceleration_gain: f64,
    /// Time constant of the gap-rate filter (s); 0: no filter.
    pub rate_filter: f64,
    /// Pure delay of the command (s).
    pub delay: f64,
}

impl Controller {
    /// Whether every term beyond PD is zero.
    pub fn is_pd(&self) -> bool {
        *self == Controller::default()
    }
}

/// Levitation parameters of a vehicle's magnets (each magnet may override them).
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
    /// The coil's electrical model.
    pub coil: Coil,
    /// The controller's terms beyond PD.
    pub controller: Controller,
}

impl Levitation {
    /// Whether the magnet is the paper's: an ideal current source under PD control, a law
    /// without internal state.
    pub fn is_pd_current_source(&self) -> bool {
        self.coil.model == CoilModel::IdealCurrent && self.controller.is_pd()
    }

    /// Check parameters, adding each problem to `c`.
    pub fn validate(&self, c: &mut Checker) {
        self.validate_electrics("levitation", c);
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

    /// Check the coil and controller figures, naming each key under `prefix`
    /// (`levitation` or `vehicle.magnets[j].levitation`).
    pub fn validate_electrics(&self, prefix: &str, c: &mut Checker) {
        let k = |f: &str| format!("{prefix}.{f}");
        let ctl = &self.controller;
        for (f, v) in [
            ("integral_gain", ctl.integral_gain),
            ("velocity_gain", ctl.velocity_gain),
            ("acceleration_gain", ctl.acceleration_gain),
            ("rate_filter", ctl.rate_filter),
            ("delay", ctl.delay),
        ] {
            c.non_negative(k(f), v);
        }
        if self.coil.model == CoilModel::Voltage {
            c.non_negative(k("leakage_inductance"), self.coil.leakage_inductance);
            c.non_negative(k("resistance"), self.coil.resistance);
            c.positive(k("current_gain"), self.coil.current_gain);
            c.positive(k("max_voltage"), self.coil.max_voltage);
        }
        if !self.is_pd_current_source() && self.force_law != ForceLaw::Nonlinear {
            let what = if self.coil.model == CoilModel::Voltage {
                format!("{prefix}.coil = \"voltage\"")
            } else {
                "the controller terms beyond PD".to_string()
            };
            c.push(
                "levitation.force_law",
                format!("must be \"nonlinear\" with {what} (the coil carries a current)"),
            );
        }
    }

    /// The supply voltage a magnet carrying `f0` (N) needs to hold its static current, when it
    /// exceeds `max_voltage`: `(R I0, V_max)` (V).
    pub fn supply_shortfall(&self, f0: f64) -> Option<(f64, f64)> {
        let need = self.coil.resistance * self.operating_point(f0).bias_current;
        (self.coil.model == CoilModel::Voltage && need > self.coil.max_voltage)
            .then_some((need, self.coil.max_voltage))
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
        MagnetLaw::new(self, op)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::kernels::Simd;
    use crate::solver::{ConnectorLaw, ConnectorLaws};

    /// The ODU levitation (scenarios/odu.toml) with force law `law`, for the unit tests.
    pub(crate) fn odu(law: ForceLaw) -> Levitation {
        Levitation {
            force_law: law,
            nominal_gap: 0.00762,
            magnet_constant: 0.002168,
            proportional_gain: 110.0 / 0.0254,
            derivative_gain: 1.5 / 0.0254,
            spread_over_length: false,
            max_gap: 0.02,
            max_current: 200.0,
            coil: Coil::IDEAL,
            controller: Controller::default(),
        }
    }

    /// The bank's vectorised pass as a kernel (compiled for AVX2 on that path).
    struct Pass<'a> {
        bank: &'a MagnetBank,
        r: &'a [f64],
        rd: &'a [f64],
        out: (&'a mut [f64], &'a mut [f64], &'a mut [f64]),
    }

    impl crate::solver::kernels::Kernel for Pass<'_> {
        type Output = ();
        #[inline(always)]
        fn run(self) {
            self.bank.nonlinear_pass(self.r, self.rd, self.out)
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
        bank.currents(0, &gap, &rate, &mut cur);
        for j in 0..5 {
            assert_eq!(cur[j], laws[j].current(gap[j], rate[j]), "magnet {j}");
        }
        // A later car's magnets alone (from magnet 3 on) have the same currents.
        let mut tail = [f64::NAN; 2];
        bank.currents(3, &gap, &rate, &mut tail);
        assert_eq!(tail[..], cur[3..]);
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
                bank.trials(&order, &r, &rd, 1e-3, (&mut f, &mut kr, &mut kv));
                for j in 0..n {
                    let want = laws[order[j]].force(r[j], rd[j]);
                    let got = (f[j], kr[j], kv[j]);
                    let bits = |t: (f64, f64, f64)| [t.0.to_bits(), t.1.to_bits(), t.2.to_bits()];
                    assert_eq!(bits(got), bits(want), "{law:?} case {j}: {got:?} vs {want:?}");
                }
            }
            // The vectorised pass compiled both ways (the time loop runs it inside `Simd::run`).
            if law == ForceLaw::Nonlinear {
                for simd in [Simd::detect(), Simd::portable()] {
                    let (mut f, mut kr, mut kv) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                    simd.run(Pass {
                        bank: &bank,
                        r: &r,
                        rd: &rd,
                        out: (&mut f, &mut kr, &mut kv),
                    });
                    for j in 0..n {
                        let want = laws[j].force(r[j], rd[j]);
                        assert_eq!(
                            [f[j], kr[j], kv[j]].map(f64::to_bits),
                            [want.0, want.1, want.2].map(f64::to_bits),
                            "{simd:?} pass, case {j}"
                        );
                    }
                }
            }
        }
    }
}
