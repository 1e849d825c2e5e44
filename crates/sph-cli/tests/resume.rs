//! Runs that lose nothing: a run killed with SIGKILL between two checkpoints leaves only files
//! that parse, and `sph resume` ends it in exactly the state of a run that was never
//! interrupted (every frame, probe file and the final checkpoint equal byte for byte).

use sph_io::run_checkpoint::RunCheckpoint;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

fn sph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sph"))
}

fn output(cmd: &mut Command) -> Output {
    cmd.output().expect("sph runs")
}

fn dam_break() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes/dam_break_2d.ron")
}

/// The dam break, coarse, with frames every 0.01 s, a checkpoint every 0.04 s and CSV frames.
const SETS: [&str; 5] = [
    "resolution.dx=0.04",
    "end_time=0.3",
    "output.checkpoint=0.04",
    r#"outputs=[{"Vtk":{"every":0.01}},{"Csv":{"every":0.02}}]"#,
    "output.interval=0.01",
];

fn run_args(out: &Path) -> Vec<String> {
    let mut args = vec![
        "run".to_string(),
        dam_break().display().to_string(),
        "--out".into(),
        out.display().to_string(),
        "--quiet".into(),
    ];
    for s in SETS {
        args.push("--set".into());
        args.push(s.into());
    }
    args
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// Every file of a run folder, relative, sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// Every file present parses: VTK frames with an independent XML reader (vtkio), the
/// collection names only frames that exist, CSV rows all have the header's width, the
/// checkpoint and the summary read back. With `killed`, the temporary file of a write the
/// kill cut short (`.NAME.XXXXXX`, never under a final name) may stand beside them.
fn assert_every_file_parses(dir: &Path, killed: bool) {
    for rel in files(dir) {
        let path = dir.join(&rel);
        let name = rel.display().to_string();
        let file_name = rel.file_name().unwrap().to_string_lossy();
        if killed && file_name.starts_with('.') && file_name.len() > 8 {
            continue;
        }
        match path.extension().and_then(|e| e.to_str()) {
            Some("vtu") => {
                vtkio::Vtk::import(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            Some("pvd") => {
                let text = std::fs::read_to_string(&path).unwrap();
                assert!(text.trim_end().ends_with("</VTKFile>"), "{name} is cut");
                for file in text.split("file=\"").skip(1) {
                    let file = file.split('"').next().unwrap();
                    assert!(
                        dir.join(file).exists(),
                        "{name} names {file}, which is missing"
                    );
                }
            }
            Some("csv") => {
                let text = std::fs::read_to_string(&path).unwrap();
                assert!(text.ends_with('\n'), "{name} ends in half a row");
                let mut lines = text.lines();
                let width = lines.next().expect("a header").split(',').count();
                for (i, line) in lines.enumerate() {
                    let cells: Vec<&str> = line.split(',').collect();
                    assert_eq!(cells.len(), width, "{name} row {i}");
                    for c in cells {
                        c.parse::<f64>()
                            .unwrap_or_else(|e| panic!("{name} row {i}: {c:?}: {e}"));
                    }
                }
            }
            Some("bin") => {
                RunCheckpoint::read(dir).unwrap_or_else(|e| panic!("{e}"));
            }
            Some("json") => {
                let text = std::fs::read_to_string(&path).unwrap();
                serde_json::from_str::<serde_json::Value>(&text)
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
            }
            _ => panic!("unexpected file {name} (a temporary file left behind?)"),
        }
    }
}

#[test]
fn a_run_killed_between_checkpoints_resumes_to_the_same_state_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let straight = tmp.path().join("straight");
    let killed = tmp.path().join("killed");
    let o = output(sph().args(run_args(&straight)));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );

    // Kill the second run after its second checkpoint (t = 0.04 s), between two others.
    let mut child = sph()
        .args(run_args(&killed))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = killed.join("checkpoint.bin");
    let deadline = Instant::now() + Duration::from_secs(120);
    let first = loop {
        if let Some(t) = modified(&checkpoint) {
            break t;
        }
        assert!(Instant::now() < deadline, "no checkpoint written");
        std::thread::sleep(Duration::from_millis(2));
    };
    while modified(&checkpoint) == Some(first) {
        assert!(Instant::now() < deadline, "no second checkpoint written");
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(150));
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    assert!(
        !status.success(),
        "the run ended before it was killed; make it longer"
    );
    let saved = RunCheckpoint::read(&killed).unwrap();
    assert!(
        saved.time > 0.0 && saved.time < 0.3,
        "checkpoint at {}",
        saved.time
    );
    assert!(!killed.join("summary.json").exists());
    assert_every_file_parses(&killed, true);

    let o = output(sph().args(["resume", killed.to_str().unwrap(), "--quiet"]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_every_file_parses(&killed, false);

    let a = RunCheckpoint::read(&straight).unwrap();
    let b = RunCheckpoint::read(&killed).unwrap();
    assert_eq!(a.time, 0.3);
    assert!(a.state == b.state, "the resumed run ends in another state");
    let listed = files(&straight);
    assert_eq!(listed, files(&killed));
    for rel in listed.iter().filter(|r| !r.ends_with("summary.json")) {
        let (x, y) = (
            std::fs::read(straight.join(rel)).unwrap(),
            std::fs::read(killed.join(rel)).unwrap(),
        );
        assert!(x == y, "{} differs after the resume", rel.display());
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(killed.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["resumed_at"], saved.time);
    assert_eq!(summary["status"], "completed");
    let full: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(straight.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["steps"], full["steps"]);
    assert_eq!(summary["dt"], full["dt"]);
}

#[test]
fn a_completed_run_is_extended_by_resume_with_a_later_end() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut args = run_args(&out);
    args.extend(["--end".into(), "0.05".into()]);
    let o = output(sph().args(&args));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(RunCheckpoint::read(&out).unwrap().time, 0.05);
    let o = output(sph().args(["resume", out.to_str().unwrap(), "--end", "0.08", "--quiet"]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["resumed_at"], 0.05);
    assert_eq!(summary["simulated_time"], 0.08);
    assert_eq!(RunCheckpoint::read(&out).unwrap().time, 0.08);
    assert!(out.join("frames/frame_000008.vtu").exists());
}

#[test]
fn resume_refuses_a_folder_without_a_checkpoint_or_of_another_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let o = output(sph().args(["resume", tmp.path().to_str().unwrap()]));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("holds no checkpoint") && err.contains("output.checkpoint"),
        "{err}"
    );

    // A folder whose summary.json belongs to another scene than its checkpoint.
    let out = tmp.path().join("out");
    let mut args = run_args(&out);
    args.extend(["--end".into(), "0.02".into()]);
    assert_eq!(output(sph().args(&args)).status.code(), Some(0));
    let path = out.join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    summary["resolved_scene"]["gravity"] = serde_json::json!([0.0, -1.0]);
    std::fs::write(&path, summary.to_string()).unwrap();
    let o = output(sph().args(["resume", out.to_str().unwrap(), "--end", "0.03"]));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("another scene") && err.contains("--overwrite"),
        "{err}"
    );
    let o = output(sph().args([
        "resume",
        out.to_str().unwrap(),
        "--end",
        "0.03",
        "--overwrite",
        "--quiet",
    ]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_truncated_or_corrupt_checkpoint_falls_back_to_the_one_before_it() {
    let tmp = tempfile::tempdir().unwrap();
    // The straight run to 0.12 s, for reference.
    let straight = tmp.path().join("straight");
    let mut args = run_args(&straight);
    args.extend(["--end".into(), "0.12".into()]);
    assert_eq!(output(sph().args(&args)).status.code(), Some(0));

    // A run to 0.08 s: checkpoints at 0.04 (then `checkpoint.prev.bin`) and 0.08.
    let out = tmp.path().join("out");
    let mut args = run_args(&out);
    args.extend(["--end".into(), "0.08".into()]);
    assert_eq!(output(sph().args(&args)).status.code(), Some(0));
    let newest = out.join(sph_io::run_checkpoint::FILE);
    let previous = out.join(sph_io::run_checkpoint::PREVIOUS);
    assert_eq!(RunCheckpoint::read(&out).unwrap().time, 0.08);
    let bytes = std::fs::read(&newest).unwrap();

    // One flipped byte fails the checksum; so does a file cut short.
    for damage in ["flip", "truncate"] {
        let mut bad = bytes.clone();
        match damage {
            "flip" => bad[bytes.len() / 2] ^= 0x40,
            _ => bad.truncate(bytes.len() / 3),
        }
        std::fs::write(&newest, &bad).unwrap();
        let err = RunCheckpoint::read(&out).unwrap_err();
        assert!(err.contains("truncated or corrupt"), "{damage}: {err}");
    }
    let o = output(sph().args(["resume", out.to_str().unwrap(), "--end", "0.12", "--quiet"]));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("truncated or corrupt")
            && err
                .contains("resuming from the checkpoint before it, checkpoint.prev.bin (t = 0.04"),
        "{err}"
    );
    // It ends as the run that was never damaged: frames and the final checkpoint.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let resumed_at = summary["resumed_at"].as_f64().unwrap();
    assert!((0.04..0.041).contains(&resumed_at), "{resumed_at}");
    assert_eq!(
        RunCheckpoint::read(&out).unwrap().state,
        RunCheckpoint::read(&straight).unwrap().state
    );
    for f in files(&straight)
        .iter()
        .filter(|f| f.starts_with("frames") || f.starts_with("probes"))
    {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(straight.join(f)).unwrap(),
            "{}",
            f.display()
        );
    }
    // The damaged file was not kept as the fallback of the next checkpoint.
    assert_eq!(RunCheckpoint::read_latest(&out).unwrap().1, None);
    assert!(previous.exists());
}
