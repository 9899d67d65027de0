//! Building a [`Model`] from a [`Scenario`]: guideway blocks, vehicle block, laws, the
//! interaction, and the static equilibrium at t = 0.

use super::{signals, Model, ModelError};
use crate::guideway::profile::GuidewayProfile;
use crate::guideway::Guideway;
use crate::interaction::{Coupling, Interaction, Laws, MagnetPoints, Surface};
use crate::levitation::{CoilBank, CoilLaw, MagnetBank};
use crate::problem::Problem;
use crate::scenario::Scenario;
use crate::solver::{BlockSpec, CoupledSystem, SpringDamper, StepError};
use crate::vehicle::{MaglevVehicle, Vehicle, VehicleMatrices, G};
use nalgebra::DMatrix;

impl Model {
    /// Build the guideway, the vehicle and the coupled system, and put it in static
    /// equilibrium at t = 0, on the surface the scenario's `guideway.profile` describes.
    pub fn new(scenario: Scenario) -> Result<Self, ModelError> {
        Self::build(scenario, None)
    }

    /// [`Model::new`] on a surface given by the caller instead of the scenario's profile (for
    /// profiles from elsewhere: a measurement pipeline, an analytic test surface).
    pub fn with_surface(scenario: Scenario, surface: Surface) -> Result<Self, ModelError> {
        Self::build(scenario, Some(surface))
    }

    fn build(scenario: Scenario, given: Option<Surface>) -> Result<Self, ModelError> {
        if let Some(p) = scenario.validate().into_iter().next() {
            return Err(p.into());
        }
        let run = scenario.run;
        let guideway = Guideway::new(scenario.guideway.clone())?;
        let surface = match given {
            Some(s) => s,
            None => surface(&scenario, &guideway)?,
        };
        let has_surface = !surface.is_flat();
        let mode_peaks = guideway.structures.iter().map(|st| st.mode_peaks()).collect();
        let mut blocks: Vec<BlockSpec> = guideway
            .structures
            .iter()
            .map(|s| BlockSpec::Modal {
                omega: s.omega.clone(),
                zeta: s.damping_ratio,
            })
            .collect();
        let vehicle_offset = guideway.n_modes();
        let mut gravity = Vec::new();
        let mut operating_points = Vec::new();
        let mut vehicle_k = None;
        let (laws, coupling) = match &scenario.vehicle {
            Vehicle::MovingForce(forces) => (Laws::Springs(Vec::new()), Coupling::Forces(forces.clone())),
            Vehicle::SprungMass(s) => {
                blocks.push(BlockSpec::Dense {
                    m: DMatrix::from_element(1, 1, s.mass),
                    c: DMatrix::zeros(1, 1),
                    k: DMatrix::zeros(1, 1),
                });
                gravity = vec![-s.mass * G];
                let spring = SpringDamper {
                    k: s.stiffness,
                    c: s.damping,
                    r_free: 0.0,
                };
                (
                    Laws::Springs(vec![spring]),
                    Coupling::Contact { dof: vehicle_offset },
                )
            }
            Vehicle::Maglev(..) | Vehicle::Train(_) => {
                let t = scenario.vehicle.train().expect("a maglev");
                let mats = t.matrices()?;
                let shares = static_shares_of(t.n_magnets(), &mats)?;
                let mut magnets = Vec::new();
                for (j, &f0) in shares.iter().enumerate() {
                    let own = t.levitation_of(j);
                    if let Some((need, max)) = own.supply_shortfall(f0) {
                        return Err(ModelError::Invalid(Problem {
                            key: magnet_levitation_key(&t, j, "max_voltage"),
                            reason: format!("{max} V cannot hold magnet {}'s static current: R I0 = {} ohm x {:.3} A = {need:.1} V; raise it or lower the resistance", j + 1, own.coil.resistance, own.operating_point(f0).bias_current),
                        }));
                    }
                    operating_points.push(own.operating_point(f0));
                    magnets.push(MagnetPoints::of_train(&t, j));
                }
                let n = t.n_magnets();
                let laws = if (0..n).all(|j| t.levitation_of(j).is_pd_current_source()) {
                    let laws = operating_points.iter().enumerate();
                    Laws::Magnets(MagnetBank::new(
                        laws.map(|(j, op)| t.levitation_of(j).magnet_law(op)).collect(),
                    ))
                } else {
                    let laws = operating_points.iter().enumerate();
                    Laws::Coils(CoilBank::new(
                        laws.map(|(j, op)| CoilLaw::new(t.levitation_of(j), op)).collect(),
                        (0..n).map(|j| vehicle_offset + j).collect(),
                    ))
                };
                gravity = mats.gravity.clone();
                // The static iteration's start over a surface (`follow_surface`) needs it.
                vehicle_k = has_surface.then(|| mats.k.clone());
                blocks.push(BlockSpec::Dense {
                    m: mats.m,
                    c: mats.c,
                    k: mats.k,
                });
                (
                    laws,
                    Coupling::Magnets {
                        magnets,
                        dof: vehicle_offset,
                        nominal_gap: t.cars[0].levitation.nominal_gap,
                    },
                )
            }
        };
        let mut system = CoupledSystem::new(blocks, laws, run.time_step, run.stride());
        // A train's magnets cross joints one after another: the Newton matrix is kept across
        // those layouts (a vehicle alone keeps today's policy, and its results bit for bit).
        system.keep_newton_matrix_across_layouts(matches!(scenario.vehicle, Vehicle::Train(_)));
        // Over a surface that is not flat the laws see its short waves: Newton is set for
        // offsets that move fast (flat runs keep their policy, and their results bit for bit).
        system.expect_fast_offsets(!surface.is_flat());
        for (i, g) in gravity.iter().enumerate() {
            system.f_ext[vehicle_offset + i] = *g;
        }
        let structure_offsets = (0..guideway.structures.len())
            .map(|s| system.block_offset(s))
            .collect();
        let interaction = Interaction::new(coupling, surface, structure_offsets);
        let max_modes = guideway.structures.iter().map(|s| s.n_modes()).max().unwrap_or(0);
        let midspan = guideway
            .spans
            .iter()
            .map(|sp| {
                let loc = guideway.locate(sp.middle()).expect("mid-span is on the guideway");
                let mut v = vec![0.0; max_modes];
                guideway.mode_values(&loc, &mut v, None);
                (loc, v)
            })
            .collect();
        let channels = signals::catalog(&scenario, guideway.spans.len(), has_surface);
        let (body_dofs, bogie_dofs) = match scenario.vehicle.train() {
            Some(t) => (
                (0..t.cars.len()).map(|c| t.body_dof(c)).collect(),
                (0..t.cars.len())
                    .flat_map(|c| (0..t.cars[c].vehicle.bogies.len()).map(move |b| (c, b)))
                    .map(|(c, b)| t.bogie_dof(c, b))
                    .collect(),
            ),
            None => (vec![0], Vec::new()),
        };
        let mut model = Self {
            scenario,
            guideway,
            operating_points,
            system,
            interaction,
            vehicle_offset,
            midspan,
            mode_peaks,
            groups: signals::groups(&channels),
            channels,
            body_dofs,
            bogie_dofs,
            rows_written: 0,
            derived: std::cell::OnceCell::new(),
        };
        let motion = &model.scenario.motion;
        model
            .interaction
            .prepare(0.0, motion, &model.guideway, &mut model.system);
        if let Some(k) = vehicle_k {
            let x0 = motion.position(0.0);
            let h: Vec<f64> = (0..model.interaction.magnets().len())
                .map(|j| model.interaction.surface_under_magnet(j, x0))
                .collect();
            if let Some(u) = follow_surface(&k, &h) {
                let vo = model.vehicle_offset;
                model.system.state.x[vo..vo + u.len()].copy_from_slice(&u);
            }
        }
        model.system.solve_static().map_err(ModelError::Equilibrium)?;
        if let Some(t) = model.scenario.vehicle.train() {
            let heaves: Vec<(usize, f64)> = (0..t.cars.len())
                .map(|c| (model.body_dofs[c], t.cars[c].vehicle.body.initial_heave))
                .filter(|&(_, h)| h != 0.0)
                .collect();
            for &(d, h) in &heaves {
                model.system.state.x[model.vehicle_offset + d] += h;
            }
            if !heaves.is_empty() {
                model.system.set_accelerations_from_equilibrium();
            }
        }
        // Extreme values (a mass of 1e-300 kg) can leave round-off accelerations that overflow:
        // the first recorded row must be finite like every other.
        let mut row = vec![0.0; model.channels.len()];
        model.write_row(&mut row);
        if !row.iter().all(|v| v.is_finite()) {
            return Err(ModelError::Equilibrium(StepError::NonFinite { time: 0.0 }));
        }
        Ok(model)
    }
}

/// The key of field `field` of the levitation that governs train magnet `j`: its own
/// (`vehicle.magnets[k].levitation.*`), its car's, or the scenario's.
fn magnet_levitation_key(t: &crate::vehicle::Train, j: usize, field: &str) -> String {
    let (c, l) = t.magnet_car(j);
    let car = t.key_prefix(c);
    match t.cars[c].vehicle.magnets[l].levitation {
        Some(_) => format!("{car}vehicle.magnets[{l}].levitation.{field}"),
        None => format!("{car}levitation.{field}"),
    }
}

/// Vehicle displacements (m, rad) with every magnet at the surface elevation `h` under it
/// (`u_m = h`, so every gap is nominal on the rigid guideway) and the other DOFs in elastic
/// balance with them (`u_r = -K_rr^-1 K_rm h`; a uniform `h` moves the vehicle rigidly): where
/// the static equilibrium's Newton iteration starts on a surface that is not flat, so that it
/// begins at the nominal gaps however high or low the surface is there. `None` when `K_rr` is
/// singular (then the iteration starts at rest, as on a flat surface).
pub(crate) fn follow_surface(k: &DMatrix<f64>, h: &[f64]) -> Option<Vec<f64>> {
    let (nm, n) = (h.len(), k.nrows());
    let hm = nalgebra::DVector::from_column_slice(h);
    let rhs = -(k.view((nm, 0), (n - nm, nm)) * &hm);
    let ur = k.view((nm, nm), (n - nm, n - nm)).into_owned().lu().solve(&rhs)?;
    Some(h.iter().copied().chain(ur.iter().copied()).collect())
}

/// How far beyond the vehicle's path the surface profile is built (m): the profile covers the
/// guideway and the approaches the load points travel, with this margin either side.
pub const PROFILE_MARGIN: f64 = 10.0;

/// The route range the surface must cover: the whole guideway and every position a load point
/// takes during the run, with [`PROFILE_MARGIN`] either side (m).
pub fn profile_range(scenario: &Scenario) -> (f64, f64) {
    let end: f64 = scenario.guideway.spans.iter().sum();
    // The reference point itself is covered too (no load point: the range is empty).
    let (rear, front) = crate::interaction::load_offset_range(&scenario.vehicle);
    let (rear, front) = (rear.min(0.0), front.max(0.0));
    let m = &scenario.motion;
    let (x0, x1) = (m.position(0.0), m.position(scenario.run.duration));
    (
        (x0 + rear).min(0.0) - PROFILE_MARGIN,
        (x1 + front).max(end) + PROFILE_MARGIN,
    )
}

/// The levitation surface of `scenario`: flat, or its guideway profile built over
/// [`profile_range`].
fn surface(scenario: &Scenario, guideway: &Guideway) -> Result<Surface, ModelError> {
    let spec = &scenario.guideway.profile;
    if spec.is_flat() {
        return Ok(Surface::Flat);
    }
    let spans: Vec<f64> = guideway.spans.iter().map(|s| s.length).collect();
    let p = GuidewayProfile::build(spec, &spans, profile_range(scenario))?;
    Ok(if p.is_flat() {
        Surface::Flat
    } else {
        Surface::Profile(Box::new(p))
    })
}

/// Static force each magnet must carry for all magnets to sit at the same height (nominal gap
/// on a rigid, flat guideway): magnet DOFs held, the rest of the vehicle in equilibrium.
pub fn static_shares(v: &MaglevVehicle, mats: &VehicleMatrices) -> Result<Vec<f64>, ModelError> {
    static_shares_of(v.magnets.len(), mats)
}

/// [`static_shares`] of a multibody model whose first `nm` DOFs are its magnets (a train).
pub fn static_shares_of(nm: usize, mats: &VehicleMatrices) -> Result<Vec<f64>, ModelError> {
    let n = mats.k.nrows();
    let nr = n - nm;
    let krr = mats.k.view((nm, nm), (nr, nr)).into_owned();
    let gr = nalgebra::DVector::from_iterator(nr, mats.gravity[nm..].iter().copied());
    let ur = krr.lu().solve(&gr).ok_or_else(|| Problem {
        key: "vehicle".into(),
        reason: "the bogies and body are not held by the magnets and springs (singular stiffness): check that every bogie carries magnets that are not all on one line and that the springs support the body".into(),
    })?;
    let kmr = mats.k.view((0, nm), (nm, nr));
    // Magnet rows of K u = gravity + F with u_magnets = 0: F_m = K_mr u_r - gravity_m.
    let shares: Vec<f64> = (0..nm).map(|j| (kmr.row(j) * &ur)[0] - mats.gravity[j]).collect();
    for (j, &s) in shares.iter().enumerate() {
        if s.is_nan() || s <= 0.0 {
            return Err(ModelError::Invalid(Problem {
                key: format!("vehicle.magnets[{j}]"),
                reason: format!("would have to push the vehicle away from the guideway (static share {s:.1} N): move it or the springs"),
            }));
        }
    }
    Ok(shares)
}
