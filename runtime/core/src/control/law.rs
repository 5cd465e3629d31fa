//! Which law, with which parameters and which discretization.

/// Which of the paper's laws drives the vehicles before tf (after tf all use eq. 22,
/// except `smooth`, whose gain after tf is 1/tau).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LawKind {
    /// Eq. 21 then eq. 22 (together eq. 23): real-time feedback with gain 1/(tf - t).
    Switching,
    /// Eq. 20 (Theorem 1): the constant twist planned at t0, then eq. 22.
    OpenLoop,
    /// Eq. 24: gain 1/(tf + tau - t) before tf and 1/tau after.
    Smooth,
    /// This project's minimiser of cost (9): straight-line relative position, then eq. 22.
    Geodesic,
}

impl LawKind {
    /// Every law, in the order the scenario file lists them.
    pub const ALL: [LawKind; 4] = [
        LawKind::Switching,
        LawKind::OpenLoop,
        LawKind::Smooth,
        LawKind::Geodesic,
    ];

    /// The law of a scenario file's `law.kind` name (`"switching"`, ...).
    pub fn from_name(name: &str) -> Option<LawKind> {
        LawKind::ALL.into_iter().find(|k| k.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            LawKind::Switching => "switching",
            LawKind::OpenLoop => "open-loop",
            LawKind::Smooth => "smooth",
            LawKind::Geodesic => "geodesic",
        }
    }
}

/// How the continuous law becomes a per-step twist held over dt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Discretization {
    /// Sample the continuous law at t_i (zero-order hold).
    Zoh,
    /// Choose the twist whose exact flow lands on the continuous law's next point.
    Exact,
}

impl Discretization {
    pub fn name(self) -> &'static str {
        match self {
            Discretization::Zoh => "zoh",
            Discretization::Exact => "exact",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Law {
    pub kind: LawKind,
    /// Gain of eq. 22 after tf.
    pub alpha: f64,
    /// Eq. 24's tau (only for `smooth`).
    pub tau: f64,
    pub discretization: Discretization,
}
