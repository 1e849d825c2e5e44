//! Atomic, durable file writes: the bytes go to a temporary file in the same folder, which is
//! synced to disk, renamed over the target, and the folder synced after the rename
//! ([`atomic_write_file`]), so a reader or a killed run never sees half a file, and a finished
//! write survives a power cut or a crashed node (without the two syncs, a crash could leave
//! an empty or partial file under the final name).

use atomic_write_file::AtomicWriteFile;
use std::io::{self, Write};
use std::path::Path;

/// Writes `bytes` to `path` atomically and durably, creating the parent folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let mut file = AtomicWriteFile::open(path)?;
    file.write_all(bytes)?;
    file.commit()
}

/// Removes, under `dir` and its subfolders, the temporary files of writes a killed run left
/// unfinished (`.NAME.XXXXXX`, beside the `NAME` they were to replace; the final names keep
/// their last complete version), and returns how many it removed.
pub fn remove_unfinished_writes(dir: &Path) -> io::Result<usize> {
    let mut removed = 0;
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(0);
    };
    for entry in entries {
        let entry = entry?;
        let path = entry.path();
        if entry.file_type()?.is_dir() {
            removed += remove_unfinished_writes(&path)?;
        } else if is_unfinished_write(&entry.file_name().to_string_lossy()) {
            std::fs::remove_file(&path)?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Whether `name` is the temporary name of an unfinished [`write_atomic`]:
/// `.` + the target's name + `.` + six letters or digits.
fn is_unfinished_write(name: &str) -> bool {
    let Some(rest) = name.strip_prefix('.') else {
        return false;
    };
    match rest.rsplit_once('.') {
        Some((target, tag)) => {
            !target.is_empty() && tag.len() == 6 && tag.chars().all(|c| c.is_ascii_alphanumeric())
        }
        None => false,
    }
}

#[cfg(test)]
mod tests {
    use super::{is_unfinished_write, remove_unfinished_writes, write_atomic};

    #[test]
    fn unfinished_writes_are_told_from_the_files_of_a_run_and_removed() {
        assert!(is_unfinished_write(".frame_000006.vtu.WR1uwS"));
        for name in [
            "frame_000006.vtu",
            ".hidden",
            ".frame.vtu",
            "..abcdef",
            ".x.ab-def",
        ] {
            assert!(!is_unfinished_write(name), "{name}");
        }
        let dir = std::env::temp_dir().join(format!("sph-unfinished-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("frames")).unwrap();
        std::fs::write(dir.join("frames/frame_000001.vtu"), b"kept").unwrap();
        std::fs::write(dir.join("frames/.frame_000002.vtu.Ab12cD"), b"half").unwrap();
        assert_eq!(remove_unfinished_writes(&dir).unwrap(), 1);
        let names: Vec<_> = std::fs::read_dir(dir.join("frames"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["frame_000001.vtu"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_write_replaces_the_file_whole_and_leaves_nothing_beside_it() {
        let dir = std::env::temp_dir().join(format!("sph-atomic-{}", std::process::id()));
        let path = dir.join("sub/frame.csv");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second, longer");
        let names: Vec<_> = std::fs::read_dir(dir.join("sub"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["frame.csv"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
