//! Test only: corrupts one outgoing sample the way `--misbehave` asks, so that tests
//! can prove receivers reject it (tests/bad_samples.rs).

use crate::config::{BadSample, Misbehave};
use formation_runtime::transport::{Spoil, StateSample};

/// Corrupts the state of the planned step if `batch` holds it (journal and shared
/// memory then both carry the bad sample), or returns a stale sample to publish
/// after the batch (shared memory only) for [`BadSample::Backwards`].
pub fn apply<M: StateSample>(plan: Option<Misbehave>, batch: &mut [M]) -> Option<M> {
    let plan = plan?;
    let i = batch.iter().position(|m| m.step() == plan.step)?;
    let spoil = match plan.kind {
        BadSample::NonFinite => Spoil::NonFinite,
        BadSample::NotRigid => Spoil::NotRigid,
        BadSample::WrongLayout => Spoil::WrongLayout,
        BadSample::Backwards => {
            let stale = batch[i];
            return Some(stale.with_step(stale.step().saturating_sub(5)));
        }
    };
    batch[i] = batch[i].spoiled(spoil);
    None
}
