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

#[cfg(test)]
mod tests {
    use super::write_atomic;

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
