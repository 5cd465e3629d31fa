//! Test only: corrupts one outgoing sample the way `--misbehave` asks, so that tests
//! can prove receivers reject it (tests/bad_samples.rs).

use crate::config::{BadSample, Misbehave};
use formation_runtime::transport::StateMsg;

/// Corrupts the state of the planned step if `batch` holds it (journal and shared
/// memory then both carry the bad sample), or returns a stale sample to publish
/// after the batch (shared memory only) for [`BadSample::Backwards`].
pub fn apply(plan: Option<Misbehave>, batch: &mut [StateMsg]) -> Option<StateMsg> {
    let plan = plan?;
    let i = batch.iter().position(|m| m.step == plan.step)?;
    match plan.kind {
        BadSample::NonFinite => batch[i].x = f64::NAN,
        BadSample::NotRigid => batch[i].cos = 2.0,
        BadSample::WrongLayout => batch[i].layout ^= 0xdead,
        BadSample::Backwards => {
            let mut stale = batch[i];
            stale.step = stale.step.saturating_sub(5);
            return Some(stale);
        }
    }
    None
}
