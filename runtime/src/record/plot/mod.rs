//! SVG plots of a run (written without a plotting dependency).
//!
//! Three figures, after the paper's Sect. 5:
//! - [`plane`]: the x-y trajectories with headings and the formation tree at t0 and
//!   tf (Figs. 1, 3, 6);
//! - [`states`]: control inputs, configurations and configurations relative to the
//!   reference against t, as a 3x3 grid (Figs. 2, 4, 7);
//! - [`error`]: each vehicle's terminal error `|log(e*^-1 g_j^-1 g_k)|` on a log scale.
//!
//! And one generic figure, [`Chart`]: labelled series against linear or log axes
//! (the benchmark sweep's plots), drawn with the same axes, ticks and legend.
//!
//! Every line of the three run figures is decimated to at most
//! [`decimate::MAX_POINTS`] points (fewer when many lines share a panel), always
//! through the first, the tf and the last step; non-finite samples are skipped. The output depends only on the input, byte for byte.

mod axes;
mod chart;
#[cfg(test)]
mod chart_tests;
mod decimate;
mod error;
#[cfg(test)]
mod fixture;
mod header;
mod legend;
mod palette;
mod plane;
mod scale;
mod signals;
mod simplify;
mod states;
mod svg;
#[cfg(test)]
mod tests;
mod ticks;
#[cfg(test)]
mod xml_check;

pub use chart::{Chart, Corner, Series};

use crate::lie::LieGroup;
use crate::record::Trajectory;
use crate::scenario::Scenario;

/// plane.svg: the trajectories in the plane.
pub fn plane(scenario: &Scenario, trajectory: &Trajectory) -> String {
    plane::render(scenario, trajectory)
}

/// states.svg: inputs, configurations and relative configurations against t.
pub fn states(scenario: &Scenario, trajectory: &Trajectory) -> String {
    states::render(scenario, trajectory)
}

/// error.svg: the terminal-error norm of every vehicle against t, log scale (on
/// either group; plane.svg and states.svg are SE(2) figures).
pub fn error<G: LieGroup>(scenario: &Scenario<G>, trajectory: &Trajectory<G>) -> String {
    error::render(scenario, trajectory)
}
