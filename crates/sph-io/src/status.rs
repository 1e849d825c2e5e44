//! The first output error of a run, reported by the runner after the step that hit it.

use bevy_ecs::resource::Resource;

/// `None` while every write succeeded.
#[derive(Resource, Debug, Default, Clone)]
pub struct OutputStatus {
    /// The first failure: what was written and why it failed.
    pub error: Option<String>,
}

impl OutputStatus {
    /// Records `err` for `what` unless an earlier error is already recorded.
    pub fn fail(&mut self, what: &std::path::Path, err: impl std::fmt::Display) {
        if self.error.is_none() {
            self.error = Some(format!("cannot write {}: {err}", what.display()));
        }
    }
}
