//! fmuResourceLocation: the URI of the FMU's unzipped `resources/` folder, as a local path.
use std::path::PathBuf;

/// The local folder that a `file:` URI names, in the forms importers give: `file:///abs/path`,
/// `file:/abs/path`, `file://localhost/abs/path`, `file:///C:/path` on Windows, percent-encoded
/// (`%20`); a bare absolute path is taken as it is. None for other schemes or a bad encoding.
pub fn folder_of(uri: &str) -> Option<PathBuf> {
    let path = if let Some(rest) = uri.strip_prefix("file:") {
        let rest = rest
            .strip_prefix("//localhost")
            .or_else(|| rest.strip_prefix("//"))
            .unwrap_or(rest);
        decode(rest)?
    } else if uri.contains("://") {
        return None;
    } else {
        uri.to_string()
    };
    // `/C:/x` is the drive path `C:/x`.
    let b = path.as_bytes();
    let path = if cfg!(windows) && b.len() > 2 && b[0] == b'/' && b[2] == b':' {
        path[1..].to_string()
    } else {
        path
    };
    (!path.is_empty()).then(|| PathBuf::from(path))
}

fn decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_in_the_forms_importers_give_are_local_folders() {
        for uri in [
            "file:///tmp/fmu/resources",
            "file:/tmp/fmu/resources",
            "file://localhost/tmp/fmu/resources",
            "/tmp/fmu/resources",
        ] {
            assert_eq!(
                folder_of(uri),
                Some(PathBuf::from("/tmp/fmu/resources")),
                "{uri}"
            );
        }
        assert_eq!(
            folder_of("file:///tmp/my%20fmu/r%C3%A9sources/"),
            Some(PathBuf::from("/tmp/my fmu/résources/"))
        );
    }

    #[test]
    fn other_schemes_and_bad_encodings_are_no_folder() {
        assert_eq!(folder_of("http://example.org/resources"), None);
        assert_eq!(folder_of("file:///tmp/%zz"), None);
        assert_eq!(folder_of("file:///tmp/%2"), None);
        assert_eq!(folder_of(""), None);
    }
}
