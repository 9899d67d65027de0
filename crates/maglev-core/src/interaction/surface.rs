//! The levitation surface: the elevation of the rail underside that the magnets are attracted
//! to (or of the running surface that a contact follows), as a function of route position.
//!
//! Elevations are in m, positive upward, measured from the nominal (flat, undeflected)
//! surface; slopes are `d elevation / dx` (-). The surface covers the whole route, approaches
//! included. A magnet hangs below the surface, so a higher surface opens its gap.

/// Which levitation rail a point is under.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rail {
    /// The left rail (lateral offset `y > 0`).
    Left,
    /// The right rail (`y < 0`).
    Right,
    /// On the centre line (`y = 0`): the mean of both rails.
    Centre,
}

impl Rail {
    /// The rail under a point at lateral offset `y` (m, positive left).
    pub fn of_lateral_offset(y: f64) -> Self {
        if y > 0.0 {
            Rail::Left
        } else if y < 0.0 {
            Rail::Right
        } else {
            Rail::Centre
        }
    }
}

/// A surface profile: elevation and slope at any route position, on either rail.
pub trait SurfaceProfile: std::fmt::Debug + Send + Sync {
    /// `(elevation (m, up), slope (-))` of `rail` at route position `x` (m).
    fn at(&self, rail: Rail, x: f64) -> (f64, f64);

    /// [`SurfaceProfile::at`] of `rail` at `x_refs[k] + offsets[i]` into
    /// `out[k * offsets.len() + i]`, for every `k` and `i`: the points of a vehicle (`offsets`)
    /// with its reference point at several positions (`x_refs`). A profile can look its parts
    /// up once for all of them.
    fn sample(&self, rail: Rail, x_refs: &[f64], offsets: &[f64], out: &mut [(f64, f64)]) {
        each_point(x_refs, offsets, out, |o, x| *o = self.at(rail, x));
    }
}

/// `f(out[k * offsets.len() + i], x_refs[k] + offsets[i])` for every `k` and `i`: the layout of
/// [`SurfaceProfile::sample`]'s output.
pub(crate) fn each_point(
    x_refs: &[f64],
    offsets: &[f64],
    out: &mut [(f64, f64)],
    mut f: impl FnMut(&mut (f64, f64), f64),
) {
    for (&x_ref, row) in x_refs.iter().zip(out.chunks_exact_mut(offsets.len().max(1))) {
        for (o, &dx) in row.iter_mut().zip(offsets) {
            f(o, x_ref + dx);
        }
    }
}

/// The surface the interaction evaluates: flat (nothing to evaluate), the guideway's built
/// profile (called directly, so it inlines), or any other profile.
#[derive(Debug, Default)]
pub enum Surface {
    /// The perfectly flat surface: gaps and rates get no offset at all.
    #[default]
    Flat,
    /// The guideway's profile ([`crate::guideway::profile::GuidewayProfile`]).
    Profile(Box<crate::guideway::profile::GuidewayProfile>),
    /// A profile from elsewhere.
    Custom(Box<dyn SurfaceProfile>),
}

impl Surface {
    /// Whether the surface is flat.
    pub fn is_flat(&self) -> bool {
        matches!(self, Surface::Flat)
    }
    /// `(elevation (m, up), slope (-))` of `rail` at `x` (m).
    #[inline(always)]
    pub fn at(&self, rail: Rail, x: f64) -> (f64, f64) {
        match self {
            Surface::Flat => (0.0, 0.0),
            Surface::Profile(p) => p.at(rail, x),
            Surface::Custom(p) => p.at(rail, x),
        }
    }
    /// [`SurfaceProfile::sample`]: `rail` at `x_refs[k] + offsets[i]` into
    /// `out[k * offsets.len() + i]`.
    pub fn sample(&self, rail: Rail, x_refs: &[f64], offsets: &[f64], out: &mut [(f64, f64)]) {
        match self {
            Surface::Flat => out.iter_mut().for_each(|o| *o = (0.0, 0.0)),
            Surface::Profile(p) => p.sample(rail, x_refs, offsets, out),
            Surface::Custom(p) => p.sample(rail, x_refs, offsets, out),
        }
    }
}

/// The perfectly flat surface of the seed paper: elevation and slope zero everywhere.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Flat;

impl SurfaceProfile for Flat {
    fn at(&self, _rail: Rail, _x: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
}
