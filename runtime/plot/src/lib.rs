//! `formation-plot`: SVG plots of a run (written without a plotting dependency).
//!
//! Three figures, after the paper's Sect. 5, on either group:
//! - [`plane`]: the trajectories with headings and the formation tree at t0 and tf
//!   (Figs. 1, 3, 6): on SE(2) the x-y plane, on SE(3) a top view (x-y) and a side
//!   view (x-z) side by side, the markers along the body x axis as each view shows it;
//! - [`states`]: control inputs, configurations and configurations relative to the
//!   reference against t (Figs. 2, 4, 7), one panel per component: a 3x3 grid on
//!   SE(2), 3 rows of six panels on SE(3) (position, then roll, pitch and yaw of
//!   `R = Rz(yaw) Ry(pitch) Rx(roll)`);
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
mod components;
mod decimate;
mod error;
#[cfg(test)]
mod fixture;
#[cfg(test)]
mod fixture_se3;
mod groups;
mod header;
mod legend;
mod palette;
mod plane;
mod projection;
mod scale;
mod signals;
mod simplify;
mod states;
mod svg;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_se3;
mod ticks;
#[cfg(test)]
mod xml_check;

pub use chart::{Chart, Corner, Series};
pub use components::StateComponents;
pub use projection::PlaneViews;

use formation_core::scenario::Scenario;
use formation_core::trajectory::Trajectory;
use formation_lie::LieGroup;

/// plane.svg: the trajectories in every view of the group.
pub fn plane<G: PlaneViews>(scenario: &Scenario<G>, trajectory: &Trajectory<G>) -> String {
    plane::render(scenario, trajectory, None)
}

/// states.svg: inputs, configurations and relative configurations against t.
pub fn states<G: StateComponents>(scenario: &Scenario<G>, trajectory: &Trajectory<G>) -> String {
    states::render(scenario, trajectory)
}

/// error.svg: the terminal-error norm of every vehicle against t, log scale.
pub fn error<G: LieGroup>(scenario: &Scenario<G>, trajectory: &Trajectory<G>) -> String {
    error::render(scenario, trajectory, None)
}

/// The figures of a run, `(file name, SVG)`, in the order they are written:
/// plane.svg, states.svg and error.svg (with `measured`, the poses vehicles with bodies
/// measured, plane.svg also draws their paths and error.svg the error between those,
/// dashed).
pub fn figures<G: PlaneViews + StateComponents>(
    scenario: &Scenario<G>,
    trajectory: &Trajectory<G>,
    measured: Option<&Trajectory<G>>,
) -> Vec<(&'static str, String)> {
    vec![
        ("plane.svg", plane::render(scenario, trajectory, measured)),
        ("states.svg", states(scenario, trajectory)),
        ("error.svg", error::render(scenario, trajectory, measured)),
    ]
}
