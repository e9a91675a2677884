// Export only the fmi2* functions: rustc's own version script exports every #[no_mangle] item of
// the dependencies too (fmi-sys's logger helper callback_log); a second version script names it
// local. (GNU ld's --exclude-libs does the same, but zig's linker rejects it.)
use std::path::PathBuf;

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let script = out.join("hide.map");
    std::fs::write(&script, "{ global: fmi2*; local: callback_log; *; };\n")
        .expect("writes the version script");
    println!(
        "cargo:rustc-cdylib-link-arg=-Wl,--version-script={}",
        script.display()
    );
}
