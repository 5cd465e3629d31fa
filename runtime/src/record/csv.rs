//! `trajectory.csv`: one row per agent per step, floats in Rust's shortest
//! round-trip form so that two runs can be compared byte for byte.

use super::Trajectory;
use std::io::{self, Write};

pub const HEADER: &str = "step,t,id,x,y,theta,vx,vy,omega";

/// Writes the trajectory: header, then for every step the reference and each
/// vehicle in file order.
pub fn write_csv(trajectory: &Trajectory, out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{HEADER}")?;
    for step in 0..trajectory.len() {
        let t = trajectory.time(step);
        for (id, states) in trajectory.ids.iter().zip(&trajectory.states) {
            let s = &states[step];
            let (p, w) = (&s.pose, &s.twist);
            writeln!(
                out,
                "{step},{t},{id},{},{},{},{},{},{}",
                p.x,
                p.y,
                p.theta(),
                w.vx,
                w.vy,
                w.omega
            )?;
        }
    }
    Ok(())
}
