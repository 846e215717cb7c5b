//! The inter-bubble proximity force of the paper's eq. 2: a cubic in w = r / r0 with
//! f(r0) = 0, f(1.5 r0) = 0, f'(0) = 0 and f'(r0) = -k0, zero beyond 1.5 r0, where the stable
//! distance r0 = r_i + r_j is the sum of the two radii.
//!
//! Solving eq. 2b gives f(r) = k0 r0 (1.25 w^3 - 2.375 w^2 + 1.125). The factor r0 makes the
//! stiffness at the stable distance k0 for every bubble size, so one damping ratio fits a graded
//! field everywhere.

/// Range of the force, in stable distances.
pub const RANGE: f64 = 1.5;

/// The force magnitude (positive: repulsive) between two bubbles at distance `r` whose stable
/// distance is `r0`, for k0 = 1.
#[inline]
pub fn proximity_force(r: f64, r0: f64) -> f64 {
    let w = r / r0;
    if w >= RANGE {
        0.0
    } else {
        r0 * (w * w * (1.25 * w - 2.375) + 1.125)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn satisfies_eq_2b() {
        let r0 = 0.37;
        assert!(proximity_force(r0, r0).abs() < 1e-15);
        assert!(proximity_force(1.5 * r0, r0).abs() < 1e-15);
        assert_eq!(proximity_force(2.0 * r0, r0), 0.0);
        let e = 1e-6;
        let d0 = (proximity_force(e, r0) - proximity_force(0.0, r0)) / e;
        assert!(d0.abs() < 1e-5);
        let d1 = (proximity_force(r0 + e, r0) - proximity_force(r0 - e, r0)) / (2.0 * e);
        assert!((d1 + 1.0).abs() < 1e-6, "f'(r0) = {d1}");
        assert!(proximity_force(0.5 * r0, r0) > 0.0 && proximity_force(1.2 * r0, r0) < 0.0);
    }
}
