//! Opening a `.fmu` safely: every entry must stay inside the extraction folder, no links, and
//! the archive must not unpack to an absurd size.

use std::fs;
use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

/// Limits of what an archive may unpack to.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Total uncompressed bytes.
    pub max_total: u64,
    /// Uncompressed / compressed bytes of one entry.
    pub max_ratio: u64,
    pub max_entries: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_total: 2 << 30,
            max_ratio: 1000,
            max_entries: 10_000,
        }
    }
}

/// An extracted FMU in a private temporary folder, removed when this is dropped.
pub struct Extracted {
    pub dir: tempfile::TempDir,
}

impl Extracted {
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

fn bad(fmu: &Path, why: String) -> String {
    format!("{}: {why}", fmu.display())
}

/// The entry's path below the extraction folder, if it is a plain relative path.
fn safe_relative(name: &str) -> Option<PathBuf> {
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

/// Extracts `fmu` into a new private folder after checking every entry.
pub fn extract(fmu: &Path, limits: Limits) -> Result<Extracted, String> {
    let file = fs::File::open(fmu).map_err(|e| bad(fmu, format!("cannot open: {e}")))?;
    let mut zip =
        zip::ZipArchive::new(file).map_err(|e| bad(fmu, format!("is not a zip archive: {e}")))?;
    if zip.len() > limits.max_entries {
        return Err(bad(
            fmu,
            format!(
                "has {} entries, more than {}",
                zip.len(),
                limits.max_entries
            ),
        ));
    }
    // Check the whole table of contents before writing anything.
    let mut declared: u64 = 0;
    for i in 0..zip.len() {
        let e = zip
            .by_index_raw(i)
            .map_err(|e| bad(fmu, format!("entry {i} is unreadable: {e}")))?;
        let name = e.name().to_string();
        if safe_relative(&name).is_none() || e.enclosed_name().is_none() {
            return Err(bad(fmu, format!("entry \"{name}\" points outside the extraction folder (absolute path or \"..\")")));
        }
        if e.is_symlink() {
            return Err(bad(fmu, format!("entry \"{name}\" is a symbolic link")));
        }
        declared = declared.saturating_add(e.size());
        if e.size() > limits.max_ratio.saturating_mul(e.compressed_size().max(1))
            && e.size() > 1 << 20
        {
            return Err(bad(
                fmu,
                format!(
                    "entry \"{name}\" expands {} bytes to {} (a zip bomb?)",
                    e.compressed_size(),
                    e.size()
                ),
            ));
        }
    }
    if declared > limits.max_total {
        return Err(bad(
            fmu,
            format!(
                "unpacks to {declared} bytes, more than {}",
                limits.max_total
            ),
        ));
    }
    let dir = tempfile::Builder::new()
        .prefix("heli-fmu-")
        .tempdir()
        .map_err(|e| format!("cannot create a temporary folder: {e}"))?;
    let mut written: u64 = 0;
    for i in 0..zip.len() {
        let mut e = zip
            .by_index(i)
            .map_err(|e| bad(fmu, format!("entry {i} is unreadable: {e}")))?;
        let rel = safe_relative(e.name()).expect("checked above");
        let target = dir.path().join(&rel);
        if e.is_dir() {
            fs::create_dir_all(&target)
                .map_err(|err| format!("cannot create {}: {err}", target.display()))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent)
                .map_err(|err| format!("cannot create {}: {err}", parent.display()))?;
        }
        let mut out = fs::File::create(&target)
            .map_err(|err| format!("cannot write {}: {err}", target.display()))?;
        // Sizes in the table can lie: count what is really inflated.
        let budget = limits.max_total - written;
        let copied = io::copy(&mut (&mut e).take(budget + 1), &mut out)
            .map_err(|err| bad(fmu, format!("entry \"{}\": {err}", rel.display())))?;
        if copied > budget {
            return Err(bad(
                fmu,
                format!("unpacks to more than {} bytes", limits.max_total),
            ));
        }
        written += copied;
    }
    Ok(Extracted { dir })
}
