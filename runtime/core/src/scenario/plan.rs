//! The run plan: the validated scenario as a launcher hands it to its agents, so that
//! each agent reads it in a fraction of the time the TOML takes.
//!
//! Every agent needs the whole tree (its limits, its children, the monitor's streams),
//! so with one TOML parse per agent a launch of N agents parsed N files of N vehicles:
//! at 1024 agents, about 10 ms each, ten seconds of CPU of the start-up. The plan is
//! the [`Scenario`] model itself as JSON (floats in the shortest form that reads back
//! to the same bits), written once by the launcher after validating the file, and
//! read without validating again. It lives in the run's own folder (mode 0700), next
//! to the journals; it is not an input format.

use super::model::{AnyScenario, Scenario};
use crate::bounded_read::{ReadError, bounds, read_bytes};
use formation_lie::{LieGroup, Se2, Se3};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::Path;

/// A group whose scenarios have a plan. An SE(2) plan is the bare scenario JSON (as
/// it always was); any other group's is wrapped in an object keyed by the group's
/// name, `{"SE3":{...}}`, which [`load_plan_any`] recognises by its first bytes.
pub trait PlanGroup:
    LieGroup<Tangent: Serialize + DeserializeOwned> + Serialize + DeserializeOwned
{
    /// The key of the wrapper (`None`: not wrapped).
    const TAG: Option<&'static str>;
}

/// The wrapper of a tagged plan.
#[derive(serde::Deserialize)]
struct Tagged3 {
    #[serde(rename = "SE3")]
    scenario: Scenario<Se3>,
}

/// Why a plan could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    #[error("{}: cannot write the run plan: {source}", path.display())]
    Write {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    /// The file could not be read (see [`bounded_read`](crate::bounded_read)).
    #[error(transparent)]
    Unreadable(#[from] ReadError),
    #[error("{}: cannot read the run plan: {detail}", path.display())]
    Read {
        path: std::path::PathBuf,
        detail: String,
    },
}

/// The plan of `scenario`, as written by [`write_plan`].
pub fn plan_text<G: PlanGroup>(scenario: &Scenario<G>) -> String {
    // The model has no map keys and only finite floats (validated): it always serializes.
    let json = serde_json::to_string(scenario).unwrap_or_default();
    match G::TAG {
        None => json,
        Some(tag) => format!("{{\"{tag}\":{json}}}"),
    }
}

/// Writes the plan of `scenario` to `path` (whole, then renamed into place, so that
/// an agent never reads half of it).
pub fn write_plan<G: PlanGroup>(scenario: &Scenario<G>, path: &Path) -> Result<(), PlanError> {
    let fail = |source| PlanError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut staged = path.as_os_str().to_owned();
    staged.push(".part");
    std::fs::write(&staged, plan_text(scenario)).map_err(fail)?;
    std::fs::rename(&staged, path).map_err(fail)
}

/// Reads an SE(2) plan written by [`write_plan`].
pub fn load_plan(path: &Path) -> Result<Scenario<Se2>, PlanError> {
    match load_plan_any(path)? {
        AnyScenario::Se2(s) => Ok(s),
        AnyScenario::Se3(_) => Err(PlanError::Read {
            path: path.to_path_buf(),
            detail: "the plan of an SE(3) scenario, where SE(2) was expected".into(),
        }),
    }
}

/// Reads a plan written by [`write_plan`] on the group it was written for.
pub fn load_plan_any(path: &Path) -> Result<AnyScenario, PlanError> {
    let fail = |detail: String| PlanError::Read {
        path: path.to_path_buf(),
        detail,
    };
    let bytes = read_bytes(path, &bounds::RUN_PLAN)?;
    // UTF-8 checked once for the whole text, not string by string (each of a run's
    // agents reads the whole plan: the cheaper, the sooner a large run starts).
    let text = std::str::from_utf8(&bytes).map_err(|e| fail(format!("not UTF-8: {e}")))?;
    if text.starts_with("{\"SE3\":") {
        let tagged: Tagged3 = serde_json::from_str(text).map_err(|e| fail(e.to_string()))?;
        return Ok(AnyScenario::Se3(tagged.scenario));
    }
    serde_json::from_str(text)
        .map(AnyScenario::Se2)
        .map_err(|e| fail(e.to_string()))
}
