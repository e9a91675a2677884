//! The shared library of HeliPlant.fmu: the FMI 2.0 functions of `fmi2Functions.h`, exported by
//! `fmi-export` for the model of the `heli-plant` crate. Nothing else lives here, so that
//! crates which use the model (the design workflow, tests) do not get the `fmi2*` symbols.

fmi_export::export_fmi2!(heli_plant::HeliPlant);
fmi_export::export_fmi3!(heli_plant::HeliPlant);
