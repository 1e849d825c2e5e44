//! `sph render DIR`: PNG pictures of a run's VTK frames (particles coloured by a field, with
//! a colour bar, the time and axes in metres), PNG plots of its probe series, and with
//! `--video` an MP4 assembled by `ffmpeg` when it is installed.

use crate::progress::Progress;
use crate::{EXIT_OK, bad_input};
use clap::Args;
use sph_io::picture::{FIELDS, draw_frame};
use sph_io::vtk::{read_collection, read_frame};
use sph_validate::{Curve, Plot};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Arguments of `sph render`.
#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// The output folder of a run (it holds frames.pvd).
    pub dir: PathBuf,
    /// Field the fluid is coloured by: pressure, density, speed, kind, material, id, or a
    /// model-owned scalar field written to the frames (`temperature`).
    #[arg(long, default_value = "pressure")]
    field: String,
    /// Values at the two ends of the colour bar, LO,HI (default: the fluid's range over all frames).
    #[arg(long, value_name = "LO,HI", value_delimiter = ',', num_args = 2)]
    range: Option<Vec<f64>>,
    /// Width of the pictures in pixels.
    #[arg(long, default_value_t = 1000)]
    width: u32,
    /// Assemble the pictures into DIR/render/frames.mp4 with ffmpeg.
    #[arg(long)]
    video: bool,
    /// Frames per second of the video.
    #[arg(long, default_value_t = 20)]
    fps: u32,
    /// Print nothing but errors.
    #[arg(long)]
    quiet: bool,
}

/// How to get ffmpeg when it is missing.
pub const FFMPEG_HELP: &str = "ffmpeg is not installed (not found on PATH): install it (Debian/Ubuntu `apt install ffmpeg`, macOS `brew install ffmpeg`, Windows and others https://ffmpeg.org/download.html), then run `sph render DIR --video` again";

/// Draws the pictures and plots; see the module documentation.
pub fn render(args: &RenderArgs) -> u8 {
    match render_all(args) {
        Ok(()) => EXIT_OK,
        Err(e) => bad_input(e),
    }
}

fn render_all(args: &RenderArgs) -> Result<(), String> {
    if !(300..=4000).contains(&args.width) {
        return Err(format!(
            "--width {}: expected 300 <= width <= 4000",
            args.width
        ));
    }
    if !(1..=240).contains(&args.fps) {
        return Err(format!("--fps {}: expected 1 <= fps <= 240", args.fps));
    }
    let range = match args.range.as_deref() {
        Some(&[lo, hi]) if lo.is_finite() && hi.is_finite() && hi > lo => Some((lo, hi)),
        Some(r) => {
            return Err(format!(
                "--range {r:?}: expected LO,HI, two finite values with HI > LO"
            ));
        }
        None => None,
    };
    let dir = &args.dir;
    let pvd = dir.join("frames.pvd");
    if !pvd.exists() {
        return Err(format!(
            "{} has no frames.pvd: sph render draws the VTK frames of a run (a scene with outputs: [Vtk()])",
            dir.display()
        ));
    }
    let frames = read_collection(&pvd)?;
    // A name other than the built-in ones is a model-owned field the frames must hold.
    if !FIELDS.contains(&args.field.as_str())
        && let Some((t, file)) = frames.first()
        && read_frame(&dir.join(file), *t, &args.field).is_err()
    {
        return Err(format!(
            "--field {}: expected one of {}, or a model-owned scalar field that the frames hold (the first frame, {}, has none of that name)",
            args.field,
            FIELDS.join(", "),
            file
        ));
    }
    let out = dir.join("render");
    // The colour range over every frame, so that the pictures of a video agree: a first
    // pass reads every frame, the second draws each.
    let range = match range {
        Some(r) => Some(r),
        None => {
            let mut progress = Progress::counting(frames.len(), args.quiet);
            let mut all: Option<(f64, f64)> = None;
            for (i, (t, file)) in frames.iter().enumerate() {
                let frame = read_frame(&dir.join(file), *t, &args.field)?;
                if let Some((lo, hi)) = frame.fluid_range() {
                    all = Some(all.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
                }
                progress.count(i + 1, "frames read for the colour range");
            }
            progress.finish();
            all
        }
    };
    let _ = std::fs::remove_dir_all(&out);
    let mut progress = Progress::counting(frames.len(), args.quiet);
    for (i, (t, file)) in frames.iter().enumerate() {
        let frame = read_frame(&dir.join(file), *t, &args.field)?;
        let png = out.join(format!("frame_{i:06}.png"));
        draw_frame(&png, &frame, &args.field, range, args.width)?;
        progress.count(i + 1, "frames drawn");
    }
    progress.finish();
    let plots = draw_probes(dir, &out.join("probes"))?;
    if !args.quiet {
        eprintln!(
            "drew {} frames and {plots} probe plots into {}",
            frames.len(),
            out.display()
        );
    }
    if args.video {
        video(&out, args.fps, args.quiet)?;
    }
    Ok(())
}

/// Draws every `DIR/probes/*.csv` as a plot of its columns against time.
fn draw_probes(dir: &Path, out: &Path) -> Result<usize, String> {
    let log = sph_validate::metrics::read_probes(dir)?;
    for series in &log.series {
        let name = &series.name;
        let curves: Vec<Curve> = (1..series.columns.len())
            .take(12)
            .map(|k| {
                let points = series.rows.iter().map(|r| (r[0], r[k])).collect();
                Curve::line(series.columns[k].as_str(), points)
            })
            .collect();
        let plot = Plot {
            file: format!("{name}.png"),
            title: format!("{name} (probes/{name}.csv)"),
            x_label: "t (s)".into(),
            y_label: if series.columns.len() == 2 {
                series.columns[1].clone()
            } else {
                "value".into()
            },
            curves,
            log_y: false,
        };
        std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
        sph_validate::report::draw(&out.join(&plot.file), &plot)?;
    }
    Ok(log.series.len())
}

/// Assembles `out/frame_NNNNNN.png` into `out/frames.mp4`, or says how to get ffmpeg.
fn video(out: &Path, fps: u32, quiet: bool) -> Result<(), String> {
    let found = Command::new("ffmpeg").arg("-version").output().is_ok();
    if !found {
        return Err(format!(
            "{FFMPEG_HELP}; the pictures are in {}",
            out.display()
        ));
    }
    let mp4 = out.join("frames.mp4");
    let status = Command::new("ffmpeg")
        .args([
            "-y",
            "-loglevel",
            "error",
            "-framerate",
            &fps.to_string(),
            "-i",
        ])
        .arg(out.join("frame_%06d.png"))
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
        ])
        .arg(&mp4)
        .status()
        .map_err(|e| format!("ffmpeg: {e}"))?;
    if !status.success() {
        return Err(format!("ffmpeg failed ({status}) making {}", mp4.display()));
    }
    if !quiet {
        eprintln!("video: {}", mp4.display());
    }
    Ok(())
}
