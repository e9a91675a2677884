//! The lab's page, one for both labs: `heli lab` serves it with the secret of its start, and
//! the static lab writes it beside its worker and WebAssembly module, where the simulation
//! runs in the browser.
use std::path::{Path, PathBuf};

pub const INDEX: &str = include_str!("../page/index.html");

/// The page's files besides index.html: name, content type, text. uPlot (the charts) is
/// vendored from npm by scripts/vendor.sh.
pub const ASSETS: [(&str, &str, &str); 5] = [
    (
        "app.js",
        "text/javascript; charset=utf-8",
        include_str!("../page/app.js"),
    ),
    (
        "style.css",
        "text/css; charset=utf-8",
        include_str!("../page/style.css"),
    ),
    // The static lab's Web Worker: it steps the WebAssembly module, paced to the clock.
    (
        "worker.js",
        "text/javascript; charset=utf-8",
        include_str!("../page/worker.js"),
    ),
    (
        "uPlot.iife.min.js",
        "text/javascript; charset=utf-8",
        include_str!("../page/vendor/uPlot.iife.min.js"),
    ),
    (
        "uPlot.min.css",
        "text/css; charset=utf-8",
        include_str!("../page/vendor/uPlot.min.css"),
    ),
];

/// The asset called `name`: its content type and text.
pub fn asset(name: &str) -> Option<(&'static str, &'static str)> {
    ASSETS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, t, text)| (*t, *text))
}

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
    let mut files: Vec<(&str, &[u8])> = vec![("index.html", index.as_bytes())];
    files.extend(ASSETS.iter().map(|(n, _, text)| (*n, text.as_bytes())));
    files.push((WASM, wasm));
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = dir.join(name);
        harness::results::write_atomically(&path, |w| std::io::Write::write_all(w, bytes))?;
        written.push(path);
    }
    Ok(written)
}
