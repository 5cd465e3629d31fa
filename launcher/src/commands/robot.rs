//! `formation robot SCENARIO`: every ROS 2 vehicle of a scenario played as a
//! simulated robot over rmw_zenoh's wire format (see [`crate::robot_sim`]), until
//! interrupted or `--duration` has passed; with `formation launch SCENARIO --mode
//! realtime` beside it, a demo on one machine with no ROS installed.

use crate::exit::{BadInput, Exit};
use crate::launch::interrupt;
use crate::robot_sim::{RobotPace, robots_of, serve as serve_robots};
use anyhow::Context;
use clap::Args;
use formation_agents::ros2::Ros2Net;
use formation_runtime::RunGroup;
use formation_runtime::scenario::{self, Scenario};
use formation_runtime::transport::monotonic_ns;
use std::io::Write as _;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct RobotArgs {
    /// The scenario file (TOML): one robot per vehicle with a ros2 key.
    pub scenario: PathBuf,
    /// Where the robots' Zenoh session listens (repeatable; default
    /// tcp/localhost:7447, where ROS 2 nodes look for their router). Plain TCP on the
    /// loopback interface only; other addresses need --zenoh-config with TLS.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// An endpoint to connect to instead (an rmw_zenoh router's; repeatable).
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// A Zenoh JSON5 configuration for the session (TLS, routers); the flags above
    /// override its endpoints.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Integration and publication rate, in Hz (1 to 1000).
    #[arg(long, default_value_t = 50.0, value_name = "HZ")]
    pub rate: f64,
    /// A robot whose last command is older than this stops, in seconds
    /// (ros2_controllers' cmd_vel_timeout is 0.5).
    #[arg(long, default_value_t = 0.5, value_name = "S")]
    pub cmd_timeout: f64,
    /// Stop after this many seconds (default: until interrupted).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Write each robot's account (commands, watchdog stops, final pose) here as
    /// JSON when it stops.
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
}

pub fn run(args: &RobotArgs) -> anyhow::Result<Exit> {
    interrupt::install();
    if !(args.rate.is_finite() && (1.0..=1000.0).contains(&args.rate)) {
        return Err(BadInput(format!(
            "--rate must lie from 1 to 1000 Hz, got {}",
            args.rate
        ))
        .into());
    }
    if !(args.cmd_timeout.is_finite() && args.cmd_timeout > 0.0 && args.cmd_timeout <= 60.0) {
        return Err(BadInput(format!(
            "--cmd-timeout must lie above 0 and at most 60 s, got {}",
            args.cmd_timeout
        ))
        .into());
    }
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0 && d <= 86_400.0) {
            return Err(BadInput(format!(
                "--duration must lie above 0 and at most a day (86400 s), got {d}"
            ))
            .into());
        }
    }
    let net = Ros2Net {
        connect: args.connect.clone(),
        listen: if args.listen.is_empty() && args.connect.is_empty() && args.zenoh_config.is_none()
        {
            vec![formation_agents::ros2::session::DEFAULT_ROUTER.to_string()]
        } else {
            args.listen.clone()
        },
        zenoh_config: args.zenoh_config.clone(),
    };
    net.check()
        .map_err(|e| BadInput(format!("--listen: {e}")))?;
    let any = scenario::load_any(&args.scenario)?;
    formation_runtime::on_group!(any, s => serve(args, &net, &s))
}

fn serve<G: RunGroup>(args: &RobotArgs, net: &Ros2Net, s: &Scenario<G>) -> anyhow::Result<Exit> {
    if s.robots().next().is_none() {
        return Err(BadInput(format!(
            "{}: no vehicle has a ros2 key, so there is no robot to play",
            args.scenario.display()
        ))
        .into());
    }
    let session = net.open()?;
    let pace = RobotPace {
        rate: args.rate,
        cmd_timeout: args.cmd_timeout,
    };
    let mut robots = robots_of(&session, s, pace)?;
    let names: Vec<String> = robots
        .iter()
        .map(|r| {
            format!(
                "{} ({} -> {})",
                r.id(),
                r.robot().cmd_topic(),
                r.robot().pose_topic()
            )
        })
        .collect();
    let mut out = std::io::stdout();
    let _ = writeln!(
        std::io::stderr(),
        "formation robot: {} robots at {} Hz on {}: {}",
        robots.len(),
        args.rate,
        endpoints(net),
        names.join(", ")
    );
    let _ = out.flush();
    let end = args.duration.map(|d| monotonic_ns() + (d * 1e9) as u64);
    serve_robots(&mut robots, args.rate, |due| {
        interrupt::received().is_some() || end.is_some_and(|e| due >= e)
    })?;
    let reports: Vec<_> = robots.iter().map(|r| r.report()).collect();
    for r in &reports {
        let _ = writeln!(
            out,
            "robot {}: {} commands ({} malformed, {} of another type), {} watchdog stops, at {}",
            r.id, r.commands, r.malformed, r.wrong_type, r.watchdog_stops, r.final_pose
        );
    }
    if let Some(path) = &args.report {
        let text = serde_json::to_string_pretty(&reports)?;
        std::fs::write(path, text + "\n")
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    drop(robots);
    let _ = zenoh::Wait::wait(session.close());
    Ok(Exit::Passed)
}

fn endpoints(net: &Ros2Net) -> String {
    let mut parts = Vec::new();
    if !net.listen.is_empty() {
        parts.push(format!("listening on {}", net.listen.join(", ")));
    }
    if !net.connect.is_empty() {
        parts.push(format!("connected to {}", net.connect.join(", ")));
    }
    if parts.is_empty() {
        parts.push("the configuration's endpoints".into());
    }
    parts.join(", ")
}
