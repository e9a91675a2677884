// Export only the fmi2* functions: hide every symbol that comes from a dependency's archive
// (fmi-sys defines a #[no_mangle] logger helper that would otherwise be exported too).
fn main() {
    println!("cargo:rustc-cdylib-link-arg=-Wl,--exclude-libs,ALL");
}
