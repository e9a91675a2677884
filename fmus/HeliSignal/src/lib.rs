//! The shared library of HeliSignal.fmu: the FMI 2.0 functions of `fmi2Functions.h`, exported by
//! `fmi2-export` for the model of the `heli-signal` crate, which the harness also uses.

fmi2_export::export_fmi2!(heli_signal::HeliSignal);
