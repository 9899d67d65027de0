//! Unit tests of the solver: Newmark on closed forms, connectors against assembled systems,
//! the in-place rewrite and the AVX2 path against their plain versions, laws with state.

use super::kernels::Simd;
use super::*;
use nalgebra::{DMatrix, DVector};

/// Undamped SDOF in free vibration: Newmark's period elongation matches the closed form
/// `T_num / T = omega dt / (2 atan(omega dt / 2))` (trapezoidal rule) and energy is conserved.
#[test]
fn sdof_free_vibration_period_and_energy() {
    let w = 2.0 * std::f64::consts::PI * 5.0;
    let dt = 0.004;
    let mut sys = CoupledSystem::new(
        vec![BlockSpec::Modal {
            omega: vec![w],
            zeta: 0.0,
        }],
        Vec::<SpringDamper>::new(),
        dt,
        1,
    );
    sys.state.x[0] = 1.0;
    sys.state.a[0] = -w * w;
    let mut crossings = Vec::new();
    let mut prev = 1.0;
    for _ in 0..5000 {
        sys.step().unwrap();
        let x = sys.state.x[0];
        let e = 0.5 * sys.state.v[0].powi(2) + 0.5 * w * w * x * x;
        assert!((e - 0.5 * w * w).abs() < 1e-9 * w * w);
        if prev > 0.0 && x <= 0.0 {
            let tc = sys.time() - dt * x / (x - prev);
            crossings.push(tc);
        }
        prev = x;
    }
    let period = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
    let wd = w * dt;
    let expected = 2.0 * std::f64::consts::PI / w * wd / (2.0 * (wd / 2.0).atan());
    assert!((period / expected - 1.0).abs() < 1e-5, "{period} vs {expected}");
}

/// Two unit masses joined by a linear spring connector behave like the same system
/// assembled as one dense block.
#[test]
fn connector_equals_assembled_spring() {
    let (k, c, dt) = (400.0, 3.0, 0.01);
    let blocks = vec![
        BlockSpec::Modal {
            omega: vec![10.0],
            zeta: 0.05,
        },
        BlockSpec::Modal {
            omega: vec![0.0],
            zeta: 0.0,
        },
    ];
    let law: Vec<Box<dyn ConnectorLaw>> = vec![Box::new(SpringDamper { k, c, r_free: 0.0 })];
    let mut a = CoupledSystem::new(blocks, law, dt, 1);
    let m = DMatrix::identity(2, 2);
    let kk = DMatrix::from_row_slice(2, 2, &[100.0 + k, -k, -k, k]);
    let cc = DMatrix::from_row_slice(2, 2, &[1.0 + c, -c, -c, c]);
    let mut b = CoupledSystem::new(
        vec![BlockSpec::Dense { m, c: cc, k: kk }],
        Vec::<Box<dyn ConnectorLaw>>::new(),
        dt,
        1,
    );
    for s in [&mut a, &mut b] {
        s.state.x[0] = 0.01;
        s.f_ext[1] = 2.0;
    }
    a.edit_connectors().begin(0.0, 0);
    a.edit_connectors().term(1, 1.0);
    a.edit_connectors().term(0, -1.0);
    assert_eq!(
        a.connectors().terms_of(VALUE, 0).collect::<Vec<_>>(),
        vec![(1, 1.0), (0, -1.0)]
    );
    a.set_accelerations_from_equilibrium();
    b.set_accelerations_from_equilibrium();
    for _ in 0..300 {
        a.step().unwrap();
        b.step().unwrap();
    }
    for i in 0..2 {
        assert!(
            (a.state.x[i] - b.state.x[i]).abs() < 1e-12,
            "{} {}",
            a.state.x[i],
            b.state.x[i]
        );
    }
    assert!(a.last_iterations() <= 1);
}

/// Coefficients rewritten in place (`own_runs_mut`) step exactly as connectors rebuilt
/// every step: a mass on a spring riding over three modes whose coefficients change with
/// time, as a moving vehicle's do.
#[test]
fn rewritten_connectors_equal_rebuilt_ones() {
    let blocks = || {
        vec![
            BlockSpec::Modal {
                omega: vec![8.0, 30.0, 70.0],
                zeta: 0.02,
            },
            BlockSpec::Dense {
                m: DMatrix::from_element(1, 1, 2.0),
                c: DMatrix::zeros(1, 1),
                k: DMatrix::zeros(1, 1),
            },
        ]
    };
    let law = || -> Vec<Box<dyn ConnectorLaw>> {
        vec![Box::new(SpringDamper {
            k: 900.0,
            c: 4.0,
            r_free: 0.0,
        })]
    };
    let coefs = |t: f64| {
        let x = 0.3 + 2.0 * t;
        (
            [1.0, 2.0, 3.0].map(|m: f64| (m * x).sin()),
            [1.0, 2.0, 3.0].map(|m: f64| 2.0 * m * (m * x).cos()),
        )
    };
    let (mut a, mut b) = (
        CoupledSystem::new(blocks(), law(), 0.002, 1),
        CoupledSystem::new(blocks(), law(), 0.002, 1),
    );
    // A third copy with a zero rate term on the mass takes the general (not `Simple`) path.
    let mut g = CoupledSystem::new(blocks(), law(), 0.002, 1);
    for s in [&mut a, &mut b, &mut g] {
        s.f_ext[3] = -19.6;
    }
    for step in 0..400 {
        let (val, rate) = coefs((step + 1) as f64 * 0.002);
        a.edit_connectors().clear();
        a.edit_connectors().begin(0.0, 0);
        a.edit_connectors().term(3, 1.0);
        a.edit_connectors().terms(0, 1.0, &val);
        a.edit_connectors().rate_terms(0, 1.0, &rate);
        if step == 0 {
            b.edit_connectors().begin(0.0, 0);
            b.edit_connectors().term(3, 1.0);
            b.edit_connectors().terms(0, 1.0, &val);
            b.edit_connectors().rate_terms(0, 1.0, &rate);
        } else {
            let mut e = b.edit_connectors();
            let (v, r) = e.own_runs_mut(0, 0, 3).expect("own runs");
            v.copy_from_slice(&val);
            r.copy_from_slice(&rate);
        }
        g.edit_connectors().clear();
        g.edit_connectors().begin(0.0, 0);
        g.edit_connectors().term(3, 1.0);
        g.edit_connectors().terms(0, 1.0, &val);
        g.edit_connectors().rate_terms(0, 1.0, &rate);
        g.edit_connectors().rate_terms(3, 0.0, &[1.0]);
        a.step().unwrap();
        b.step().unwrap();
        g.step().unwrap();
    }
    assert!(a.simple_layout() && !g.simple_layout());
    assert_eq!(a.state, b.state);
    assert_eq!(a.state, g.state);
    assert!(a.state.x[3].abs() > 1e-3, "the mass moved: {}", a.state.x[3]);
    assert!(b.edit_connectors().own_runs_mut(0, 1, 2).is_none());
    assert!(b.edit_connectors().own_runs_mut(1, 0, 3).is_none());
}

/// A cubic spring, `k r + k3 r^3`, for a nonlinear connector.
struct Cubic {
    k: f64,
    k3: f64,
}

impl ConnectorLaw for Cubic {
    fn force(&self, r: f64, rdot: f64) -> (f64, f64, f64) {
        (
            self.k * r + self.k3 * r * r * r + 3.0 * rdot,
            self.k + 3.0 * self.k3 * r * r,
            3.0,
        )
    }
}

/// The step compiled for AVX2 and the portable one give the same state bit for bit, on a
/// modal block and a coupled dense block joined by three nonlinear connectors with moving
/// coefficients (all the kernels of a step).
#[test]
fn avx2_step_equals_portable_step_bit_for_bit() {
    #[cfg(target_arch = "x86_64")]
    if !std::arch::is_x86_feature_detected!("avx2") {
        eprintln!("no AVX2 on this CPU: both calls take the portable path");
    }
    let make = || {
        let m = DMatrix::from_diagonal(&DVector::from_vec(vec![3.0, 2.0, 1.5, 1.0, 0.8]));
        let mut k = DMatrix::from_diagonal(&DVector::from_vec(vec![400.0, 900.0, 700.0, 500.0, 600.0]));
        for (i, j) in [(0, 1), (1, 2), (2, 3), (3, 4), (0, 4)] {
            k[(i, j)] -= 150.0;
            k[(j, i)] -= 150.0;
            k[(i, i)] += 150.0;
            k[(j, j)] += 150.0;
        }
        let c = &k * 0.004;
        let omega: Vec<f64> = (1..=11).map(|i| 9.0 * i as f64).collect();
        let blocks = vec![
            BlockSpec::Modal { omega, zeta: 0.02 },
            BlockSpec::Dense { m, c, k },
        ];
        let laws: Vec<Cubic> = (0..3)
            .map(|j| Cubic {
                k: 2e3 + 500.0 * j as f64,
                k3: 4e6,
            })
            .collect();
        let mut s = CoupledSystem::new(blocks, laws, 0.001, 1);
        s.f_ext[11] = -30.0;
        s.f_ext[14] = 12.0;
        s
    };
    let (mut a, mut b) = (make(), make());
    for step in 0..600 {
        let t = (step + 1) as f64 * 0.001;
        for s in [&mut a, &mut b] {
            s.edit_connectors().clear();
            for j in 0..3 {
                let x = 0.4 * j as f64 + 3.0 * t;
                let val: Vec<f64> = (1..=11).map(|m| (m as f64 * x).sin()).collect();
                let rate: Vec<f64> = (1..=11).map(|m| 3.0 * m as f64 * (m as f64 * x).cos()).collect();
                s.edit_connectors().begin(0.0, j);
                s.edit_connectors().term(11 + j, 1.0);
                s.edit_connectors().terms(0, 1.0, &val);
                s.edit_connectors().rate_terms(0, 1.0, &rate);
            }
        }
        Simd::detect().run(StepOf(&mut a)).unwrap();
        Simd::portable().run(StepOf(&mut b)).unwrap();
    }
    assert!(a.state.x[11].abs() > 1e-3, "the vehicle moved: {}", a.state.x[11]);
    let bits = |s: &CoupledSystem<Vec<Cubic>>| {
        let st = &s.state;
        [&st.x[..], &st.v[..], &st.a[..], s.lambda()]
            .map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
    };
    assert_eq!(bits(&a), bits(&b));
}

/// One step of a system as a kernel (compiled for AVX2 on that path).
struct StepOf<'a, L>(&'a mut CoupledSystem<L>);

impl<L: ConnectorLaws> super::kernels::Kernel for StepOf<'_, L> {
    type Output = Result<(), StepError>;
    #[inline(always)]
    fn run(self) -> Self::Output {
        self.0.step()
    }
}

/// An inactive block synced later equals one stepped every step.
#[test]
fn lazy_free_vibration_is_exact() {
    let spec = vec![BlockSpec::Modal {
        omega: vec![30.0, 70.0],
        zeta: 0.02,
    }];
    let mut a = CoupledSystem::new(spec.clone(), Vec::<SpringDamper>::new(), 0.001, 4);
    let mut b = CoupledSystem::new(spec, Vec::<SpringDamper>::new(), 0.001, 4);
    for s in [&mut a, &mut b] {
        s.state.x = vec![1e-3, -2e-3];
        s.state.v = vec![0.1, 0.0];
        s.set_accelerations_from_equilibrium();
    }
    b.set_active(0, false);
    for i in 0..103 {
        a.step().unwrap();
        b.step().unwrap();
        if i % 10 == 3 {
            b.sync();
        }
    }
    b.sync();
    for i in 0..2 {
        assert!((a.state.x[i] - b.state.x[i]).abs() < 1e-15);
        assert!((a.state.v[i] - b.state.v[i]).abs() < 1e-13);
    }
}

/// A spring whose force follows its connector's coordinate through a first-order low-pass
/// filter, `tau y' + y = r`, `lambda = k y + k3 y^3`: a law with one internal state, integrated
/// by the trapezoidal rule over each step. Each law keeps `[y, r]` of the last committed step.
#[derive(Debug, Clone)]
struct FilteredSprings {
    k: f64,
    k3: f64,
    tau: f64,
    /// Committed `[y, r]` of every law.
    state: Vec<[f64; 2]>,
    /// Calls of `commit` (to check that a failed step commits nothing) and of `trial`.
    commits: usize,
    trials: std::cell::Cell<usize>,
}

impl FilteredSprings {
    fn new(k: f64, k3: f64, tau: f64, n: usize) -> Self {
        Self {
            k,
            k3,
            tau,
            state: vec![[0.0; 2]; n],
            commits: 0,
            trials: std::cell::Cell::new(0),
        }
    }
    /// Trapezoidal rule: `y1 (1 + h) = y0 (1 - h) + h (r0 + r1)`, `h = dt / (2 tau)`.
    fn filtered(&self, k: usize, r: f64, dt: f64) -> (f64, f64) {
        let h = dt / (2.0 * self.tau);
        let [y0, r0] = self.state[k];
        ((y0 * (1.0 - h) + h * (r0 + r)) / (1.0 + h), h / (1.0 + h))
    }
    fn spring(&self, y: f64) -> (f64, f64) {
        (self.k * y + self.k3 * y * y * y, self.k + 3.0 * self.k3 * y * y)
    }
}

impl ConnectorLaws for FilteredSprings {
    fn force(&self, k: usize, _r: f64, _rdot: f64) -> Force {
        (self.spring(self.state[k][0]).0, 0.0, 0.0)
    }
    fn steady(&self, _k: usize, r: f64, _rdot: f64) -> Force {
        let (f, df) = self.spring(r);
        (f, df, 0.0)
    }
    fn trial(&self, k: usize, r: f64, _rdot: f64, dt: f64) -> Force {
        self.trials.set(self.trials.get() + 1);
        let (y, dy) = self.filtered(k, r, dt);
        let (f, df) = self.spring(y);
        (f, df * dy, 0.0)
    }
    fn has_state(&self) -> bool {
        true
    }
    fn commit(&mut self, law: &[usize], r: &[f64], _rdot: &[f64], dt: f64) {
        self.commits += 1;
        for (&k, &r) in law.iter().zip(r) {
            let (y, _) = self.filtered(k, r, dt);
            self.state[k] = [y, r];
        }
    }
    fn settle(&mut self, law: &[usize], r: &[f64], _rdot: &[f64]) {
        for (&k, &r) in law.iter().zip(r) {
            self.state[k] = [r, r];
        }
    }
}

/// A heavy body moving at constant speed `v` drives a filtered spring with the ramp `r = v t`:
/// the force follows the closed-form response `lambda = k v (t - tau (1 - e^{-t / tau}))`, with
/// the trapezoidal rule's second-order error (halving the step divides it by four).
#[test]
fn stateful_law_follows_the_closed_form_ramp_response() {
    let (k, tau, v) = (1e3, 0.05, 1.0);
    let error = |dt: f64| {
        let mut sys = CoupledSystem::new(
            vec![BlockSpec::Dense {
                m: DMatrix::from_element(1, 1, 1e15),
                c: DMatrix::zeros(1, 1),
                k: DMatrix::zeros(1, 1),
            }],
            FilteredSprings::new(k, 0.0, tau, 1),
            dt,
            1,
        );
        sys.state.v[0] = v;
        sys.edit_connectors().begin(0.0, 0);
        sys.edit_connectors().term(0, 1.0);
        sys.set_accelerations_from_equilibrium();
        let mut worst = 0.0f64;
        let steps = (0.3 / dt).round() as usize;
        for _ in 0..steps {
            sys.step().unwrap();
            let t = sys.time();
            let exact = k * v * (t - tau * (1.0 - (-t / tau).exp()));
            worst = worst.max((sys.lambda()[0] - exact).abs() / (k * v * 0.3));
        }
        assert_eq!(sys.laws().commits, steps, "one commit per accepted step");
        worst
    };
    let (e1, e2) = (error(2e-3), error(1e-3));
    println!("relative force error {e1:.3e} (dt 2 ms), {e2:.3e} (1 ms)");
    assert!(e2 < 1e-4, "{e2}");
    let order = (e1 / e2).log2();
    assert!((order - 2.0).abs() < 0.1, "observed order {order}");
}

#[allow(clippy::too_many_arguments)]
/// Fourth-order Runge-Kutta integration of `m x'' = -(k y + k3 y^3)`, `tau y' = x - y` from
/// `(x0, 0, y0 = x0)`, sampled every `every` of its steps `h`: the reference for the coupled
/// response (an independent method).
fn rk4_filtered_oscillator(
    m: f64,
    k: f64,
    k3: f64,
    tau: f64,
    x0: f64,
    h: f64,
    n: usize,
    every: usize,
) -> Vec<f64> {
    let f = |s: [f64; 3]| [s[1], -(k * s[2] + k3 * s[2].powi(3)) / m, (s[0] - s[2]) / tau];
    let mut s = [x0, 0.0, x0];
    let mut out = vec![s[0]];
    for i in 1..=n * every {
        let add = |a: [f64; 3], b: [f64; 3], c: f64| [a[0] + c * b[0], a[1] + c * b[1], a[2] + c * b[2]];
        let k1 = f(s);
        let k2 = f(add(s, k1, h / 2.0));
        let k3_ = f(add(s, k2, h / 2.0));
        let k4 = f(add(s, k3_, h));
        for j in 0..3 {
            s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3_[j] + k4[j]);
        }
        if i % every == 0 {
            out.push(s[0]);
        }
    }
    out
}

/// A mass on a nonlinear filtered spring, released from its static equilibrium under a load
/// that is then removed: the coupled response (Newton with several trials per step, each from
/// the committed state) matches an independent fourth-order integration, and the
/// error falls with the square of the step.
#[test]
fn stateful_law_couples_like_an_independent_integration() {
    let (m, k, k3, tau) = (2.0, 200.0, 4e6, 0.03);
    let load = 1.0;
    let run = |dt: f64| {
        let mut sys = CoupledSystem::new(
            vec![BlockSpec::Dense {
                m: DMatrix::from_element(1, 1, m),
                c: DMatrix::zeros(1, 1),
                k: DMatrix::zeros(1, 1),
            }],
            FilteredSprings::new(k, k3, tau, 1),
            dt,
            1,
        );
        sys.f_ext[0] = -load;
        sys.edit_connectors().begin(0.0, 0);
        sys.edit_connectors().term(0, 1.0);
        sys.solve_static().unwrap();
        let x0 = sys.state.x[0];
        assert_eq!(sys.laws().state[0], [x0, x0], "settled at the static solution");
        sys.f_ext[0] = 0.0;
        sys.set_accelerations_from_equilibrium();
        let steps = (1.0 / dt).round() as usize;
        let mut xs = vec![x0];
        let trials_before = sys.laws().trials.get();
        for _ in 0..steps {
            sys.step().unwrap();
            xs.push(sys.state.x[0]);
        }
        let trials = sys.laws().trials.get() - trials_before;
        (x0, xs, trials as f64 / steps as f64)
    };
    let (x0, coarse, iters) = run(5e-4);
    let (_, fine, _) = run(2.5e-4);
    assert!(x0 < -1e-3, "the load deflects the spring: {x0}");
    // Newton evaluates the law at more than one trial point per step, each from the same
    // committed state.
    assert!(iters > 1.5, "trials per step: {iters}");
    let reference = rk4_filtered_oscillator(m, k, k3, tau, x0, 1e-5, 1000, 100);
    let err = |xs: &[f64], every: usize| {
        reference
            .iter()
            .enumerate()
            .map(|(i, r)| (xs[i * every] - r).abs())
            .fold(0.0, f64::max)
            / x0.abs()
    };
    let (e1, e2) = (err(&coarse, 2), err(&fine, 4));
    println!("relative error {e1:.3e} (0.5 ms), {e2:.3e} (0.25 ms), {iters:.2} trials per step");
    assert!(e1 < 1e-2, "{e1}");
    let order = (e1 / e2).log2();
    assert!(order > 1.8 && order < 2.2, "observed order {order}");
}

/// A step that fails (a NaN load) commits nothing: the laws' state, the accepted forces and the
/// system's state are those of the last accepted step, and the step taken again gives exactly
/// what a system that never failed gives.
#[test]
fn failed_step_leaves_the_committed_state() {
    let make = || {
        let mut sys = CoupledSystem::new(
            vec![BlockSpec::Dense {
                m: DMatrix::from_element(1, 1, 2.0),
                c: DMatrix::zeros(1, 1),
                k: DMatrix::zeros(1, 1),
            }],
            FilteredSprings::new(200.0, 4e6, 0.03, 1),
            1e-3,
            1,
        );
        sys.f_ext[0] = -1.0;
        sys.edit_connectors().begin(0.0, 0);
        sys.edit_connectors().term(0, 1.0);
        sys.solve_static().unwrap();
        sys.f_ext[0] = 0.0;
        sys.set_accelerations_from_equilibrium();
        sys
    };
    let (mut a, mut b) = (make(), make());
    for _ in 0..50 {
        a.step().unwrap();
        b.step().unwrap();
    }
    let laws = a.laws().state.clone();
    let (state, lambda, commits) = (a.state.clone(), a.lambda().to_vec(), a.laws().commits);
    a.f_ext[0] = f64::NAN;
    assert!(matches!(a.step(), Err(StepError::NonFinite { .. })));
    assert_eq!(a.laws().state, laws);
    assert_eq!(a.laws().commits, commits);
    assert_eq!((&a.state, a.lambda()), (&state, &lambda[..]));
    assert_eq!(a.steps(), b.steps());
    a.f_ext[0] = 0.0;
    for _ in 0..50 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_eq!(a.state, b.state);
    assert_eq!(a.laws().state, b.laws().state);
}
