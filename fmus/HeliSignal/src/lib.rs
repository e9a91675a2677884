//! The shared library of HeliSignal.fmu: the FMI 2.0 functions of `fmi2Functions.h`, exported by
//! `fmi-export` for the model of the `heli-signal` crate, which the harness also uses.

fmi_export::export_fmi2!(heli_signal::HeliSignal);
fmi_export::export_fmi3!(heli_signal::HeliSignal);
