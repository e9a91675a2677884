// The FMI layer's one recipe for the exports of an FMU's shared library.
include!("../../fmi-export/link/exports.rs");

fn main() {
    println!("cargo:rerun-if-changed=../../fmi-export/link/exports.rs");
    export_only(Exports::Fmi2);
}
