//! Euler-Bernoulli beam element: cubic Hermite shape functions and consistent mass.
//!
//! Element degrees of freedom, in order: `[w_i, theta_i, w_j, theta_j]`, with `w` the
//! deflection (m, positive in the load direction, i.e. downward) and `theta = dw/dx` (rad).

/// 4 x 4 element matrix, row-major.
pub type ElementMatrix = [[f64; 4]; 4];

/// Bending stiffness matrix of an element of length `h` (m) and bending stiffness `ei` (N m^2).
pub fn stiffness(ei: f64, h: f64) -> ElementMatrix {
    let c = ei / (h * h * h);
    let (h2, l) = (h * h, h);
    [
        [12.0 * c, 6.0 * l * c, -12.0 * c, 6.0 * l * c],
        [6.0 * l * c, 4.0 * h2 * c, -6.0 * l * c, 2.0 * h2 * c],
        [-12.0 * c, -6.0 * l * c, 12.0 * c, -6.0 * l * c],
        [6.0 * l * c, 2.0 * h2 * c, -6.0 * l * c, 4.0 * h2 * c],
    ]
}

/// Consistent mass matrix of an element of length `h` (m) and mass per length `mu` (kg/m).
pub fn consistent_mass(mu: f64, h: f64) -> ElementMatrix {
    let c = mu * h / 420.0;
    let (h2, l) = (h * h, h);
    [
        [156.0 * c, 22.0 * l * c, 54.0 * c, -13.0 * l * c],
        [22.0 * l * c, 4.0 * h2 * c, 13.0 * l * c, -3.0 * h2 * c],
        [54.0 * c, 13.0 * l * c, 156.0 * c, -22.0 * l * c],
        [-13.0 * l * c, -3.0 * h2 * c, -22.0 * l * c, 4.0 * h2 * c],
    ]
}

/// Hermite shape functions at local coordinate `xi` in [0, 1] of an element of length `h`.
///
/// `w(xi) = N . [w_i, theta_i, w_j, theta_j]`. A point force `P` at `xi` enters as the
/// consistent nodal force vector `P N(xi)`.
pub fn shape(xi: f64, h: f64) -> [f64; 4] {
    let x2 = xi * xi;
    let x3 = x2 * xi;
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        h * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        h * (x3 - x2),
    ]
}

/// Derivative `dN/dx` (1/m for the w-entries, dimensionless for the theta-entries) at `xi`.
pub fn shape_slope(xi: f64, h: f64) -> [f64; 4] {
    let x2 = xi * xi;
    [
        (-6.0 * xi + 6.0 * x2) / h,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / h,
        3.0 * x2 - 2.0 * xi,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_are_symmetric() {
        let k = stiffness(3.1e9, 2.7);
        let m = consistent_mass(1253.0, 2.7);
        for i in 0..4 {
            for j in 0..4 {
                assert!((k[i][j] - k[j][i]).abs() <= 1e-12 * k[0][0].abs());
                assert!((m[i][j] - m[j][i]).abs() <= 1e-12 * m[0][0].abs());
            }
        }
    }

    /// A rigid translation carries the element's whole mass; rigid motions cost no strain energy.
    #[test]
    fn rigid_body_modes() {
        let (mu, h) = (1253.4, 2.7);
        let m = consistent_mass(mu, h);
        let k = stiffness(3.1e9, h);
        let t = [1.0, 0.0, 1.0, 0.0];
        let r = [0.0, 1.0, h, 1.0]; // rotation about node i: w = x, theta = 1
        let mass: f64 = (0..4)
            .map(|i| (0..4).map(|j| t[i] * m[i][j] * t[j]).sum::<f64>())
            .sum();
        assert!((mass - mu * h).abs() < 1e-9 * mu * h);
        for i in 0..4 {
            let kt: f64 = (0..4).map(|j| k[i][j] * t[j]).sum();
            let kr: f64 = (0..4).map(|j| k[i][j] * r[j]).sum();
            assert!(kt.abs() < 1e-9 * k[0][0] && kr.abs() < 1e-9 * k[0][0]);
        }
    }

    #[test]
    fn shape_functions_interpolate_rigid_motion_and_nodes() {
        let h = 1.7;
        for &xi in &[0.0, 0.13, 0.5, 0.77, 1.0] {
            let n = shape(xi, h);
            // partition of unity for translation, exact linear field for rotation
            assert!((n[0] + n[2] - 1.0).abs() < 1e-14);
            let lin = n[1] + n[2] * h + n[3];
            assert!((lin - xi * h).abs() < 1e-14);
            let s = shape_slope(xi, h);
            assert!((s[0] + s[2]).abs() < 1e-13);
            assert!((s[1] + s[2] * h + s[3] - 1.0).abs() < 1e-13);
        }
        assert_eq!(shape(0.0, h), [1.0, 0.0, 0.0, 0.0]);
        let n1 = shape(1.0, h);
        assert!(n1[0].abs() < 1e-15 && n1[2] == 1.0 && n1[1].abs() < 1e-15);
    }

    /// The element mass matrix is the integral of mu N^T N (Simpson-exact check at 5 points).
    #[test]
    fn consistent_mass_is_integral_of_shape_products() {
        let (mu, h) = (2.0, 1.3);
        let m = consistent_mass(mu, h);
        // Gauss-Legendre 4 points integrate degree-6 polynomials exactly.
        let g = [
            (0.069_431_844_202_973_7, 0.173_927_422_568_726_9),
            (0.330_009_478_207_571_9, 0.326_072_577_431_273_1),
            (0.669_990_521_792_428_1, 0.326_072_577_431_273_1),
            (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
        ];
        for i in 0..4 {
            for j in 0..4 {
                let v: f64 = g
                    .iter()
                    .map(|&(x, w)| {
                        let n = shape(x, h);
                        w * mu * h * n[i] * n[j]
                    })
                    .sum();
                assert!((v - m[i][j]).abs() < 1e-12, "{i}{j}: {v} vs {}", m[i][j]);
            }
        }
    }
}
