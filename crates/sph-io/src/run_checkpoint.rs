//! `checkpoint.bin`: the last checkpoint of a run and the scene it belongs to, so that
//! `sph resume DIR` can rebuild the simulation and continue it; `checkpoint.prev.bin`, the one
//! before it.
//!
//! Layout: the 8 bytes [`MAGIC`], the CRC-32 (IEEE, little-endian) of the rest, then a
//! [postcard](https://docs.rs/postcard) encoding of [`RunCheckpoint`]. Written atomically and
//! durably ([`write_atomic`]: a killed run or a crashed node leaves the previous checkpoint or
//! the new one, never half of one). Before a new checkpoint is written, the current one, if
//! its checksum holds, becomes `checkpoint.prev.bin`; `sph resume` falls back to it, saying
//! so, when the newest is missing, truncated or fails its checksum
//! ([`RunCheckpoint::read_latest`]).

use crate::atomic::write_atomic;
use serde::{Deserialize, Serialize};
use sph_core::checkpoint::Checkpoint;
use std::path::{Path, PathBuf};

/// File name of the checkpoint in a run's folder.
pub const FILE: &str = "checkpoint.bin";

/// File name of the checkpoint before it.
pub const PREVIOUS: &str = "checkpoint.prev.bin";

/// The first bytes of a checkpoint file.
pub const MAGIC: &[u8; 8] = b"sphckpt\0";

/// The payload of checkpoint bytes whose magic and checksum hold, or what is wrong.
fn payload(bytes: &[u8]) -> Result<&[u8], String> {
    let Some((head, rest)) = bytes.split_at_checked(MAGIC.len() + 4) else {
        return Err(format!("{} bytes: truncated", bytes.len()));
    };
    if &head[..MAGIC.len()] != MAGIC {
        return Err("not a checkpoint of this version (no checkpoint header)".into());
    }
    let stored = u32::from_le_bytes(head[MAGIC.len()..].try_into().expect("4 bytes"));
    let actual = crc32fast::hash(rest);
    if stored != actual {
        return Err(format!(
            "truncated or corrupt: its checksum is {actual:08x}, the header says {stored:08x}"
        ));
    }
    Ok(rest)
}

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
    /// Writes `dir/checkpoint.bin` atomically and durably, keeping the one it replaces, if
    /// sound, as `dir/checkpoint.prev.bin`.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let body = postcard::to_allocvec(self).expect("checkpoints serialise");
        let mut bytes = Vec::with_capacity(MAGIC.len() + 4 + body.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
        bytes.extend_from_slice(&body);
        let path = dir.join(FILE);
        if std::fs::read(&path).is_ok_and(|old| payload(&old).is_ok()) {
            std::fs::rename(&path, dir.join(PREVIOUS))?;
        }
        write_atomic(&path, &bytes)
    }

    /// Reads `dir/checkpoint.bin`, or when it is missing, truncated or corrupt,
    /// `dir/checkpoint.prev.bin`; the second value then says why the newest was passed over.
    pub fn read_latest(dir: &Path) -> Result<(Self, Option<String>), String> {
        match Self::read_file(dir, FILE) {
            Ok(c) => Ok((c, None)),
            Err(newest) => match Self::read_file(dir, PREVIOUS) {
                Ok(c) => {
                    let why = format!(
                        "{newest}; resuming from the checkpoint before it, {PREVIOUS} (t = {} s, step {})",
                        c.time, c.step
                    );
                    Ok((c, Some(why)))
                }
                Err(_) => Err(newest),
            },
        }
    }

    /// Reads `dir/checkpoint.bin`.
    pub fn read(dir: &Path) -> Result<Self, String> {
        Self::read_file(dir, FILE)
    }

    fn read_file(dir: &Path, name: &str) -> Result<Self, String> {
        let path = dir.join(name);
        let bytes = std::fs::read(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                format!(
                    "{} holds no checkpoint ({name}): a run writes one when its scene sets output.checkpoint",
                    dir.display()
                )
            } else {
                format!("cannot read {}: {e}", path.display())
            }
        })?;
        let body = payload(&bytes).map_err(|e| format!("{} is {e}", path.display()))?;
        let file: RunCheckpoint = postcard::from_bytes(body).map_err(|e| {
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
