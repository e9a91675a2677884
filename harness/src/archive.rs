//! Opening a `.fmu` safely: every entry must stay inside the extraction folder, no links, and
//! the archive must not unpack to an absurd size.
use anyhow::anyhow;

use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

/// Limits of what the archives of one run may unpack to.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Total uncompressed bytes, across all the archives a [`Budget`] extracts.
    pub max_total: u64,
    /// Uncompressed / compressed bytes of one entry, and of a whole archive over
    /// `ratio_from` bytes.
    pub max_ratio: u64,
    /// Bytes from which the ratio of an entry or an archive is checked.
    pub ratio_from: u64,
    /// Entries of one archive.
    pub max_entries: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_total: 1 << 30,
            max_ratio: 100,
            ratio_from: 1 << 20,
            max_entries: 10_000,
        }
    }
}

/// What the archives of one run may still unpack to.
#[derive(Debug, Clone)]
pub struct Budget {
    pub limits: Limits,
    written: u64,
}

impl Budget {
    pub fn new(limits: Limits) -> Self {
        Budget { limits, written: 0 }
    }

    /// Bytes written so far (taken, for archives being extracted).
    pub fn written(&self) -> u64 {
        self.written
    }

    /// Gives back what an extraction took (the whole archive's declared size) but did not
    /// write.
    pub fn give_back(&mut self, bytes: u64) {
        self.written = self.written.saturating_sub(bytes);
    }
}

impl Default for Budget {
    fn default() -> Self {
        Budget::new(Limits::default())
    }
}

/// An extracted FMU in a private temporary folder, removed when this is dropped.
pub struct Extracted {
    pub dir: tempfile::TempDir,
    /// The names of all the archive's entries, extracted or not.
    pub entries: Vec<String>,
    /// The bytes written.
    pub written: u64,
}

impl Extracted {
    pub fn path(&self) -> &Path {
        self.dir.path()
    }
}

fn bad(fmu: &Path, why: String) -> anyhow::Error {
    anyhow!("{}: {why}", fmu.display())
}

pub use crate::input::safe_relative;

/// One record of an archive's central directory, as far as telling entries of one name apart
/// needs it.
struct Listed {
    name: Vec<u8>,
    method: u16,
    crc32: u32,
    compressed: u64,
    size: u64,
    offset: u64,
}

/// The records of the archive's central directory, every one of them (the zip crate keeps one
/// per name). None where it cannot be read plainly (ZIP64, whose counts and offsets are
/// elsewhere), where the caller falls back to the zip crate's view.
fn central_directory(fmu: &Path) -> Option<Vec<Listed>> {
    use std::io::{Seek, SeekFrom};
    let mut f = fs::File::open(fmu).ok()?;
    let len = f.metadata().ok()?.len();
    // The end record is 22 bytes, followed by a comment of up to 65535.
    let tail = len.min(22 + 65_535);
    f.seek(SeekFrom::Start(len - tail)).ok()?;
    let mut buf = Vec::with_capacity(tail as usize);
    (&mut f).take(tail).read_to_end(&mut buf).ok()?;
    let at = buf.windows(4).rposition(|w| w == b"PK\x05\x06")?;
    let u16_at = |b: &[u8], i: usize| Some(u16::from_le_bytes(b.get(i..i + 2)?.try_into().ok()?));
    let u32_at = |b: &[u8], i: usize| Some(u32::from_le_bytes(b.get(i..i + 4)?.try_into().ok()?));
    let total = u16_at(&buf, at + 10)?;
    let (size, start) = (u32_at(&buf, at + 12)?, u32_at(&buf, at + 16)?);
    if total == 0xFFFF || size == u32::MAX || start == u32::MAX || u64::from(size) > len {
        return None;
    }
    f.seek(SeekFrom::Start(start.into())).ok()?;
    let mut dir = Vec::with_capacity(size as usize);
    f.take(size.into()).read_to_end(&mut dir).ok()?;
    let mut listed = Vec::with_capacity(total.into());
    let mut i = 0;
    while listed.len() < usize::from(total) {
        if dir.get(i..i + 4)? != b"PK\x01\x02" {
            return None;
        }
        let (n, extra, comment) = (
            usize::from(u16_at(&dir, i + 28)?),
            usize::from(u16_at(&dir, i + 30)?),
            usize::from(u16_at(&dir, i + 32)?),
        );
        listed.push(Listed {
            name: dir.get(i + 46..i + 46 + n)?.to_vec(),
            method: u16_at(&dir, i + 10)?,
            crc32: u32_at(&dir, i + 16)?,
            compressed: u32_at(&dir, i + 20)?.into(),
            size: u32_at(&dir, i + 24)?.into(),
            offset: u32_at(&dir, i + 42)?.into(),
        });
        i += 46 + n + extra + comment;
    }
    Some(listed)
}

/// The contents of entry `e` (stored or deflated), read from its local header on.
fn contents(fmu: &Path, e: &Listed) -> Option<Vec<u8>> {
    use std::io::{Seek, SeekFrom};
    let mut f = fs::File::open(fmu).ok()?;
    f.seek(SeekFrom::Start(e.offset)).ok()?;
    let mut head = [0u8; 30];
    f.read_exact(&mut head).ok()?;
    if &head[..4] != b"PK\x03\x04" {
        return None;
    }
    let skip = u64::from(u16::from_le_bytes([head[26], head[27]]))
        + u64::from(u16::from_le_bytes([head[28], head[29]]));
    f.seek(SeekFrom::Current(skip as i64)).ok()?;
    let raw = (&mut f).take(e.compressed);
    let mut out = Vec::new();
    match e.method {
        0 => raw.take(e.size + 1).read_to_end(&mut out).ok()?,
        8 => flate2::read::DeflateDecoder::new(raw)
            .take(e.size + 1)
            .read_to_end(&mut out)
            .ok()?,
        _ => return None,
    };
    (out.len() as u64 == e.size && crc32fast::hash(&out) == e.crc32).then_some(out)
}

/// Why the entries that share a name make the archive ambiguous, if they do: entries of one
/// name with the same contents are harmless (the Reference FMUs' Roberts.fmu lists its extra/
/// files twice), with different contents it is not known which one is meant. An entry larger
/// than `largest` is not compared, and so not taken as harmless.
fn ambiguous_duplicates(fmu: &Path, listed: &[Listed], largest: u64) -> Option<String> {
    let mut by_name: std::collections::BTreeMap<&[u8], Vec<&Listed>> = Default::default();
    for e in listed {
        by_name.entry(&e.name).or_default().push(e);
    }
    for (name, same) in by_name.into_iter().filter(|(_, v)| v.len() > 1) {
        let shown = String::from_utf8_lossy(name);
        let first = same[0];
        let alike = same
            .iter()
            .all(|e| e.crc32 == first.crc32 && e.size == first.size)
            && first.size <= largest
            && contents(fmu, first).is_some_and(|bytes| {
                same[1..]
                    .iter()
                    .all(|e| contents(fmu, e).is_some_and(|b| b == bytes))
            });
        if !alike {
            return Some(format!(
                "entry \"{shown}\" is in the archive {} times with different contents (which one is meant?)",
                same.len()
            ));
        }
    }
    None
}

/// Extracts `fmu` into a new private folder after checking every entry, within `budget`.
pub fn extract(fmu: &Path, budget: &mut Budget) -> anyhow::Result<Extracted> {
    extract_matching(fmu, budget, |_| true)
}

/// What an importer of an FMU on `platform` (e.g. "linux64") needs of it: its description, its
/// binaries for that platform and its resources. Documentation, sources and the other
/// platforms' binaries (most of a multi-platform FMU's bytes) stay in the archive.
pub fn needed_on(platform: &str) -> impl Fn(&str) -> bool + '_ {
    move |name| {
        name == "modelDescription.xml"
            || name.starts_with("resources/")
            || name
                .strip_prefix("binaries/")
                .and_then(|rest| rest.strip_prefix(platform))
                .is_some_and(|rest| rest.starts_with('/'))
    }
}

/// [`extract`], writing only the entries `wanted` names (every entry is checked all the same).
pub fn extract_matching(
    fmu: &Path,
    budget: &mut Budget,
    wanted: impl Fn(&str) -> bool,
) -> anyhow::Result<Extracted> {
    let checked = check(fmu, budget)?;
    let declared = checked.declared;
    let extracted = checked.extract_matching(wanted);
    budget.give_back(declared - extracted.as_ref().map_or(0, |x| x.written));
    extracted
}

/// The pieces in which an entry is read and written when extracted.
const COPY_BUFFER: usize = 1 << 18;

/// An archive whose table of contents is checked, and whose unpacked size is taken from the
/// run's budget: extracting it (on any thread) writes within what was checked.
pub struct Checked {
    fmu: PathBuf,
    zip: zip::ZipArchive<fs::File>,
    names: std::collections::HashSet<String>,
    declared: u64,
}

/// Checks the archive `fmu`'s table of contents (names, links, sizes, ratios) and takes its
/// unpacked size from `budget`; nothing is written.
pub fn check(fmu: &Path, budget: &mut Budget) -> anyhow::Result<Checked> {
    let limits = budget.limits;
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
    // The zip crate keeps one entry per name; the directory itself lists the others. Entries
    // of one name are accepted only with the same contents.
    match central_directory(fmu) {
        Some(listed) if listed.len() != zip.len() => {
            if let Some(why) = ambiguous_duplicates(fmu, &listed, limits.max_total) {
                return Err(bad(fmu, why));
            }
        }
        // ZIP64 keeps its counts elsewhere: the zip crate's view is all there is.
        Some(_) | None => {}
    }
    // Check the whole table of contents before writing anything.
    let (mut declared, mut compressed) = (0u64, 0u64);
    let mut names = std::collections::HashSet::new();
    for i in 0..zip.len() {
        let e = zip
            .by_index_raw(i)
            .map_err(|e| bad(fmu, format!("entry {i} is unreadable: {e}")))?;
        let name = e.name().to_string();
        if name.contains('\\') {
            return Err(bad(fmu, format!(
                "entry \"{name}\" separates its folders with '\\'; ZIP archives (and FMI 2.0) use '/' (the archive was probably made on Windows by a tool that does not follow the ZIP format)"
            )));
        }
        if safe_relative(&name).is_none() || e.enclosed_name().is_none() {
            return Err(bad(fmu, format!("entry \"{name}\" points outside the extraction folder (absolute path or \"..\")")));
        }
        if !names.insert(name.trim_end_matches('/').to_string()) {
            return Err(bad(
                fmu,
                format!("entry \"{name}\" is in the archive twice (which one is meant?)"),
            ));
        }
        if e.is_symlink() {
            return Err(bad(fmu, format!("entry \"{name}\" is a symbolic link")));
        }
        declared = declared.saturating_add(e.size());
        compressed = compressed.saturating_add(e.compressed_size());
        if e.size() > limits.max_ratio.saturating_mul(e.compressed_size().max(1))
            && e.size() > limits.ratio_from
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
    let left = limits.max_total.saturating_sub(budget.written);
    if declared > left {
        return Err(bad(
            fmu,
            format!(
                "unpacks to {declared} bytes, more than the {left} left of the run's {} \
                 (all its archives together)",
                limits.max_total
            ),
        ));
    }
    if declared > limits.ratio_from && declared > limits.max_ratio.saturating_mul(compressed.max(1))
    {
        return Err(bad(
            fmu,
            format!(
                "expands {compressed} bytes to {declared} in {} entries (a zip bomb?)",
                zip.len()
            ),
        ));
    }
    budget.written += declared;
    Ok(Checked {
        fmu: fmu.to_path_buf(),
        zip,
        names,
        declared,
    })
}

impl Checked {
    /// The bytes the archive declares it unpacks to (taken from the budget).
    pub fn declared(&self) -> u64 {
        self.declared
    }

    /// The contents of entry `name`, read into memory, if the archive has it; more than `max`
    /// bytes is an error (sizes in the table can lie: no more than that is inflated).
    pub fn read(&mut self, name: &str, max: u64) -> anyhow::Result<Option<Vec<u8>>> {
        let fmu = self.fmu.clone();
        let mut e = match self.zip.by_name(name) {
            Ok(e) => e,
            Err(zip::result::ZipError::FileNotFound) => return Ok(None),
            Err(e) => return Err(bad(&fmu, format!("entry \"{name}\" is unreadable: {e}"))),
        };
        let too_large = |n: u64| {
            bad(
                &fmu,
                format!("{name} has {n} bytes, more than the {max} this importer reads"),
            )
        };
        if e.size() > max {
            return Err(too_large(e.size()));
        }
        let mut out = Vec::with_capacity(e.size() as usize);
        (&mut e)
            .take(max + 1)
            .read_to_end(&mut out)
            .map_err(|err| bad(&fmu, format!("entry \"{name}\": {err}")))?;
        if out.len() as u64 > max {
            return Err(too_large(out.len() as u64));
        }
        Ok(Some(out))
    }

    /// Extracts the entries `wanted` names into a new private folder.
    pub fn extract_matching(self, wanted: impl Fn(&str) -> bool) -> anyhow::Result<Extracted> {
        let Checked {
            fmu,
            mut zip,
            names,
            ..
        } = self;
        let fmu = fmu.as_path();
        let mut written = 0u64;
        let dir = tempfile::Builder::new()
            .prefix("heli-fmu-")
            .tempdir()
            .map_err(|e| anyhow!("cannot create a temporary folder: {e}"))?;
        for i in 0..zip.len() {
            let name = zip
                .name_for_index(i)
                .ok_or_else(|| bad(fmu, format!("entry {i} is unreadable")))?;
            if !wanted(name) {
                continue;
            }
            let mut e = zip
                .by_index(i)
                .map_err(|e| bad(fmu, format!("entry {i} is unreadable: {e}")))?;
            let rel = safe_relative(e.name()).expect("checked above");
            let target = dir.path().join(&rel);
            if e.is_dir() {
                fs::create_dir_all(&target)
                    .map_err(|err| anyhow!("cannot create {}: {err}", target.display()))?;
                continue;
            }
            if let Some(parent) = target.parent() {
                fs::create_dir_all(parent)
                    .map_err(|err| anyhow!("cannot create {}: {err}", parent.display()))?;
            }
            let file = fs::File::create(&target)
                .map_err(|err| anyhow!("cannot write {}: {err}", target.display()))?;
            // io::copy reads straight into a BufWriter's buffer: a stored library is read and
            // written in pieces of this size, not of io::copy's own 8 kB (a system call each).
            let mut out = io::BufWriter::with_capacity(COPY_BUFFER, file);
            // Sizes in the table can lie: inflate no more than the entry declares.
            let size = e.size();
            let copied = io::copy(&mut (&mut e).take(size + 1), &mut out)
                .map_err(|err| bad(fmu, format!("entry \"{}\": {err}", rel.display())))?;
            io::Write::flush(&mut out)
                .map_err(|err| anyhow!("cannot write {}: {err}", target.display()))?;
            if copied > size {
                return Err(bad(
                    fmu,
                    format!(
                        "entry \"{}\" inflates to more than the {size} bytes it declares",
                        rel.display()
                    ),
                ));
            }
            written += copied;
        }
        Ok(Extracted {
            dir,
            entries: names.into_iter().collect(),
            written,
        })
    }
}
