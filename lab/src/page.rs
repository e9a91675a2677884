//! The lab's page, one for both labs: `heli lab` serves it with the secret of its start, and
//! the static lab writes it beside its worker and WebAssembly module, where the simulation
//! runs in the browser.
use std::path::{Path, PathBuf};

pub const INDEX: &str = include_str!("../page/index.html");
pub const SCRIPT: &str = include_str!("../page/app.js");
pub const STYLE: &str = include_str!("../page/style.css");
/// The static lab's Web Worker: it steps the WebAssembly module, paced to the clock.
pub const WORKER: &str = include_str!("../page/worker.js");
/// The file name of the static lab's WebAssembly module.
pub const WASM: &str = "heli_lab.wasm";

/// Where the page's simulation runs.
pub enum Transport<'a> {
    /// In `heli lab`: commands, events and downloads over HTTP, with this start's secret.
    Server { secret: &'a str },
    /// In the page's Web Worker (the static lab).
    Worker,
}

/// index.html for `transport`.
pub fn index(transport: Transport) -> String {
    let (name, secret) = match transport {
        Transport::Server { secret } => ("server", secret),
        Transport::Worker => ("worker", ""),
    };
    INDEX
        .replace("{{transport}}", name)
        .replace("{{secret}}", secret)
}

/// Writes the static lab into `dir` (made if need be): the page, its worker and `wasm`, the
/// module of the `heli-lab-web` crate. Each file is replaced whole or not at all.
pub fn write_static(dir: &Path, wasm: &[u8]) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("cannot make {}: {e}", dir.display()))?;
    let index = index(Transport::Worker);
    let files: [(&str, &[u8]); 5] = [
        ("index.html", index.as_bytes()),
        ("app.js", SCRIPT.as_bytes()),
        ("style.css", STYLE.as_bytes()),
        ("worker.js", WORKER.as_bytes()),
        (WASM, wasm),
    ];
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = dir.join(name);
        harness::results::write_atomically(&path, |w| std::io::Write::write_all(w, bytes))?;
        written.push(path);
    }
    Ok(written)
}
