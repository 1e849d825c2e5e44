//! Pictures of frames: particles as dots coloured by a field (viridis), walls in grey, with a
//! colour bar, the simulated time and axes in metres (the scale). 2D frames are drawn in the
//! x-y plane, 3D frames from the side (x-z, seen along y). Used by the [`PngOutput`] model
//! during a run and by `sph render` on the frames of a finished one.

use crate::atomic::write_atomic;
use crate::frames::{check_frame_interval, frame_output, remove_frames_from};
use crate::status::OutputStatus;
use bevy_ecs::prelude::*;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use serde::{Deserialize, Serialize};
use sph_core::builder::SimBuilder;
use sph_core::clock::SimClock;
use sph_core::model::{BuildError, Model, ParamError, Slot};
use sph_core::particles::Particles;
use sph_core::persist::PersistResource;
use sph_core::probes::Cadence;
use sph_core::schedule::SphSet;
use sph_core::vector::Vector;
use std::path::{Path, PathBuf};

/// DejaVu Sans, the font of every picture and plot (licence: `assets/fonts/DejaVu-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped font as plotters' `sans-serif` (no system font library needed).
pub fn register_font() -> Result<(), String> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "the shipped font does not load".to_string())
}

/// The fields a picture can be coloured by.
pub const FIELDS: [&str; 6] = ["pressure", "density", "speed", "kind", "material", "id"];

/// The unit of a field, for the colour bar.
fn unit(field: &str) -> &'static str {
    match field {
        "pressure" => " (Pa)",
        "density" => " (kg/m^3)",
        "speed" => " (m/s)",
        _ => "",
    }
}

/// One frame, as drawn: positions, kind (0 fluid, 1 wall) and the field of each particle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameData {
    /// Simulated time (s).
    pub time: f64,
    /// Positions (z = 0 in 2D).
    pub pos: Vec<[f64; 3]>,
    /// 0 for fluid, 1 for wall.
    pub kind: Vec<i32>,
    /// The field the particles are coloured by.
    pub value: Vec<f64>,
}

impl FrameData {
    /// The frame of the current particle state, coloured by `field` (one of [`FIELDS`]).
    pub fn of<V: Vector>(parts: &Particles<V>, time: f64, field: &str) -> Self {
        let n = parts.len();
        let value = (0..n)
            .map(|i| match field {
                "density" => parts.rho[i],
                "speed" => parts.vel[i].length(),
                "kind" => f64::from(u8::from(!parts.is_fluid(i))),
                "material" => parts.material_of(i) as f64,
                "id" => f64::from(parts.id[i]),
                _ => parts.p[i],
            })
            .collect();
        FrameData {
            time,
            pos: parts.pos.iter().map(|x| x.to_array3()).collect(),
            kind: (0..n).map(|i| i32::from(!parts.is_fluid(i))).collect(),
            value,
        }
    }

    /// The smallest and largest value over the fluid (`None` without fluid).
    pub fn fluid_range(&self) -> Option<(f64, f64)> {
        self.value
            .iter()
            .zip(&self.kind)
            .filter(|(v, k)| **k == 0 && v.is_finite())
            .fold(None, |r, (v, _)| match r {
                None => Some((*v, *v)),
                Some((lo, hi)) => Some((lo.min(*v), hi.max(*v))),
            })
    }
}

/// The labels of a colour bar over `lo..hi`, all in one format: exponent form (three
/// significant digits) when the bar's largest magnitude is 1e4 or more or below 1e-2, else
/// fixed with the decimals that give it three significant digits (`2.50e4` beside `5.00e3`,
/// or `5000` beside `2500`, never `2.50e4` beside `5000.000`).
fn ticks(lo: f64, hi: f64) -> impl Fn(f64) -> String {
    let top = lo.abs().max(hi.abs());
    let exponent = top != 0.0 && !(1e-2..1e4).contains(&top);
    let decimals = if top == 0.0 {
        2
    } else {
        (2 - top.log10().floor() as i32).clamp(0, 4) as usize
    };
    move |v| {
        if exponent {
            format!("{v:.2e}")
        } else {
            format!("{v:.decimals$}")
        }
    }
}

/// Whether the frame is 3D (any z other than 0).
fn is_3d(frame: &FrameData) -> bool {
    frame.pos.iter().any(|p| p[2] != 0.0)
}

/// Draws `frame` as a PNG of about `width` pixels, colours spanning `range` (the frame's fluid
/// range when `None`).
pub fn draw_frame(
    path: &Path,
    frame: &FrameData,
    field: &str,
    range: Option<(f64, f64)>,
    width: u32,
) -> Result<(), String> {
    register_font()?;
    let vertical = if is_3d(frame) { 2 } else { 1 };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in &frame.pos {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[vertical]);
        y1 = y1.max(p[vertical]);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = 0.02 * (x1 - x0).max(y1 - y0).max(1e-12);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let plot_w = width.saturating_sub(260).max(200);
    let plot_h = ((f64::from(plot_w) * (y1 - y0) / (x1 - x0)) as u32).clamp(150, 4 * plot_w);
    let (w, h) = (plot_w + 260, plot_h + 110);
    let (lo, hi) = range.or_else(|| frame.fluid_range()).unwrap_or((0.0, 1.0));
    let hi = if hi > lo { hi } else { lo + 1.0 };
    // A dot of about one particle spacing: the area per particle in pixels.
    let n = frame.pos.len().max(1) as f64;
    let radius = (0.5 * (f64::from(plot_w) * f64::from(plot_h) / n).sqrt()).clamp(1.0, 8.0) as i32;

    let mut pixels = vec![0u8; (w * h * 3) as usize];
    {
        let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (left, bar) = root.split_horizontally(plot_w + 90);
        let title = format!("t = {:.4} s    {field}{}", frame.time, unit(field));
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc(if vertical == 2 { "z (m)" } else { "y (m)" })
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(
                frame
                    .pos
                    .iter()
                    .zip(&frame.kind)
                    .filter(|(_, k)| **k != 0)
                    .map(|(p, _)| Circle::new((p[0], p[vertical]), radius, grey.filled())),
            )
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                frame
                    .pos
                    .iter()
                    .zip(&frame.kind)
                    .zip(&frame.value)
                    .filter(|((_, k), _)| **k == 0)
                    .map(|((p, _), v)| {
                        let c = ViridisRGB.get_color_normalized(v.clamp(lo, hi), lo, hi);
                        Circle::new((p[0], p[vertical]), radius, c.filled())
                    }),
            )
            .map_err(|e| err(&e))?;
        // The colour bar.
        let label = ticks(lo, hi);
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(50)
            .margin_right(10)
            .y_label_area_size(110)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(|e| err(&e))?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_label_style(("sans-serif", 14))
            .y_label_formatter(&|v| label(*v))
            .draw()
            .map_err(|e| err(&e))?;
        let steps = 200;
        scale
            .draw_series((0..steps).map(|i| {
                let a = lo + (hi - lo) * f64::from(i) / f64::from(steps);
                let b = lo + (hi - lo) * f64::from(i + 1) / f64::from(steps);
                let c = ViridisRGB.get_color_normalized(0.5 * (a + b), lo, hi);
                Rectangle::new([(0.0, a), (1.0, b)], c.filled())
            }))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    let image = image::RgbImage::from_raw(w, h, pixels).expect("the buffer fits the picture");
    let mut png = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let png = png.into_inner();
    write_atomic(path, &png).map_err(|e| format!("{}: {e}", path.display()))
}

/// PNG pictures of the particles every `every` seconds (`images/frame_NNNNNN.png`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PngOutput {
    /// Interval (s); default: the scene's output interval.
    #[serde(default)]
    pub every: Option<f64>,
    /// The field the fluid is coloured by: one of [`FIELDS`].
    #[serde(default = "default_field")]
    pub field: String,
    /// The values of the two ends of the colour bar; default: each frame's fluid range.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// Width of the picture in pixels (300 to 4000).
    #[serde(default = "default_width")]
    pub width: u32,
}

fn default_field() -> String {
    "pressure".into()
}

fn default_width() -> u32 {
    1000
}

impl Default for PngOutput {
    fn default() -> Self {
        PngOutput {
            every: None,
            field: default_field(),
            range: None,
            width: default_width(),
        }
    }
}

/// Checks a field name against [`FIELDS`].
pub fn check_field(field: &str) -> Result<(), ParamError> {
    if FIELDS.contains(&field) {
        Ok(())
    } else {
        Err(ParamError {
            field: "field".into(),
            value: format!("{field:?}"),
            expected: format!("one of {}", FIELDS.join(", ")),
        })
    }
}

/// Pictures written so far.
#[derive(Resource, Debug)]
pub struct PngFrames {
    dir: PathBuf,
    cadence: Cadence,
    params: PngOutput,
    written: usize,
}

impl Model for PngOutput {
    const NAME: &'static str = "Png";
    const SLOT: Slot = Slot::Output;
    fn validate(&self) -> Result<(), ParamError> {
        check_frame_interval(self.every)?;
        check_field(&self.field)?;
        ParamError::check_range("width", f64::from(self.width), 300.0, 4000.0)?;
        if let Some([lo, hi]) = self.range
            && !(lo.is_finite() && hi.is_finite() && hi > lo)
        {
            return Err(ParamError {
                field: "range".into(),
                value: format!("[{lo}, {hi}]"),
                expected: "two finite values, the second larger".into(),
            });
        }
        Ok(())
    }
    fn build<V: Vector>(&self, b: &mut SimBuilder<V>) -> Result<(), BuildError> {
        let (dir, every) = frame_output(b, "Png output", self.every)?;
        b.insert_resource(PngFrames {
            dir,
            cadence: Cadence::new(every),
            params: self.clone(),
            written: 0,
        });
        b.persist_resource::<PngFrames>();
        b.add_systems(SphSet::Output, write_png_frame::<V>);
        Ok(())
    }
}

impl PersistResource for PngFrames {
    /// The number of pictures written.
    type State = usize;
    fn state(&self) -> usize {
        self.written
    }
    fn restore(&mut self, written: usize) {
        self.written = written;
    }
}

impl PngFrames {
    /// After a restore: removes the pictures an interrupted run drew after the checkpoint.
    pub fn trim(&self) -> std::io::Result<()> {
        remove_frames_from(&self.dir.join("images"), "png", self.written)
    }
}

/// Draws a picture when one is due.
pub fn write_png_frame<V: Vector>(
    parts: Res<Particles<V>>,
    clock: Res<SimClock>,
    mut frames: ResMut<PngFrames>,
    mut status: ResMut<OutputStatus>,
) {
    if status.error.is_some() || !frames.cadence.due(&clock) {
        return;
    }
    let p = &frames.params;
    let frame = FrameData::of(&parts, clock.time, &p.field);
    let path = frames
        .dir
        .join(format!("images/frame_{:06}.png", frames.written));
    let range = p.range.map(|[lo, hi]| (lo, hi));
    match draw_frame(&path, &frame, &p.field, range, p.width) {
        Ok(()) => frames.written += 1,
        Err(e) => status.fail(&path, e),
    }
}

#[cfg(test)]
mod tick_tests {
    use super::ticks;

    #[test]
    fn a_colour_bar_labels_every_tick_in_one_format() {
        let f = ticks(0.0, 25_000.0);
        assert_eq!(
            [f(0.0), f(5000.0), f(25_000.0)],
            ["0.00e0", "5.00e3", "2.50e4"]
        );
        let f = ticks(0.0, 5000.0);
        assert_eq!([f(0.0), f(2500.0), f(5000.0)], ["0", "2500", "5000"]);
        let f = ticks(998.0, 1002.5);
        assert_eq!([f(998.0), f(1002.5)], ["998", "1002"]);
        let f = ticks(0.0, 1.0);
        assert_eq!([f(0.0), f(0.25), f(1.0)], ["0.00", "0.25", "1.00"]);
        let f = ticks(-0.004, 0.003);
        assert_eq!(f(-0.004), "-4.00e-3");
    }
}
