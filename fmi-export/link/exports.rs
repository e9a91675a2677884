// Export only the fmi2* functions of fmi2Functions.h, whatever the dependencies define with
// #[no_mangle] (fmi-sys's logger helper callback_log) and whichever linker links:
// - ELF (GNU ld, zig's lld): a second version script; rustc's own lists callback_log as global,
//   so it is named local here, and the wildcard stops lld from exporting every Rust symbol.
// - PE (zig's lld for windows-gnu exports every symbol without one): a .def file of the 44.
use std::path::PathBuf;

const FMI2_FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// Tells the linker to export only the 44 fmi2* functions (call from a cdylib's build.rs).
pub fn export_only_fmi2_functions() {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("windows") {
        let def = out.join("exports.def");
        let text = format!("EXPORTS\n    {}\n", FMI2_FUNCTIONS.join("\n    "));
        std::fs::write(&def, text).expect("writes the export list");
        println!("cargo:rustc-cdylib-link-arg={}", def.display());
        return;
    }
    if std::env::var("CARGO_CFG_TARGET_VENDOR").as_deref() == Ok("apple") {
        return;
    }
    let script = out.join("hide.map");
    std::fs::write(&script, "{ global: fmi2*; local: callback_log; *; };\n")
        .expect("writes the version script");
    println!(
        "cargo:rustc-cdylib-link-arg=-Wl,--version-script={}",
        script.display()
    );
}
