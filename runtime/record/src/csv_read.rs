//! Reading `trajectory.csv` back into a [`Table`] of its rows, on the scenario's
//! group, checked against the scenario it is a run of: the header, every agent in
//! order at every step, the time of each step bit for bit, and finite numbers (and
//! what the group asks of them: a unit quaternion on SE(3)). The numbers are Rust's
//! shortest round-trip form, so every value reads back with the bits it was
//! written with.

use super::AgentSteps;
use super::group::RecordGroup;
use super::rows::Table;
use super::step_rows::{StepRows, run_csv};
use formation_core::bounded_read::Bound;
use formation_core::scenario::Scenario;
use std::path::Path;

/// Why a trajectory file cannot be read back.
pub type CsvError = super::file_error::RunFileError;

/// What the file holds, in its messages.
const WHAT: &str = "the trajectory";

/// The bound of the trajectory file of a run of `scenario` (see [`run_csv`]).
pub fn trajectory_bound<G: RecordGroup>(scenario: &Scenario<G>) -> Bound {
    run_csv(WHAT, scenario)
}

/// Reads the trajectory file at `path` of a run of `scenario`.
pub fn read_csv<G: RecordGroup>(path: &Path, scenario: &Scenario<G>) -> Result<Table<G>, CsvError> {
    let rows = StepRows::open(path, trajectory_bound(scenario), G::CSV_HEADER)?;
    let mut table: Table<G> = AgentSteps::try_filled(scenario, G::Row::default(), WHAT)?;
    let (steps, agents) = (table.len(), table.ids.len());
    rows.read(steps, agents, |step, agent, text| {
        let parsed = parse_row::<G>(text, step, &table.ids[agent], table.time(step))?;
        table[agent][step] = parsed;
        Ok(())
    })?;
    Ok(table)
}

/// Reads `plant.csv` at `path` of a run of `scenario` with bodies: every vehicle's
/// measured pose and applied twist per step, in a table of every agent (the
/// reference, which has no body and no row, keeps the default row).
pub fn read_plant_csv<G: RecordGroup>(
    path: &Path,
    scenario: &Scenario<G>,
) -> Result<Table<G>, CsvError> {
    const PLANT: &str = "the bodies' record";
    let header = super::csv::plant_header::<G>();
    let rows = StepRows::open(path, run_csv(PLANT, scenario), &header)?;
    let mut table: Table<G> = AgentSteps::try_filled(scenario, G::Row::default(), PLANT)?;
    let (steps, vehicles) = (table.len(), table.ids.len() - 1);
    rows.read(steps, vehicles, |step, k, text| {
        let parsed = parse_row::<G>(text, step, &table.ids[k + 1], table.time(step))?;
        table[k + 1][step] = parsed;
        Ok(())
    })?;
    Ok(table)
}

/// One row, which must be agent `id` at `step` and time `t`.
fn parse_row<G: RecordGroup>(text: &str, step: usize, id: &str, t: f64) -> Result<G::Row, String> {
    let fields: Vec<&str> = text.split(',').collect();
    let expected = 3 + G::COLUMNS.len();
    if fields.len() != expected {
        return Err(format!(
            "expected {expected} fields, found {}",
            fields.len()
        ));
    }
    let (s, time, got_id, values) = (fields[0], fields[1], fields[2], &fields[3..]);
    if s != step.to_string() || got_id != id {
        return Err(format!(
            "expected step {step} of {id:?}, found step {s:?} of {got_id:?}"
        ));
    }
    let number = |name: &str, v: &str| -> Result<f64, String> {
        match v.parse::<f64>() {
            Ok(f) if f.is_finite() => Ok(f),
            _ => Err(format!("{name} = {v:?} is not a finite number")),
        }
    };
    let time = number("t", time)?;
    if time.to_bits() != t.to_bits() {
        return Err(format!(
            "t = {time} is not the scenario's time of step {step} ({t})"
        ));
    }
    let values = G::COLUMNS
        .iter()
        .zip(values)
        .map(|(name, v)| number(name, v))
        .collect::<Result<Vec<f64>, String>>()?;
    G::parse_row(&values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Row, Rows, Trajectory, write_csv};
    use formation_lie::Se2;
    use std::path::PathBuf;

    const SCENARIO: &str = r#"
name = "csv-read"
t0 = 0.0
tf = 0.05
dt = 0.01
[law]
kind = "switching"
[reference]
pose = { x = 0.0, y = 0.0, theta = 1.0471975511965976 }
twist = { vx = 1.0, vy = 0.0, omega = -0.15 }
[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = -4.0, y = 4.0, theta = 0.3 }
desired = { x = -1.0, y = 2.0, theta = 0.0 }
"#;

    fn scenario() -> Scenario<Se2> {
        formation_core::scenario::parse(SCENARIO, Path::new("csv-read.toml")).expect("scenario")
    }

    fn written(dir: &Path, s: &Scenario<Se2>) -> (PathBuf, Trajectory<Se2>) {
        let trajectory = formation_core::sim::simulate(s);
        let path = dir.join("trajectory.csv");
        let mut bytes = Vec::new();
        write_csv(&trajectory, &mut bytes).expect("csv");
        std::fs::write(&path, bytes).expect("write");
        (path, trajectory)
    }

    #[test]
    fn a_written_trajectory_reads_back_as_written() {
        let dir = tempfile::tempdir().expect("dir");
        let s = scenario();
        let (path, trajectory) = written(dir.path(), &s);
        let back = read_csv(&path, &s).expect("read back");
        assert_eq!(back.ids, trajectory.ids);
        for agent in 0..back.ids.len() {
            for step in 0..Rows::len(&trajectory) {
                let (a, b) = (back.row(agent, step), trajectory.row(agent, step));
                let bits = |r: Row| {
                    [r.x, r.y, r.theta, r.twist.vx, r.twist.vy, r.twist.omega].map(f64::to_bits)
                };
                assert_eq!(bits(a), bits(b), "agent {agent} step {step}");
                assert_eq!(
                    Rows::time(&back, step).to_bits(),
                    Rows::time(&trajectory, step).to_bits()
                );
            }
        }
    }

    #[test]
    fn a_row_out_of_place_or_a_short_file_names_the_line() {
        let dir = tempfile::tempdir().expect("dir");
        let s = scenario();
        let (path, _) = written(dir.path(), &s);
        let text = std::fs::read_to_string(&path).expect("text");
        let mut lines: Vec<&str> = text.lines().collect();
        lines.swap(2, 3);
        std::fs::write(&path, lines.join("\n")).expect("write");
        let e = read_csv(&path, &s).expect_err("swapped rows");
        assert!(
            e.to_string()
                .contains("trajectory.csv:3: expected step 0 of \"v1\""),
            "{e}"
        );
        std::fs::write(&path, text.lines().take(4).collect::<Vec<_>>().join("\n")).expect("cut");
        let e = read_csv(&path, &s).expect_err("short");
        assert!(
            e.to_string().contains(":5: the file ends after 3 rows"),
            "{e}"
        );
        assert!(e.is_bad_input());
    }

    #[test]
    fn an_se3_trajectory_reads_back_with_every_bit_and_its_quaternions_checked() {
        use formation_core::scenario::AnyScenario;
        use formation_lie::Se3;
        let dir = tempfile::tempdir().expect("dir");
        let file = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/se3-helix-4.toml"
        ));
        let Ok(AnyScenario::Se3(s)) = formation_core::scenario::load_any(file) else {
            panic!("an SE(3) scenario");
        };
        let trajectory: Trajectory<Se3> = formation_core::sim::simulate(&s);
        let path = dir.path().join("trajectory.csv");
        let mut bytes = Vec::new();
        write_csv(&trajectory, &mut bytes).expect("csv");
        std::fs::write(&path, &bytes).expect("write");
        let back = read_csv(&path, &s).expect("read back");
        let bits = |r: crate::Row3| {
            let mut b = Vec::new();
            b.extend(r.p.map(f64::to_bits));
            b.extend(r.q.map(f64::to_bits));
            b.extend(r.twist.v.map(f64::to_bits));
            b.extend(r.twist.w.map(f64::to_bits));
            b
        };
        for agent in 0..back.ids.len() {
            for step in 0..Rows::len(&trajectory) {
                assert_eq!(
                    bits(back.row(agent, step)),
                    bits(trajectory.row(agent, step)),
                    "agent {agent} step {step}"
                );
            }
        }
        // v1's qw at step 0 (line 3) scaled off the unit sphere.
        let text = String::from_utf8(bytes).expect("utf-8");
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut fields: Vec<String> = lines[2].split(',').map(str::to_string).collect();
        fields[6] = (fields[6].parse::<f64>().expect("qw") * 1.01).to_string();
        lines[2] = fields.join(",");
        std::fs::write(&path, lines.join("\n")).expect("write");
        let e = read_csv(&path, &s).expect_err("not a unit quaternion");
        assert!(
            e.to_string()
                .contains("trajectory.csv:3: the quaternion (qw, qx, qy, qz) has norm"),
            "{e}"
        );
        // An SE(2) file is not an SE(3) trajectory.
        let se2 = scenario();
        let (se2_path, _) = written(dir.path(), &se2);
        let e = read_csv(&se2_path, &s).expect_err("SE(2) header");
        assert!(
            e.to_string()
                .contains("expected the header \"step,t,id,x,y,z,"),
            "{e}"
        );
    }
}
