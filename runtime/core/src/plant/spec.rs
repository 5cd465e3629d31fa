//! A vehicle's body as the scenario describes it: lag, limits, disturbance, noise,
//! delay and dropout (the file's `[plant]` and each vehicle's `plant`).

use formation_lie::LieGroup;
use serde::{Deserialize, Serialize};

/// The component value of [`PlantSpec::max_twist`] that means "no limit" (every finite
/// twist lies within it, and it reads back from a plan to the same bits).
pub const UNLIMITED: f64 = f64::MAX;

/// The body of one vehicle between its law and its pose. Every component is a
/// coordinate of the group's twist (linear part first); the pose noise is a body-frame
/// tangent (SE(3): `x y z` then a rotation vector).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "G::Tangent: Serialize",
    deserialize = "G::Tangent: Deserialize<'de>"
))]
pub struct PlantSpec<G: LieGroup> {
    /// First-order actuator time constant, seconds (0: none).
    pub lag: f64,
    /// The largest absolute value of each applied component ([`UNLIMITED`]: none).
    pub max_twist: G::Tangent,
    /// A constant body-frame input disturbance `d`.
    pub disturbance: G::Tangent,
    /// Standard deviation of each component of the white process noise `w_i`.
    pub process_noise: G::Tangent,
    /// Standard deviation of each component of the measurement noise `n_i`.
    pub pose_noise: G::Tangent,
    /// How many steps old the measured pose is.
    pub delay_steps: u32,
    /// Whether the vehicle carries its delayed pose forward with its own commands.
    pub compensate_delay: bool,
    /// Probability that a measurement (step >= 1) is lost, in `[0, 1)`.
    pub dropout: f64,
    /// The noise seed.
    pub seed: u64,
}

impl<G: LieGroup> Default for PlantSpec<G> {
    /// The ideal body: the commanded twist is the twist moved with, the measured pose
    /// the true pose.
    fn default() -> Self {
        PlantSpec {
            lag: 0.0,
            max_twist: G::tangent_from_fn(|_| UNLIMITED),
            disturbance: G::Tangent::default(),
            process_noise: G::Tangent::default(),
            pose_noise: G::Tangent::default(),
            delay_steps: 0,
            compensate_delay: false,
            dropout: 0.0,
            seed: 0,
        }
    }
}

impl<G: LieGroup> PlantSpec<G> {
    /// Whether this is the ideal body (the seed aside, which draws nothing then).
    pub fn is_ideal(&self) -> bool {
        let ideal = PlantSpec::<G>::default();
        PlantSpec { seed: 0, ..*self } == ideal
    }

    /// Whether any component of the applied twist is limited.
    pub fn is_limited(&self) -> bool {
        (0..G::DIM).any(|i| G::tangent_coord(self.max_twist, i) != UNLIMITED)
    }

    /// Whether a constant disturbance acts.
    pub fn is_disturbed(&self) -> bool {
        self.disturbance != G::Tangent::default()
    }

    /// Whether process noise acts.
    pub fn has_process_noise(&self) -> bool {
        self.process_noise != G::Tangent::default()
    }

    /// Whether the measurement is noisy.
    pub fn has_pose_noise(&self) -> bool {
        self.pose_noise != G::Tangent::default()
    }

    /// Whether the sensor adds nothing: no delay, no pose noise, no dropout (then the
    /// measured pose is the true pose, bit for bit).
    pub fn has_exact_sensor(&self) -> bool {
        !self.has_pose_noise() && self.delay_steps == 0 && self.dropout == 0.0
    }
}

impl<G: LieGroup> PlantSpec<G> {
    /// One line of what differs from the ideal body (`"ideal"` when nothing does), for
    /// `formation check`: `lag 0.3 s, max_twist (1, 0, 1), delay 2 steps (compensated)`.
    pub fn describe(&self) -> String {
        let comps = |t: G::Tangent| {
            let c: Vec<String> = (0..G::DIM)
                .map(|i| match G::tangent_coord(t, i) {
                    UNLIMITED => "unlimited".to_string(),
                    v => format!("{v}"),
                })
                .collect();
            format!("({})", c.join(", "))
        };
        let mut parts = Vec::new();
        if self.lag > 0.0 {
            parts.push(format!("lag {} s", self.lag));
        }
        if self.is_limited() {
            parts.push(format!("max_twist {}", comps(self.max_twist)));
        }
        if self.is_disturbed() {
            parts.push(format!("disturbance {}", comps(self.disturbance)));
        }
        if self.has_process_noise() {
            parts.push(format!("process noise std {}", comps(self.process_noise)));
        }
        if self.has_pose_noise() {
            parts.push(format!("pose noise std {}", comps(self.pose_noise)));
        }
        if self.delay_steps > 0 {
            let carried = if self.compensate_delay {
                "compensated"
            } else {
                "not compensated"
            };
            parts.push(format!("delay {} steps ({carried})", self.delay_steps));
        } else if self.compensate_delay {
            parts.push("compensate_delay without a delay".to_string());
        }
        if self.dropout > 0.0 {
            parts.push(format!("dropout {}", self.dropout));
        }
        if parts.is_empty() {
            return "ideal".to_string();
        }
        if self.has_pose_noise() || self.has_process_noise() || self.dropout > 0.0 {
            parts.push(format!("seed {}", self.seed));
        }
        parts.join(", ")
    }
}
