//! Probe series as CSV files `probes/NAME.csv`: a header line, then one row per sample,
//! time first. Rows are appended and flushed after every step that sampled, so a run that
//! stops early keeps every sample taken.

use crate::status::OutputStatus;
use bevy_ecs::prelude::*;
use sph_core::probes::ProbeLog;
use std::io::Write;
use std::path::PathBuf;

/// Rows already written, per series.
#[derive(Resource, Debug)]
pub struct ProbeFiles {
    dir: PathBuf,
    written: Vec<usize>,
}

impl ProbeFiles {
    /// Probe files under `run_dir/probes`.
    pub fn new(run_dir: PathBuf) -> Self {
        ProbeFiles {
            dir: run_dir.join("probes"),
            written: Vec::new(),
        }
    }
}

fn format_row(row: &[f64]) -> String {
    let cells: Vec<String> = row.iter().map(|x| format!("{x:.9e}")).collect();
    cells.join(",") + "\n"
}

/// Appends the rows sampled since the last call.
pub fn write_probe_rows(
    log: Option<Res<ProbeLog>>,
    mut files: ResMut<ProbeFiles>,
    mut status: ResMut<OutputStatus>,
) {
    let Some(log) = log else { return };
    if status.error.is_some() {
        return;
    }
    let files = &mut *files;
    files.written.resize(log.series.len(), usize::MAX);
    for (k, series) in log.series.iter().enumerate() {
        let path = files.dir.join(format!("{}.csv", series.name));
        let new = files.written[k] == usize::MAX;
        let from = if new { 0 } else { files.written[k] };
        if !new && from == series.rows.len() {
            continue;
        }
        let result = (|| -> std::io::Result<()> {
            std::fs::create_dir_all(&files.dir)?;
            let mut f = std::fs::OpenOptions::new()
                .create(true)
                .append(!new)
                .write(true)
                .truncate(new)
                .open(&path)?;
            let mut text = String::new();
            if new {
                text.push_str(&series.columns.join(","));
                text.push('\n');
            }
            for row in &series.rows[from..] {
                text.push_str(&format_row(row));
            }
            f.write_all(text.as_bytes())?;
            f.flush()
        })();
        match result {
            Ok(()) => files.written[k] = series.rows.len(),
            Err(e) => {
                status.fail(&path, e);
                return;
            }
        }
    }
}
