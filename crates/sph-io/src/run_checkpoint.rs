//! `checkpoint.bin`: the last checkpoint of a run and the scene it belongs to, so that
//! `sph resume DIR` can rebuild the simulation and continue it.
//!
//! Layout: a [postcard](https://docs.rs/postcard) encoding of [`RunCheckpoint`], written
//! atomically (a killed run leaves the previous checkpoint or the new one, never half of one).

use crate::atomic::write_atomic;
use serde::{Deserialize, Serialize};
use sph_core::checkpoint::Checkpoint;
use std::path::{Path, PathBuf};

/// File name of the checkpoint in a run's folder.
pub const FILE: &str = "checkpoint.bin";

/// A checkpoint with what it takes to rebuild its simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunCheckpoint {
    /// The resolved scene (defaults and overrides applied), as RON.
    pub scene: String,
    /// The scene file the run was started from (for messages and the summary).
    pub scene_file: String,
    /// The folder relative paths of the scene are read from.
    pub base_dir: Option<PathBuf>,
    /// Simulated time of the checkpoint (s).
    pub time: f64,
    /// Steps done at the checkpoint.
    pub step: u64,
    /// The simulation's carried state.
    pub state: Checkpoint,
}

impl RunCheckpoint {
    /// Writes `dir/checkpoint.bin` atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let bytes = postcard::to_allocvec(self).expect("checkpoints serialise");
        write_atomic(&dir.join(FILE), &bytes)
    }

    /// Reads `dir/checkpoint.bin`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join(FILE);
        let bytes = std::fs::read(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                format!(
                    "{} holds no checkpoint ({FILE}): a run writes one when its scene sets output.checkpoint",
                    dir.display()
                )
            } else {
                format!("cannot read {}: {e}", path.display())
            }
        })?;
        let file: RunCheckpoint = postcard::from_bytes(&bytes).map_err(|e| {
            format!(
                "{} is not a checkpoint of this version: {e}",
                path.display()
            )
        })?;
        if file.state.format != sph_core::checkpoint::FORMAT {
            return Err(format!(
                "{} has checkpoint format {} (this build reads format {})",
                path.display(),
                file.state.format,
                sph_core::checkpoint::FORMAT
            ));
        }
        Ok(file)
    }
}
