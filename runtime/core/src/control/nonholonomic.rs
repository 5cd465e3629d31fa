//! Non-holonomic adjoint orbits (Theorem 3, eq. 29-31).
//!
//! Once in formation a vehicle applies the adjoint-orbit control
//! `Ad_{e*^-1} xi_p`, where `xi_p` is its parent's steady-state twist. Its lateral
//! component is `Phi` of eq. 30; a heading that makes it vanish lets a unicycle
//! (eq. 6) hold the formation.

use formation_lie::{Se2, Twist};

/// Eq. 30: `Phi = (vy + omega x*) cos th* - (vx - omega y*) sin th*`, the lateral
/// velocity of the adjoint-orbit control `Ad_{e*^-1} xi_p` (eq. 31 is `vy = 0`).
pub fn lateral_velocity(parent_steady: Twist, desired: &Se2) -> f64 {
    let Twist { vx, vy, omega } = parent_steady;
    (vy + omega * desired.x) * desired.cos - (vx - omega * desired.y) * desired.sin
}

/// The heading that satisfies eq. 30 at relative position (x*, y*):
/// `th* = atan2(vy + omega x*, vx - omega y*)`, i.e. the paper's
/// `arctan((vy + omega x*) / (vx - omega y*))` on the branch that moves forward.
pub fn heading(parent_steady: Twist, x: f64, y: f64) -> f64 {
    let Twist { vx, vy, omega } = parent_steady;
    (vy + omega * x).atan2(vx - omega * y)
}

/// The steady-state twist of a vehicle held at `desired` under a parent moving with
/// `parent_steady`: the adjoint-orbit control `Ad_{e*^-1} xi_p` (proof of Theorem 3).
pub fn steady_twist(parent_steady: Twist, desired: &Se2) -> Twist {
    desired.adjoint_inv(parent_steady)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference twist of the paper's Examples 1-2: xi_d with vx = 1, omega = -0.15.
    const XI_D: Twist = Twist::new(1.0, 0.0, -0.15);

    #[test]
    fn paper_example_2_headings() {
        // Example 2: relative positions (-1, 2) and (-1, -2) give 0.1149 and 0.2111.
        let th1 = heading(XI_D, -1.0, 2.0);
        let th2 = heading(XI_D, -1.0, -2.0);
        assert_eq!(format!("{th1:.4}"), "0.1149");
        assert_eq!(format!("{th2:.4}"), "0.2111");
    }

    #[test]
    fn the_resolved_heading_cancels_the_lateral_velocity() {
        for (x, y) in [
            (-1.0, 2.0),
            (-1.0, -2.0),
            (3.0, 0.5),
            (0.0, 0.0),
            (-7.0, -9.0),
        ] {
            let e = Se2::new(x, y, heading(XI_D, x, y));
            assert!(lateral_velocity(XI_D, &e).abs() < 1e-15);
            let steady = steady_twist(XI_D, &e);
            assert!(steady.vy.abs() < 1e-15, "vy = {}", steady.vy);
            assert!(steady.vx > 0.0, "the resolved heading moves forward");
        }
    }

    #[test]
    fn lateral_velocity_is_the_adjoint_orbit_vy() {
        let xi = Twist::new(0.7, 0.2, 0.4);
        let e = Se2::new(1.5, -0.5, 0.3);
        assert!((lateral_velocity(xi, &e) - steady_twist(xi, &e).vy).abs() < 1e-15);
    }
}
