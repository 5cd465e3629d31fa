//! The run plan (the validated scenario the launcher hands its agents) reads back
//! to exactly the scenario it was written from.

use formation_core::scenario::{
    AnyScenario, Shape, generate, load_any, load_plan, parse, plan_text, write_plan,
};
use formation_lie::Se2;
use std::path::Path;

fn scenarios() -> Vec<formation_core::scenario::Scenario<Se2>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut all: Vec<_> = std::fs::read_dir(&dir)
        .expect("scenarios/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter_map(|p| match load_any(&p).unwrap_or_else(|e| panic!("{e}")) {
            AnyScenario::Se2(s) => Some(s),
            // Plans are written by `launch`, which runs SE(2) scenarios only so far.
            AnyScenario::Se3(_) => None,
        })
        .collect();
    for shape in [Shape::Binary, Shape::Random] {
        let text = generate(shape, 64, 7);
        all.push(parse(&text, Path::new("generated.toml")).expect("generated"));
    }
    all
}

/// Every f64 of a plan, by its bits, and everything else, as the plan's own text
/// (which writes each float in its shortest round-trip form).
#[test]
fn a_plan_reads_back_to_the_same_scenario_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let all = scenarios();
    assert!(all.len() > 5, "found {} scenarios", all.len());
    for s in all {
        let path = dir.path().join("plan.json");
        write_plan(&s, &path).expect("write");
        let back = load_plan(&path).expect("read");
        assert_eq!(back, s, "{}", s.name);
        assert_eq!(plan_text(&back), plan_text(&s), "{}", s.name);
        for (a, b) in s.vehicles.iter().zip(&back.vehicles) {
            for (x, y) in [
                (a.pose.x, b.pose.x),
                (a.pose.cos, b.pose.cos),
                (a.pose.sin, b.pose.sin),
                (a.desired.y, b.desired.y),
                (a.desired.sin, b.desired.sin),
            ] {
                assert_eq!(x.to_bits(), y.to_bits(), "{} {}", s.name, a.id);
            }
        }
        assert_eq!(s.dt.to_bits(), back.dt.to_bits());
    }
}

#[test]
fn a_damaged_plan_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("plan.json");
    std::fs::write(&path, "{\"name\": 3").expect("write");
    let e = load_plan(&path).expect_err("damaged").to_string();
    assert!(
        e.contains("plan.json") && e.contains("cannot read the run plan"),
        "{e}"
    );
    // A plan whose bytes are not UTF-8 (here in a string) says so.
    let good = plan_text(&scenarios()[0]);
    let mut bytes = good.clone().into_bytes();
    let at = good.find("\"name\":\"").expect("a name") + 8;
    bytes[at] = 0xff;
    std::fs::write(&path, &bytes).expect("write");
    let e = load_plan(&path).expect_err("not UTF-8").to_string();
    assert!(e.contains("plan.json") && e.contains("not UTF-8"), "{e}");
}
