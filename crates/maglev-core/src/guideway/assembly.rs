//! One independent beam's finite-element model: Euler-Bernoulli elements over its spans,
//! pinned at every support, the consistent mass, and its modes below the cutoff.

use super::*;

/// Assemble one beam of `section` over consecutive spans `lengths`, pinned at every support, and compute
/// its modes below the cutoff.
pub(super) fn build_structure(spec: &GuidewaySpec, lengths: &[f64], section: &Section) -> Result<BeamModel> {
    let ne = spec.elements_per_span;
    let n_el = ne * lengths.len();
    let n_nodes = n_el + 1;
    let ei = section.bending_stiffness();
    let mu = section.mass_per_length();
    // Pinned supports: deflection DOF fixed at every span boundary node.
    let mut fixed = vec![false; 2 * n_nodes];
    for s in 0..=lengths.len() {
        fixed[2 * s * ne] = true;
    }
    let mut free_index = vec![None; 2 * n_nodes];
    let mut nf = 0;
    for (d, f) in fixed.iter().enumerate() {
        if !f {
            free_index[d] = Some(nf);
            nf += 1;
        }
    }
    let mut k = DMatrix::zeros(nf, nf);
    let mut m = DMatrix::zeros(nf, nf);
    let mut element_length = Vec::with_capacity(n_el);
    for (s, &l) in lengths.iter().enumerate() {
        let h = l / ne as f64;
        let ke = beam::stiffness(ei, h);
        let me = beam::consistent_mass(mu, h);
        for j in 0..ne {
            let e = s * ne + j;
            element_length.push(h);
            for a in 0..4 {
                let Some(ia) = free_index[2 * e + a] else { continue };
                for b in 0..4 {
                    let Some(ib) = free_index[2 * e + b] else { continue };
                    k[(ia, ib)] += ke[a][b];
                    m[(ia, ib)] += me[a][b];
                }
            }
        }
    }
    // Generalised eigenproblem K phi = w^2 M phi via Cholesky M = L L^T.
    let chol = m.clone().cholesky().ok_or(Problem {
        key: "guideway".into(),
        reason: "mass matrix is not positive definite".into(),
    })?;
    let l = chol.l();
    let linv = l.clone().try_inverse().ok_or(Problem {
        key: "guideway".into(),
        reason: "mass matrix is singular".into(),
    })?;
    let mut a: DMatrix<f64> = &linv * &k * linv.transpose();
    a = (&a + a.transpose()) * 0.5;
    // Bounded iterations: nalgebra's default is unbounded and never ends on extreme entries.
    let eig = nalgebra::SymmetricEigen::try_new(a, f64::EPSILON, 100 * nf + 10_000).ok_or(Problem {
        key: "guideway".into(),
        reason: "the natural frequencies could not be computed (eigenvalues did not converge): look for extreme values among the guideway.* keys".into(),
    })?;
    if !(eig.eigenvalues.iter().all(|v| v.is_finite()) && eig.eigenvectors.iter().all(|v| v.is_finite())) {
        return Err(Problem {
            key: "guideway".into(),
            reason: "the natural frequencies are not finite numbers: look for extreme values among the guideway.* keys".into(),
        });
    }
    let mut order: Vec<usize> = (0..nf).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let w_max = 2.0 * PI * spec.max_mode_frequency;
    let mut omega = Vec::new();
    let mut shapes: Vec<DVector<f64>> = Vec::new();
    let lt_inv = linv.transpose();
    for &i in &order {
        let w = eig.eigenvalues[i].max(0.0).sqrt();
        if w > w_max {
            break;
        }
        let mut phi = &lt_inv * eig.eigenvectors.column(i);
        // Deterministic sign: the largest deflection entry is positive.
        let (mut big, mut sgn) = (0.0, 1.0);
        for d in (0..n_nodes).filter_map(|n| free_index[2 * n]) {
            if phi[d].abs() > big + 1e-12 * big {
                big = phi[d].abs();
                sgn = phi[d].signum();
            }
        }
        phi *= sgn;
        omega.push(w);
        shapes.push(phi);
    }
    if omega.is_empty() {
        return Err(Problem {
            key: "guideway.max_mode_frequency".into(),
            reason: "is below the guideway's first natural frequency: no mode would be retained".into(),
        });
    }
    let nm = omega.len();
    let mut element_modes = vec![0.0; n_el * nm * 4];
    for e in 0..n_el {
        for (mi, phi) in shapes.iter().enumerate() {
            for a in 0..4 {
                element_modes[(e * 4 + a) * nm + mi] = free_index[2 * e + a].map_or(0.0, |i| phi[i]);
            }
        }
    }
    let stiffness_factor = k.clone().cholesky().ok_or(Problem {
        key: "guideway".into(),
        reason: "stiffness matrix is not positive definite".into(),
    })?;
    Ok(BeamModel {
        stiffness_factor,
        stiffness: k,
        mass: m,
        free_index,
        omega,
        element_modes,
        element_length,
    })
}
