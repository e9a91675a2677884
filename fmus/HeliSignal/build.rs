// The FMI layer's one recipe for the exports of an FMU's shared library.
include!("../../fmi2-export/link/exports.rs");

fn main() {
    println!("cargo:rerun-if-changed=../../fmi2-export/link/exports.rs");
    export_only_fmi2_functions();
}
