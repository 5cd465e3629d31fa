//! The files and folders a run of `simulate`, `launch` or `study` writes, so that a new run
//! into the same folder removes the previous run's before it starts (and never
//! anything else).

use crate::study::{STUDY_CSV, STUDY_SVG};
use formation_runtime::record::atomic::temporary_name;
use formation_runtime::record::mcap;
use formation_runtime::record::{INPUTS_FILE, OUTPUT_FILES, PLANT_FILE};
use std::io;
use std::path::Path;

/// Files written by `launch` besides the record's [`OUTPUT_FILES`].
const LAUNCH_FILES: [&str; 6] = [
    INPUTS_FILE,
    "agents.json",
    "run.json",
    "launch.json",
    "supervision.json",
    "scenario.toml",
];

/// Files written on request (`--mcap`) by `simulate`, `launch` and `export`, by a
/// run whose vehicles have bodies (`plant.csv`), and by `study`.
const RECORD_FILES: [&str; 4] = [mcap::FILE_NAME, PLANT_FILE, STUDY_CSV, STUDY_SVG];

/// Folders written by `launch` (the agents' logs and journals) and by `replay` (its
/// outputs' default folder).
const LAUNCH_FOLDERS: [&str; 3] = ["logs", "journal", "replay"];

/// Removes what a previous run left in `dir`: its outputs, their temporary files
/// (of a run that died while writing) and launch's folders. Other files stay.
pub fn clear_previous_run(dir: &Path) -> io::Result<()> {
    for name in OUTPUT_FILES
        .iter()
        .chain(&LAUNCH_FILES)
        .chain(&RECORD_FILES)
    {
        let path = dir.join(name);
        // `NAME.tmp` is the temporary name older versions used (agents.json.tmp).
        let legacy = dir.join(format!("{name}.tmp"));
        for p in [temporary_name(&path), legacy, path] {
            remove(&p, |p| std::fs::remove_file(p))?;
        }
    }
    for name in LAUNCH_FOLDERS {
        remove(&dir.join(name), |p| std::fs::remove_dir_all(p))?;
    }
    Ok(())
}

fn remove(path: &Path, how: fn(&Path) -> io::Result<()>) -> io::Result<()> {
    match how(path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(io::Error::new(
            e.kind(),
            format!("cannot remove the previous run's {}: {e}", path.display()),
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearing_removes_known_outputs_and_keeps_other_files() {
        let dir = tempfile::tempdir().expect("temp dir");
        let d = dir.path();
        for name in [
            "report.json",
            "run.mcap",
            ".run.mcap.tmp",
            ".trajectory.csv.tmp",
            "agents.json.tmp",
            "notes.txt",
        ] {
            std::fs::write(d.join(name), "x").expect("write");
        }
        std::fs::create_dir_all(d.join("logs")).expect("logs");
        std::fs::write(d.join("logs/v1.log"), "x").expect("log");
        clear_previous_run(d).expect("clearing");
        let mut left: Vec<String> = std::fs::read_dir(d)
            .expect("list")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["notes.txt"]);
    }
}
