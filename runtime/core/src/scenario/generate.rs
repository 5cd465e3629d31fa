//! Generated scenarios: TOML text for formation trees of any size, for tests and benchmarks.
//!
//! The text goes through the same parser as a hand-written file. Reference, clock
//! and law are those of the paper's Example 1 (t0 = 0, tf = 5, dt = 0.01, switching
//! law with alpha = 0.6), with `t_end = 6`; desired configurations sit behind and
//! beside each parent with varied headings, and initial poses are scattered.
//!
//! [`generate_on_hosts`] splits the same tree over hosts `h0`, `h1`, ... (see
//! [`split`]): the same vehicles, poses and law, plus `host` keys.
//!
//! [`generate_in`] writes the tree in either group: on SE(3) the reference climbs a
//! helix (vx = 1, vz = 0.2, wz = -0.15, as `scenarios/se3-helix-4.toml`), vehicles
//! start at scattered heights with roll and pitch errors, and e* adds a height
//! offset; the draws of the SE(2) text are the same and come first for each vehicle.

use std::fmt;
use std::fmt::Write as _;
use std::str::FromStr;

use formation_lie::GroupKind;
pub use formation_lie::UnknownGroup;
use formation_lie::rng::SplitMix64;

/// The shape of a generated formation tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shape {
    /// v1 follows the reference, every other vehicle the one before it.
    Chain,
    /// Every vehicle follows the reference.
    Star,
    /// A complete binary tree in heap order: v_i follows v_(i/2).
    Binary,
    /// A random tree: each vehicle follows one of the few vehicles just before it.
    Random,
}

impl Shape {
    pub const ALL: [Shape; 4] = [Shape::Chain, Shape::Star, Shape::Binary, Shape::Random];

    pub fn name(self) -> &'static str {
        match self {
            Shape::Chain => "chain",
            Shape::Star => "star",
            Shape::Binary => "binary",
            Shape::Random => "random",
        }
    }
}

impl fmt::Display for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A shape name that is not one of `chain`, `star`, `binary`, `random`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown shape {0:?}: expected chain, star, binary or random")]
pub struct UnknownShape(pub String);

impl FromStr for Shape {
    type Err = UnknownShape;

    fn from_str(s: &str) -> Result<Shape, UnknownShape> {
        Shape::ALL
            .into_iter()
            .find(|shape| shape.name() == s)
            .ok_or_else(|| UnknownShape(s.to_owned()))
    }
}

/// How many of the latest vehicles a new one may follow in a [`Shape::Random`] tree:
/// small, so that the tree grows deep (about `n / 2.5` levels) rather than bushy.
const RANDOM_WINDOW: usize = 4;

/// TOML text of a scenario with `vehicles` vehicles ("v1".."vN") in the given shape.
///
/// Valid for every `vehicles` in 1..=1024 (and beyond) and every seed; with
/// `vehicles = 0` the text is rejected by validation (a scenario needs a vehicle).
/// The same arguments always give the same text.
pub fn generate(shape: Shape, vehicles: usize, seed: u64) -> String {
    generate_on_hosts(shape, vehicles, seed, 1)
}

/// The host names [`generate_on_hosts`] writes: `h0`, `h1`, ...
pub fn host_name(index: usize) -> String {
    format!("h{index}")
}

/// [`generate`]'s scenario split over `hosts` hosts `h0`, `h1`, ... as [`split`]
/// places the vehicles: every agent gets a `host` key, the reference and the monitor
/// `h0`. The vehicles, poses and law are those of [`generate`] with the same
/// arguments (the same draws); only the name and the `host` keys differ. With
/// `hosts <= 1` the text is exactly [`generate`]'s.
pub fn generate_on_hosts(shape: Shape, vehicles: usize, seed: u64, hosts: usize) -> String {
    generate_in(GroupKind::Se2, shape, vehicles, seed, hosts)
}

/// [`generate_on_hosts`] in `group`. On SE(2) the text is exactly
/// [`generate_on_hosts`]'s; on SE(3) see the module's documentation.
pub fn generate_in(
    group: GroupKind,
    shape: Shape,
    vehicles: usize,
    seed: u64,
    hosts: usize,
) -> String {
    let spatial = group == GroupKind::Se3;
    let mut rng = SplitMix64::new(seed);
    let parents = parents(shape, vehicles, &mut rng);
    let placed = hosts > 1;
    let on = split(&parents, hosts);
    let host_line = |h: usize| {
        if placed {
            format!("host = \"{}\"\n", host_name(h))
        } else {
            String::new()
        }
    };
    let (mut name, what) = if placed {
        (
            format!("generated-{shape}-{vehicles}-seed-{seed}-hosts-{hosts}"),
            format!(", split over {hosts} hosts"),
        )
    } else {
        (
            format!("generated-{shape}-{vehicles}-seed-{seed}"),
            String::new(),
        )
    };
    let (group_line, reference_pose, reference_twist) = if spatial {
        name.push_str("-se3");
        (
            "group = \"SE3\"\n",
            "{ x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 1.0471975511965976 }",
            "{ vx = 1.0, vy = 0.0, vz = 0.2, wx = 0.0, wy = 0.0, wz = -0.15 }",
        )
    } else {
        (
            "",
            "{ x = 0.0, y = 0.0, theta = 1.0471975511965976 }",
            "{ vx = 1.0, vy = 0.0, omega = -0.15 }",
        )
    };
    // Scatter initial poses over a square that grows with the fleet.
    let half_width = 5.0 + 2.0 * (vehicles as f64).sqrt();

    let mut out = String::new();
    // `write!` to a String cannot fail.
    let _ = write!(
        out,
        "# Generated by formation_runtime::scenario::generate: a {shape} tree of {vehicles} vehicles, seed {seed}{what}.\n\
         # Reference, clock and law as in the paper's Example 1.\n\
         {group_line}\
         name = \"{name}\"\n\
         t0 = 0.0\n\
         tf = 5.0\n\
         t_end = 6.0\n\
         dt = 0.01\n\
         \n\
         [law]\n\
         kind = \"switching\"\n\
         alpha = 0.6\n\
         discretization = \"zoh\"\n\
         \n\
         [reference]\n\
         pose = {reference_pose}\n\
         twist = {reference_twist}\n\
         {reference_host}\
         \n\
         [monitor]\n\
         tolerance = 1e-3\n\
         {monitor_host}",
        reference_host = host_line(0),
        monitor_host = host_line(0),
    );

    // Slot of each vehicle among its parent's children (0 = first child).
    let mut children_so_far = vec![0usize; vehicles + 1];
    for (k, &parent) in parents.iter().enumerate() {
        let slot = children_so_far[parent];
        children_so_far[parent] += 1;
        // Rows of eight behind the parent, alternating sides: 0, +1, -1, +2, -2, ...
        let row = (slot / 8) as f64;
        let col = slot % 8;
        let side = if col % 2 == 1 { 1.0 } else { -1.0 };
        let lateral = side * col.div_ceil(2) as f64 * 1.2;
        let dx = -(1.0 + row) * 1.5 + rng.uniform(-0.2, 0.2);
        let dy = lateral + rng.uniform(-0.2, 0.2);
        let dtheta = rng.uniform(-0.3, 0.3);
        let x = rng.uniform(-half_width, half_width);
        let y = rng.uniform(-half_width, half_width);
        let theta = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let parent_id = if parent == 0 {
            "reference".to_owned()
        } else {
            format!("v{parent}")
        };
        let (x, y, theta, dx, dy, dtheta) = (
            round3(x),
            round3(y),
            round3(theta),
            round3(dx),
            round3(dy),
            round3(dtheta),
        );
        let (pose, desired) = if spatial {
            let z = round3(rng.uniform(-half_width / 4.0, half_width / 4.0));
            let roll = round3(rng.uniform(-0.5, 0.5));
            let pitch = round3(rng.uniform(-0.5, 0.5));
            let dz = round3(rng.uniform(-0.5, 0.5));
            (
                format!(
                    "{{ x = {x:?}, y = {y:?}, z = {z:?}, roll = {roll:?}, pitch = {pitch:?}, yaw = {theta:?} }}"
                ),
                format!(
                    "{{ x = {dx:?}, y = {dy:?}, z = {dz:?}, roll = 0.0, pitch = 0.0, yaw = {dtheta:?} }}"
                ),
            )
        } else {
            (
                format!("{{ x = {x:?}, y = {y:?}, theta = {theta:?} }}"),
                format!("{{ x = {dx:?}, y = {dy:?}, theta = {dtheta:?} }}"),
            )
        };
        let _ = write!(
            out,
            "\n[[vehicles]]\n\
             id = \"v{id}\"\n\
             parent = \"{parent_id}\"\n\
             pose = {pose}\n\
             desired = {desired}\n\
             model = \"holonomic\"\n\
             {host}",
            id = k + 1,
            host = host_line(on[k]),
        );
    }
    out
}

/// The host of each vehicle (0 is the reference's host, which also holds the
/// monitor) when the tree `parents` (as [`parents`] gives it) is split over `hosts`:
/// host i > 0 gets `n (i + 1) / hosts - n i / hosts` of the n vehicles, host 0 the
/// rest, so that the hosts are as even as whole numbers allow.
///
/// Host by host, the vehicles still on host 0 are taken in subtrees: each time the
/// vehicle whose subtree (of the vehicles still on host 0) is the largest that still
/// fits, the first in file order among equals, moves with that subtree. A binary tree
/// of 64 splits into v2's subtree (32 vehicles) and the rest, a chain into its two
/// halves, a star into its first and second halves. Hosts are then numbered in the
/// order the file names them (the reference's 0, then by their first vehicle).
pub fn split(parents: &[usize], hosts: usize) -> Vec<usize> {
    let n = parents.len();
    let mut on = vec![0usize; n];
    for h in 1..hosts {
        let mut need = n * (h + 1) / hosts - n * h / hosts;
        while need > 0 {
            let left = left_on_first_host(parents, &on);
            let best = (0..n)
                .filter(|&k| on[k] == 0 && left[k] <= need)
                .max_by_key(|&k| (left[k], std::cmp::Reverse(k)));
            let Some(root) = best else { break };
            // Parents come before their children: one pass marks the subtree.
            let mut inside = vec![false; n];
            for k in root..n {
                inside[k] = k == root || (parents[k] > 0 && inside[parents[k] - 1]);
                if inside[k] && on[k] == 0 {
                    on[k] = h;
                }
            }
            need -= left[root];
        }
    }
    // Renumber in order of appearance (0 stays the reference's host).
    let mut number = vec![usize::MAX; hosts.max(1)];
    number[0] = 0;
    let mut next = 1;
    for h in on.iter_mut() {
        if number[*h] == usize::MAX {
            number[*h] = next;
            next += 1;
        }
        *h = number[*h];
    }
    on
}

/// For each vehicle, how many vehicles of its subtree (itself included) are still on
/// host 0.
fn left_on_first_host(parents: &[usize], on: &[usize]) -> Vec<usize> {
    let mut left: Vec<usize> = on.iter().map(|&h| usize::from(h == 0)).collect();
    for k in (0..parents.len()).rev() {
        if parents[k] > 0 {
            left[parents[k] - 1] += left[k];
        }
    }
    left
}

/// `parents[k]` is the parent of vehicle `v(k+1)`: 0 for the reference, `j` for `vj`.
fn parents(shape: Shape, vehicles: usize, rng: &mut SplitMix64) -> Vec<usize> {
    (1..=vehicles)
        .map(|i| match shape {
            _ if i == 1 => 0,
            Shape::Chain => i - 1,
            Shape::Star => 0,
            Shape::Binary => i / 2,
            Shape::Random => {
                let window = RANDOM_WINDOW.min(i - 1);
                i - 1 - rng.below(window)
            }
        })
        .collect()
}

/// Rounds to three decimals, for readable files.
fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parents_come_before_children() {
        for shape in Shape::ALL {
            let mut rng = SplitMix64::new(7);
            let p = parents(shape, 100, &mut rng);
            assert_eq!(p[0], 0);
            for (k, &j) in p.iter().enumerate() {
                assert!(j <= k, "{shape}: v{} follows v{j}", k + 1);
            }
        }
    }
    #[test]
    fn the_same_seed_gives_the_same_vehicles_as_before() {
        // Pinned from an independent implementation of the generator and of the
        // draws above (parents, then per vehicle dx, dy, dtheta, x, y, theta).
        let text = generate(Shape::Random, 6, 3);
        for block in [
            "id = \"v1\"\nparent = \"reference\"\npose = { x = -0.177, y = 7.692, theta = 1.247 }\ndesired = { x = -1.446, y = -0.146, theta = 0.233 }",
            "id = \"v2\"\nparent = \"v1\"\npose = { x = 4.304, y = 5.917, theta = -1.219 }\ndesired = { x = -1.415, y = -0.008, theta = -0.098 }",
            "id = \"v4\"\nparent = \"v3\"\npose = { x = -5.627, y = -7.505, theta = 0.887 }\ndesired = { x = -1.624, y = 0.049, theta = 0.234 }",
            "id = \"v6\"\nparent = \"v3\"\npose = { x = -2.408, y = -2.58, theta = -2.154 }\ndesired = { x = -1.615, y = 1.189, theta = 0.102 }",
        ] {
            assert!(text.contains(block), "missing\n{block}\nin\n{text}");
        }
    }

    #[test]
    fn se3_trees_validate_with_the_tree_and_the_first_draws_of_se2() {
        use crate::scenario::{AnyScenario, parse, parse_any};
        use std::path::Path;
        assert_eq!(
            generate_in(GroupKind::Se2, Shape::Random, 9, 2, 3),
            generate_on_hosts(Shape::Random, 9, 2, 3)
        );
        for shape in Shape::ALL {
            for (n, seed, hosts) in [(1, 0, 1), (4, 1, 1), (64, 7, 1), (64, 3, 2)] {
                let text = generate_in(GroupKind::Se3, shape, n, seed, hosts);
                let planar = parse(
                    &generate_on_hosts(shape, n, seed, hosts),
                    Path::new("gen.toml"),
                )
                .expect("SE(2) valid");
                let s = match parse_any(&text, Path::new("gen3.toml")) {
                    Ok(AnyScenario::Se3(s)) => s,
                    Ok(AnyScenario::Se2(_)) => panic!("{shape} {n}: read as SE(2)"),
                    Err(e) => panic!("{shape} {n}: {e}\n{text}"),
                };
                assert_eq!(s.vehicles.len(), n);
                assert_eq!(s.order, planar.order, "{shape} {n}");
                assert_eq!(s.placement, planar.placement, "{shape} {n}");
                for (v3, v2) in s.vehicles.iter().zip(&planar.vehicles) {
                    assert_eq!(v3.parent, v2.parent);
                }
                // Vehicle 1's draws come first: the same as SE(2)'s.
                let (p3, p2) = (s.vehicles[0].pose, planar.vehicles[0].pose);
                assert_eq!([p3.p[0], p3.p[1]], [p2.x, p2.y]);
                assert_eq!(s.reference.twist.v, [1.0, 0.0, 0.2]);
                assert_eq!(s.reference.twist.w, [0.0, 0.0, -0.15]);
                assert!(text.contains("-se3\""));
            }
        }
        assert_eq!("SE3".parse(), Ok(GroupKind::Se3));
        assert_eq!("se3".parse::<GroupKind>(), Err(UnknownGroup("se3".into())));
    }

    fn hosts_of(shape: Shape, n: usize, hosts: usize) -> Vec<usize> {
        split(&parents(shape, n, &mut SplitMix64::new(1)), hosts)
    }

    fn on(of: &[usize], host: usize) -> Vec<usize> {
        (0..of.len())
            .filter(|&k| of[k] == host)
            .map(|k| k + 1)
            .collect()
    }

    #[test]
    fn two_hosts_take_whole_subtrees() {
        // Binary: v2's subtree (v2, v4, v5, v8..v11, v16..v23, v32..v47, v64) is 32.
        let binary = hosts_of(Shape::Binary, 64, 2);
        let mut expected: Vec<usize> = vec![2, 4, 5];
        expected.extend((8..=11).chain(16..=23).chain(32..=47).chain([64]));
        assert_eq!(on(&binary, 1), expected);
        assert_eq!(
            on(&hosts_of(Shape::Chain, 64, 2), 1),
            (33..=64).collect::<Vec<_>>()
        );
        assert_eq!(
            on(&hosts_of(Shape::Star, 64, 2), 1),
            (1..=32).collect::<Vec<_>>()
        );
        // 2 x 16.
        assert_eq!(on(&hosts_of(Shape::Binary, 32, 2), 1).len(), 16);
    }

    #[test]
    fn hosts_are_even_and_numbered_in_file_order() {
        for shape in Shape::ALL {
            for (n, hosts) in [(1, 1), (5, 2), (64, 2), (64, 3), (100, 7), (7, 7), (3, 3)] {
                let of = hosts_of(shape, n, hosts);
                let mut sizes: Vec<usize> = (0..hosts).map(|h| on(&of, h).len()).collect();
                let mut want: Vec<usize> = (0..hosts)
                    .map(|h| n * (h + 1) / hosts - n * h / hosts)
                    .collect();
                sizes.sort_unstable();
                want.sort_unstable();
                assert_eq!(sizes, want, "{shape} {n} on {hosts}");
                let mut seen = vec![0];
                for &h in &of {
                    if !seen.contains(&h) {
                        assert_eq!(h, seen.len(), "{shape} {n} on {hosts}: {of:?}");
                        seen.push(h);
                    }
                }
            }
        }
    }

    #[test]
    fn one_host_is_the_plain_text_and_more_only_add_host_keys() {
        for shape in Shape::ALL {
            assert_eq!(generate_on_hosts(shape, 20, 4, 1), generate(shape, 20, 4));
            let split = generate_on_hosts(shape, 20, 4, 3);
            let without: String = split
                .lines()
                .filter(|l| !l.starts_with("host = "))
                .map(|l| format!("{l}\n"))
                .collect();
            let plain = generate(shape, 20, 4);
            let body = |t: &str| t.lines().skip(3).collect::<Vec<_>>().join("\n");
            assert_eq!(body(&without), body(&plain), "{shape}");
            assert!(split.contains("name = \"generated-"));
            assert!(split.contains("-hosts-3\""));
            // Reference, monitor and every vehicle name a host.
            assert_eq!(split.matches("\nhost = \"").count(), 20 + 2);
        }
    }

    #[test]
    fn a_split_tree_validates_with_its_placement() {
        use crate::scenario::{Agent, parse};
        let text = generate_on_hosts(Shape::Binary, 64, 1, 2);
        let s = parse(&text, std::path::Path::new("g.toml")).unwrap();
        assert_eq!(s.placement.hosts(), ["h0", "h1"]);
        assert_eq!(s.host_of(Agent::Reference), "h0");
        assert_eq!(s.host_of(Agent::Monitor), "h0");
        let edges = s.cross_host_edges();
        // v1 -> v2 in the tree, and the 32 vehicles of h1 to the monitor.
        let tree: Vec<_> = edges.iter().filter(|e| e.to != Agent::Monitor).collect();
        assert_eq!(tree.len(), 1);
        assert_eq!(
            (tree[0].from, tree[0].to),
            (Agent::Vehicle(0), Agent::Vehicle(1))
        );
        assert_eq!(edges.len(), 33);
    }
}
