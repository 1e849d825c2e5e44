//! `sph validate --quick`: every case runs at its coarse level, every check that is not a
//! documented known miss passes, and the report lists every case with its plots as PNG files.

use std::process::Command;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "validation run: about four minutes in release mode, far longer in debug"
)]
fn the_quick_validation_passes_and_writes_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["validate", "--quick", "--out"])
        .arg(&out)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("sph runs");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap_or_default();
    println!("{report}");
    assert!(
        o.status.success(),
        "exit {:?}\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    for case in sph_validate::cases() {
        assert!(
            report.contains(&format!("\n| {} |", case.name)),
            "no row for {}",
            case.name
        );
        assert!(report.contains(&format!("### {}", case.name)));
    }
    assert!(!report.contains("**fail**"), "a failed check in the report");
    let plots: Vec<&str> = report
        .lines()
        .filter_map(|l| l.strip_prefix("![")?.split("](").nth(1)?.strip_suffix(')'))
        .collect();
    assert!(plots.len() >= 8, "plots: {plots:?}");
    for p in plots {
        let bytes = std::fs::read(out.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{p} is not a PNG");
    }
}

#[test]
fn an_unknown_case_is_refused_with_the_list() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["validate", "--only", "nope", "--out"])
        .arg(dir.path())
        .output()
        .expect("sph runs");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--only nope") && err.contains("hydrostatic, two_layer_hydrostatic"),
        "{err}"
    );
    assert!(!dir.path().join("report.md").exists());
}
