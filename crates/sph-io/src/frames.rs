//! What the frame writers (VTK, CSV, pictures) share: the checks of their interval, their
//! run folder, and the removal of frames an interrupted run wrote after its checkpoint.

use crate::status::OutputStatus;
use sph_core::builder::{OutputInterval, RunDirectory, SimBuilder};
use sph_core::model::{BuildError, ParamError};
use sph_core::vector::Vector;
use std::path::{Path, PathBuf};

/// Removes `frame_NNNNNN.EXT` with `NNNNNN >= first` from `folder`.
pub fn remove_frames_from(folder: &Path, ext: &str, first: usize) -> std::io::Result<()> {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return Ok(());
    };
    for entry in entries {
        let path = entry?.path();
        let index = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_prefix("frame_"))
            .and_then(|n| n.strip_suffix(&format!(".{ext}")))
            .and_then(|n| n.parse::<usize>().ok());
        if index.is_some_and(|i| i >= first) {
            std::fs::remove_file(&path)?;
        }
    }
    Ok(())
}

/// Checks a frame writer's optional interval `every` (finite and > 0 when set).
pub fn check_frame_interval(every: Option<f64>) -> Result<(), ParamError> {
    match every {
        Some(e) => ParamError::check_above("every", e, 0.0),
        None => Ok(()),
    }
}

/// The run directory and interval of a frame writer (`every`, or the scene's output
/// interval); makes sure the output status exists.
pub fn frame_output<V: Vector>(
    b: &mut SimBuilder<V>,
    model: &str,
    every: Option<f64>,
) -> Result<(PathBuf, f64), BuildError> {
    let world = b.world_mut();
    let Some(dir) = world.get_resource::<RunDirectory>().map(|d| d.0.clone()) else {
        return Err(BuildError::Requires {
            model: model.into(),
            needs: "a run directory".into(),
        });
    };
    let every = every.unwrap_or(world.resource::<OutputInterval>().0);
    world.get_resource_or_insert_with(OutputStatus::default);
    b.land_on_multiples_of(every);
    Ok((dir, every))
}
