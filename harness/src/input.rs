//! Reading the files a user names: regular files of a bounded size only, so that a device
//! (`/dev/zero`), a pipe or an absurdly large file is refused before anything is read.
use anyhow::anyhow;

use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// The largest scenario, sweep file or SSD read.
pub const MAX_TEXT: u64 = 16 << 20;
/// The largest result or reference CSV read (a run records at most 4 GB in memory).
pub const MAX_TABLE: u64 = 4 << 30;

/// Why `path` cannot be read as a file of at most `max` bytes, if it cannot.
pub fn check(path: &Path, max: u64) -> anyhow::Result<()> {
    let meta =
        std::fs::metadata(path).map_err(|e| anyhow!("{}: cannot read: {e}", path.display()))?;
    if !meta.is_file() {
        return Err(anyhow!(
            "{}: not a regular file (a folder, a device or a pipe)",
            path.display()
        ));
    }
    if meta.len() > max {
        return Err(anyhow!(
            "{}: {} bytes, more than the {max} this command reads",
            path.display(),
            meta.len()
        ));
    }
    Ok(())
}

/// The text of `path`, a regular file of at most `max` bytes.
pub fn read_text(path: &Path, max: u64) -> anyhow::Result<String> {
    String::from_utf8(read_bytes(path, max)?)
        .map_err(|e| anyhow!("{}: cannot read: not UTF-8 text ({e})", path.display()))
}

/// The bytes of `path`, a regular file of at most `max` bytes.
pub fn read_bytes(path: &Path, max: u64) -> anyhow::Result<Vec<u8>> {
    check(path, max)?;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(max + 1).read_to_end(&mut bytes))
        .map_err(|e| anyhow!("{}: cannot read: {e}", path.display()))?;
    if bytes.len() as u64 > max {
        return Err(anyhow!(
            "{}: grew past {max} bytes while read",
            path.display()
        ));
    }
    Ok(bytes)
}

/// The path below a folder that `name` (a '/'-separated relative path, as in an archive)
/// names, if it is a plain relative path: no root, no "..", no backslash.
pub fn safe_relative(name: &str) -> Option<PathBuf> {
    if name.contains('\\') || name.starts_with('/') {
        return None;
    }
    let p = Path::new(name);
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::Normal(part) => out.push(part),
            Component::CurDir => {}
            _ => return None, // "..", a root or a prefix
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_a_folder_or_a_file_over_the_limit_is_refused_before_it_is_read() {
        let dir = tempfile::tempdir().unwrap();
        for path in [Path::new("/dev/zero"), dir.path()] {
            let e = read_text(path, MAX_TEXT).unwrap_err().to_string();
            assert!(e.contains("not a regular file"), "{e}");
        }
        let big = dir.path().join("big.toml");
        std::fs::write(&big, vec![b'#'; 101]).unwrap();
        let e = read_text(&big, 100).unwrap_err().to_string();
        assert!(e.contains("101 bytes, more than the 100"), "{e}");
        assert_eq!(read_text(&big, 101).unwrap().len(), 101);
    }
}
