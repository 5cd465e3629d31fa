//! The discrete clock of a run: t_i = t0 + i dt, with tf reached at a whole step.

/// Times of a run. `steps_to_tf` is (tf - t0) / dt, a whole number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    pub t0: f64,
    pub tf: f64,
    pub dt: f64,
    pub steps_to_tf: u64,
}

impl Timing {
    /// `t_i = t0 + i dt`, computed (never accumulated) so that every process agrees.
    pub fn time(&self, step: u64) -> f64 {
        self.t0 + step as f64 * self.dt
    }

    /// Whether step `i` lies before tf (the finite-time phase).
    pub fn before_tf(&self, step: u64) -> bool {
        step < self.steps_to_tf
    }

    /// Whole steps left until tf (zero from tf on).
    pub fn steps_left(&self, step: u64) -> u64 {
        self.steps_to_tf.saturating_sub(step)
    }
}
