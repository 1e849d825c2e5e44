//! Pictures: the `Png` output during a run and `sph render` on a finished one draw the
//! particles (fluid in colour, walls in grey) and the probe series; `--video` without
//! ffmpeg says how to get it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(args)
        .output()
        .expect("sph runs")
}

fn dam_break() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/dam_break_2d.ron")
}

/// Pixels that are walls (mid grey) and pixels that are coloured (not grey, white or black).
fn grey_and_coloured(path: &Path) -> (usize, usize) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let mut grey = 0;
    let mut coloured = 0;
    for p in img.pixels() {
        let [r, g, b] = p.0;
        if (r, g, b) == (150, 150, 150) {
            grey += 1;
        } else if r.max(g).max(b) - r.min(g).min(b) > 40 {
            coloured += 1;
        }
    }
    (grey, coloured)
}

fn count(dir: &Path, ext: &str) -> usize {
    std::fs::read_dir(dir)
        .map(|d| {
            d.filter(|e| {
                e.as_ref()
                    .is_ok_and(|e| e.path().extension().is_some_and(|x| x == ext))
            })
            .count()
        })
        .unwrap_or(0)
}

#[test]
fn frames_and_probes_are_drawn_as_pictures() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = sph(&[
        "run",
        dam_break().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--end",
        "0.2",
        "--set",
        "resolution.dx=0.05",
        "--set",
        r#"outputs=[{"Vtk":{"every":0.05}},{"Png":{"every":0.1,"field":"speed","width":600}}]"#,
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(count(&out.join("images"), "png"), 3, "t = 0, 0.1, 0.2");
    let (grey, coloured) = grey_and_coloured(&out.join("images/frame_000002.png"));
    assert!(
        grey > 1000 && coloured > 1000,
        "walls {grey}, fluid {coloured} pixels"
    );
    let img = image::open(out.join("images/frame_000000.png"))
        .unwrap()
        .to_rgb8();
    assert!(img.width() >= 600, "the width asked for");

    let o = sph(&["render", out.to_str().unwrap(), "--field", "pressure"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("drew 5 frames and 4 probe plots"), "{err}");
    // The two passes count the same frames, each of its own: no "10 of 10" beside "drew 5".
    assert!(
        err.contains("5 of 5 frames read for the colour range")
            && err.contains("5 of 5 frames drawn")
            && !err.contains("of 10"),
        "{err}"
    );
    assert_eq!(count(&out.join("render"), "png"), 5);
    for probe in ["front", "p_left_wall", "column", "kinetic_energy"] {
        let (_, coloured) = grey_and_coloured(&out.join(format!("render/probes/{probe}.png")));
        assert!(coloured > 100, "{probe}: the curve is missing");
    }
    let (grey, coloured) = grey_and_coloured(&out.join("render/frame_000004.png"));
    assert!(
        grey > 1000 && coloured > 1000,
        "walls {grey}, fluid {coloured} pixels"
    );
}

#[test]
fn render_refuses_bad_requests_and_explains_a_missing_ffmpeg() {
    let tmp = tempfile::tempdir().unwrap();
    let o = sph(&["render", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("has no frames.pvd"));

    let out = tmp.path().join("out");
    let o = sph(&[
        "run",
        dam_break().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--end",
        "0.05",
        "--set",
        "resolution.dx=0.05",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let o = sph(&["render", out.to_str().unwrap(), "--field", "vorticity"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("pressure, density, speed, kind, material, id"),
        "{err}"
    );

    // No ffmpeg on an empty PATH: the pictures are drawn, then the way to get it is given.
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["render", out.to_str().unwrap(), "--video", "--quiet"])
        .env("PATH", tmp.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ffmpeg is not installed") && err.contains("apt install ffmpeg"),
        "{err}"
    );
    assert_eq!(count(&out.join("render"), "png"), 2);
}
