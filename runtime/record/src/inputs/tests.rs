use super::*;
use formation_lie::Se2;
use std::path::{Path, PathBuf};

const SCENARIO: &str = r#"
name = "inputs-read"
t0 = 0.0
tf = 0.02
dt = 0.01
[law]
kind = "switching"
[reference]
pose = { x = 0.0, y = 0.0, theta = 1.0 }
twist = { vx = 1.0, vy = 0.0, omega = -0.15 }
[[vehicles]]
id = "v1"
parent = "reference"
pose = { x = -4.0, y = 4.0, theta = 0.3 }
desired = { x = -1.0, y = 2.0, theta = 0.0 }
"#;

fn scenario() -> Scenario<Se2> {
    formation_core::scenario::parse(SCENARIO, Path::new("inputs-read.toml")).expect("scenario")
}

/// Steps 0, 1, 2 of the reference and v1: every kind of input once.
fn sample() -> Inputs {
    Inputs {
        per_agent: vec![
            vec![Input::Clock, Input::Clock, Input::Missing],
            vec![
                Input::Initial,
                Input::Parent {
                    step: 2,
                    age_ns: 123_456,
                },
                Input::CoastedWhileDown,
            ],
        ],
        // Taken from the stream at these scenario times (ns); the missing state and one
        // read from a journal have none.
        received: vec![
            vec![2_500_000, 12_500_000, NOT_RECEIVED],
            vec![NOT_RECEIVED, 17_500_000, 31_000_000],
        ],
    }
}

fn written(dir: &Path, inputs: &Inputs) -> (PathBuf, String) {
    let ids = ["reference".to_string(), "v1".to_string()];
    let mut bytes = Vec::new();
    write_inputs(&ids, 3, inputs, &mut bytes).expect("write");
    let path = dir.join(INPUTS_FILE);
    std::fs::write(&path, &bytes).expect("write the file");
    (path, String::from_utf8(bytes).expect("text"))
}

#[test]
fn a_written_record_reads_back_as_written() {
    let dir = tempfile::tempdir().expect("dir");
    let (path, text) = written(dir.path(), &sample());
    assert_eq!(
        text,
        "step,id,input,input_step,input_age_ns,received_ns\n0,reference,clock,,,2500000\n\
         0,v1,initial,,,\n1,reference,clock,,,12500000\n1,v1,parent,2,123456,17500000\n\
         2,reference,missing,,,\n2,v1,coasted,,,31000000\n"
    );
    assert_eq!(
        read_inputs(&path, &scenario()).expect("read back"),
        sample()
    );
}

#[test]
fn the_messages_sentinels_decode_to_their_inputs() {
    assert_eq!(
        Input::of_vehicle_message(NO_PARENT_SAMPLE, 0),
        Input::Initial
    );
    assert_eq!(
        Input::of_vehicle_message(COASTED_WHILE_DOWN, 0),
        Input::CoastedWhileDown
    );
    assert_eq!(
        Input::of_vehicle_message(7, 9),
        Input::Parent { step: 7, age_ns: 9 }
    );
}

/// The file with line `line` (1-based) replaced by `with`: the error it gives.
fn error_with(line: usize, with: &str) -> InputsError {
    let dir = tempfile::tempdir().expect("dir");
    let (path, text) = written(dir.path(), &sample());
    let mut lines: Vec<&str> = text.lines().collect();
    lines[line - 1] = with;
    std::fs::write(&path, lines.join("\n")).expect("rewrite");
    read_inputs(&path, &scenario()).expect_err(with)
}

#[test]
fn every_malformed_row_names_its_line_and_the_problem() {
    let cases = [
        (1, "step,id,input", ":1: expected the header"),
        (3, "0,v1,parent,1", ":3: expected 6 fields, found 4"),
        (3, "0,v1,parent,1,2", ":3: expected 6 fields, found 5"),
        (3, "0,v2,initial,,,", ":3: expected step 0 of \"v1\""),
        (3, "1,v1,initial,,,", ":3: expected step 0 of \"v1\""),
        (3, "0,v1,late,,,", ":3: input = \"late\" is none of"),
        (
            3,
            "0,v1,parent,x,1,",
            ":3: input_step = \"x\" is not a whole number",
        ),
        (
            3,
            "0,v1,parent,1,-5,",
            ":3: input_age_ns = \"-5\" is not a whole number",
        ),
        (
            3,
            "0,v1,parent,3,1,",
            ":3: input_step = 3 is beyond the run's last step 2",
        ),
        (
            3,
            "0,v1,initial,1,,",
            ":3: input_step and input_age_ns are only for",
        ),
        (3, "0,v1,clock,,,", ":3: v1 is a vehicle"),
        (3, "0,v1,coasted,,,", ":3: a vehicle cannot coast at step 0"),
        (
            2,
            "0,reference,parent,0,1,",
            ":2: the reference has no parent",
        ),
        (
            2,
            "0,reference,coasted,,,",
            ":2: the reference has no parent",
        ),
        (
            3,
            "0,v1,initial,,,soon",
            ":3: received_ns = \"soon\" is not a whole number",
        ),
        (
            3,
            "0,v1,initial,,,-1",
            ":3: received_ns = \"-1\" is not a whole number",
        ),
        (
            2,
            "0,reference,missing,,,5",
            ":2: a missing state has no received_ns",
        ),
    ];
    for (line, with, expected) in cases {
        let e = error_with(line, with);
        let text = e.to_string();
        assert!(
            text.contains("inputs.csv") && text.contains(expected),
            "{with:?}: {text}"
        );
        assert!(e.is_bad_input(), "{with:?}");
    }
}

#[test]
fn a_short_or_long_file_names_the_line() {
    let dir = tempfile::tempdir().expect("dir");
    let (path, text) = written(dir.path(), &sample());
    let s = scenario();
    std::fs::write(&path, text.lines().take(4).collect::<Vec<_>>().join("\n")).expect("cut");
    let e = read_inputs(&path, &s).expect_err("short");
    assert!(
        e.to_string().contains(":5: the file ends after 3 rows"),
        "{e}"
    );
    std::fs::write(&path, format!("{text}3,reference,clock,,,\n")).expect("long");
    let e = read_inputs(&path, &s).expect_err("long");
    assert!(e.to_string().contains(":8: more rows than"), "{e}");
    std::fs::write(&path, "").expect("empty");
    let e = read_inputs(&path, &s).expect_err("empty");
    assert!(e.to_string().contains(":1: the file is empty"), "{e}");
    let e = read_inputs(&dir.path().join("none.csv"), &s).expect_err("absent");
    assert!(
        e.to_string()
            .contains("none.csv: cannot read the run's inputs"),
        "{e}"
    );
    assert!(e.is_bad_input());
}

/// The same scenario with v1 a ROS 2 robot.
fn robots_scenario() -> Scenario<Se2> {
    let text = format!("{SCENARIO}ros2 = {{ namespace = \"/v1\" }}\n");
    formation_core::scenario::parse(&text, Path::new("inputs-robots.toml")).expect("scenario")
}

#[test]
fn a_robot_runs_pose_ages_are_added_as_a_last_column_and_read_back() {
    let dir = tempfile::tempdir().expect("dir");
    let (path, _) = written(dir.path(), &sample());
    let ages = PoseAges::from([("v1".to_string(), vec![None, Some(4_200_000), None])]);
    add_pose_ages(&path, &ages).expect("added");
    let text = std::fs::read_to_string(&path).expect("text");
    assert_eq!(
        text,
        "step,id,input,input_step,input_age_ns,received_ns,pose_age_ns\n\
         0,reference,clock,,,2500000,\n0,v1,initial,,,,\n1,reference,clock,,,12500000,\n\
         1,v1,parent,2,123456,17500000,4200000\n2,reference,missing,,,,\n\
         2,v1,coasted,,,31000000,\n"
    );
    // A run with robots reads with or without the column; the rest stays the same.
    assert_eq!(
        read_inputs(&path, &robots_scenario()).expect("read"),
        sample()
    );
    let other = tempfile::tempdir().expect("dir");
    let (plain, _) = written(other.path(), &sample());
    assert_eq!(
        read_inputs(&plain, &robots_scenario()).expect("read"),
        sample()
    );
    // Added once only; a run without robots has no such column; an age on the
    // reference's row is refused, naming the line.
    add_pose_ages(&path, &ages).expect_err("the column is there already");
    let e = read_inputs(&path, &scenario()).unwrap_err().to_string();
    assert!(e.contains(":1: expected the header"), "{e}");
    let on_reference = text.replace(
        "0,reference,clock,,,2500000,",
        "0,reference,clock,,,2500000,9",
    );
    std::fs::write(&path, on_reference).expect("write");
    let e = read_inputs(&path, &robots_scenario())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(":2: pose_age_ns = \"9\" on the row of an agent that is no robot"),
        "{e}"
    );
}
