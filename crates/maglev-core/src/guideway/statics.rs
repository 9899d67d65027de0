//! Static solutions of the guideway under point loads on the full finite-element stiffness (no
//! modal truncation): the reference of the dynamic amplification factors and of the tests.

use super::{beam, Guideway, Location};
use nalgebra::DVector;

/// Static nodal solution on the free DOFs of every structure.
#[derive(Debug, Clone)]
pub struct StaticSolution {
    /// Free-DOF displacements per structure.
    pub dofs: Vec<DVector<f64>>,
}

impl Guideway {
    /// Static deflection (m, downward) under point forces `(x, P)` (m, N downward), solved on
    /// the full finite-element stiffness (no modal truncation).
    pub fn static_solution(&self, loads: &[(f64, f64)]) -> StaticSolution {
        let mut nodal: Vec<DVector<f64>> = self
            .structures
            .iter()
            .map(|s| DVector::zeros(s.stiffness.nrows()))
            .collect();
        for &(x, p) in loads {
            if let Some(loc) = self.locate(x) {
                let st = &self.structures[loc.structure];
                let n = beam::shape(loc.xi, loc.h);
                for (a, na) in n.iter().enumerate() {
                    if let Some(i) = st.free_index[2 * loc.element + a] {
                        nodal[loc.structure][i] += p * na;
                    }
                }
            }
        }
        let dofs = self
            .structures
            .iter()
            .zip(nodal)
            .map(|(st, f)| {
                if f.iter().all(|v| *v == 0.0) {
                    return f;
                }
                st.stiffness_factor.solve(&f)
            })
            .collect();
        StaticSolution { dofs }
    }

    /// Deflection (m, downward) at `x` of a static solution.
    pub fn static_deflection_at(&self, sol: &StaticSolution, x: f64) -> f64 {
        let mut w = [0.0];
        if let Some(loc) = self.locate(x) {
            self.add_static_deflections_at(std::slice::from_ref(sol), &loc, 1.0, &mut w);
        }
        w[0]
    }

    /// Add `scale` times the deflection (m) at `loc` of every solution `sols[b]` to `out[b]`:
    /// the point's shape functions and DOFs found once for all of them.
    pub fn add_static_deflections_at(
        &self,
        sols: &[StaticSolution],
        loc: &Location,
        scale: f64,
        out: &mut [f64],
    ) {
        let st = &self.structures[loc.structure];
        let n = beam::shape(loc.xi, loc.h);
        let dofs = [0, 1, 2, 3].map(|a| st.free_index[2 * loc.element + a]);
        for (o, sol) in out.iter_mut().zip(sols) {
            let d = &sol.dofs[loc.structure];
            let w: f64 = (0..4).map(|a| dofs[a].map_or(0.0, |i| n[a] * d[i])).sum();
            *o += scale * w;
        }
    }
}
