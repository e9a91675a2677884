//! FMI 3.0 over the same safe core as FMI 2.0: the functions as safe methods
//! ([`functions`]), and with the feature `c-api` the C API of `fmi3Functions.h` ([`api`]) that
//! [`crate::export_fmi3!`] exports.
//!
//! What an FMI 3.0 FMU of this layer offers: Co-Simulation without event mode, intermediate
//! update or early return (the plant's stops are located by its own integrator within each
//! step, so an importer gains nothing from events); Model Exchange for a model with
//! continuous states, its event indicators as variables; Float64, Int32 and Boolean
//! variables, the independent variable `time`, FMU states with serialization, and directional
//! and adjoint derivatives where the model has them. Its modelDescription.xml is
//! [`crate::description::model_description_fmi3`], from the same variable table.

#[cfg(feature = "c-api")]
pub mod api;
#[cfg(feature = "c-api")]
mod c_logger;
pub mod functions;

/// Exports every function of `fmi3Functions.h` for the model type `$model`: the common,
/// Co-Simulation and Model Exchange ones, and those of what the FMU does not offer (Scheduled
/// Execution, clocks, configuration mode, event mode in Co-Simulation), which answer fmi3Error
/// with the reason.
///
/// Use it once per cdylib, beside [`crate::export_fmi2!`]: one library then serves the FMU's
/// FMI 2.0 and FMI 3.0 archives. Each function is checked at compile time against the type
/// bindgen made from the official `fmi3FunctionTypes.h` (`fmi3DoStepTYPE`, ...).
#[cfg(feature = "c-api")]
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        mod fmi3_exports {
            use super::*;
            use $crate::fmi3::api;
            use $crate::fmi_sys::fmi3::*;
            use $crate::values;
            type M = $model;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const std::ffi::c_char {
                api::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                instance: fmi3Instance,
                loggingOn: fmi3Boolean,
                nCategories: usize,
                categories: *const fmi3String
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::set_debug_logging::<M>(instance, loggingOn, nCategories, categories) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                resourcePath: fmi3String,
                visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback
            ) -> fmi3Instance {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::instantiate_model_exchange::<M>(instanceName, instantiationToken, resourcePath, visible, loggingOn, instanceEnvironment, logMessage) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                instanceName: fmi3String,
                instantiationToken: fmi3String,
                resourcePath: fmi3String,
                visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                eventModeUsed: fmi3Boolean,
                earlyReturnAllowed: fmi3Boolean,
                requiredIntermediateVariables: *const fmi3ValueReference,
                nRequiredIntermediateVariables: usize,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback,
                intermediateUpdate: fmi3IntermediateUpdateCallback
            ) -> fmi3Instance {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::instantiate_co_simulation::<M>(instanceName, instantiationToken, resourcePath, visible, loggingOn, eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables, nRequiredIntermediateVariables, instanceEnvironment, logMessage, intermediateUpdate) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                instanceName: fmi3String,
                _instantiationToken: fmi3String,
                _resourcePath: fmi3String,
                _visible: fmi3Boolean,
                loggingOn: fmi3Boolean,
                instanceEnvironment: fmi3InstanceEnvironment,
                logMessage: fmi3LogMessageCallback,
                _clockUpdate: fmi3ClockUpdateCallback,
                _lockPreemption: fmi3LockPreemptionCallback,
                _unlockPreemption: fmi3UnlockPreemptionCallback
            ) -> fmi3Instance {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::instantiate_not_offered::<M>("ScheduledExecution", instanceName, loggingOn, instanceEnvironment, logMessage) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeInstance(
                instance: fmi3Instance
            ) {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::free_instance::<M>(instance) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                instance: fmi3Instance,
                toleranceDefined: fmi3Boolean,
                tolerance: fmi3Float64,
                startTime: fmi3Float64,
                stopTimeDefined: fmi3Boolean,
                stopTime: fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::enter_initialization_mode::<M>(instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::exit_initialization_mode::<M>(instance) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterEventMode(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::enter_event_mode::<M>(instance) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Terminate(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::terminate::<M>(instance) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Reset(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::reset::<M>(instance) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat32(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3Float32,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetFloat32", "Float32", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut fmi3Float64,
                nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_float64::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt8(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3Int8,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetInt8", "Int8", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt8(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3UInt8,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetUInt8", "UInt8", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt16(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3Int16,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetInt16", "Int16", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt16(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3UInt16,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetUInt16", "UInt16", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt32(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut fmi3Int32,
                nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get::<M, values::Int32>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt32(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3UInt32,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetUInt32", "UInt32", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3Int64,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetInt64", "Int64", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3UInt64,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetUInt64", "UInt64", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBoolean(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *mut fmi3Boolean,
                nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get::<M, values::Boolean3>(instance, valueReferences, nValueReferences, values as *mut u8, nValues) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetString(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3String,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetString", "String", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBinary(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _valueSizes: *mut usize,
                _values: *mut fmi3Binary,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetBinary", "Binary", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetClock(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *mut fmi3Clock
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3GetClock", "Clock", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat32(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3Float32,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetFloat32", "Float32", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const fmi3Float64,
                nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::set::<M, values::Float64>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt8(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3Int8,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetInt8", "Int8", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt8(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3UInt8,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetUInt8", "UInt8", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt16(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3Int16,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetInt16", "Int16", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt16(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3UInt16,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetUInt16", "UInt16", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt32(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const fmi3Int32,
                nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::set::<M, values::Int32>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt32(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3UInt32,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetUInt32", "UInt32", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3Int64,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetInt64", "Int64", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt64(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3UInt64,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetUInt64", "UInt64", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBoolean(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                values: *const fmi3Boolean,
                nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::set::<M, values::Boolean3>(instance, valueReferences, nValueReferences, values as *const u8, nValues) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetString(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3String,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetString", "String", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBinary(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _valueSizes: *const usize,
                _values: *const fmi3Binary,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetBinary", "Binary", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetClock(
                instance: fmi3Instance,
                valueReferences: *const fmi3ValueReference,
                nValueReferences: usize,
                _values: *const fmi3Clock
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::no_variables_of::<M>(instance, "fmi3SetClock", "Clock", valueReferences, nValueReferences) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                instance: fmi3Instance,
                _valueReference: fmi3ValueReference,
                _nDependencies: *mut usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies = false: the dependencies are those of ModelStructure in modelDescription.xml") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                instance: fmi3Instance,
                _dependent: fmi3ValueReference,
                _elementIndicesOfDependent: *mut usize,
                _independents: *mut fmi3ValueReference,
                _elementIndicesOfIndependents: *mut usize,
                _dependencyKinds: *mut fmi3DependencyKind,
                _nDependencies: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3GetVariableDependencies", "providesPerElementDependencies = false: the dependencies are those of ModelStructure in modelDescription.xml") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFMUState(
                instance: fmi3Instance,
                FMUState: *mut fmi3FMUState
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_fmu_state::<M>(instance, FMUState) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFMUState(
                instance: fmi3Instance,
                FMUState: fmi3FMUState
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::set_fmu_state::<M>(instance, FMUState) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                instance: fmi3Instance,
                FMUState: *mut fmi3FMUState
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::free_fmu_state::<M>(instance, FMUState) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                instance: fmi3Instance,
                FMUState: fmi3FMUState,
                size: *mut usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::serialized_fmu_state_size::<M>(instance, FMUState, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                instance: fmi3Instance,
                FMUState: fmi3FMUState,
                serializedState: *mut fmi3Byte,
                size: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::serialize_fmu_state::<M>(instance, FMUState, serializedState, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                instance: fmi3Instance,
                serializedState: *const fmi3Byte,
                size: usize,
                FMUState: *mut fmi3FMUState
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::deserialize_fmu_state::<M>(instance, serializedState, size, FMUState) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                instance: fmi3Instance,
                unknowns: *const fmi3ValueReference,
                nUnknowns: usize,
                knowns: *const fmi3ValueReference,
                nKnowns: usize,
                seed: *const fmi3Float64,
                nSeed: usize,
                sensitivity: *mut fmi3Float64,
                nSensitivity: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::derivative::<M>(false, instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                instance: fmi3Instance,
                unknowns: *const fmi3ValueReference,
                nUnknowns: usize,
                knowns: *const fmi3ValueReference,
                nKnowns: usize,
                seed: *const fmi3Float64,
                nSeed: usize,
                sensitivity: *mut fmi3Float64,
                nSensitivity: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::derivative::<M>(true, instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3EnterConfigurationMode", &format!("{} has no structural parameters, so no configuration mode", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3ExitConfigurationMode", &format!("{} has no structural parameters, so no configuration mode", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _intervals: *mut fmi3Float64,
                _qualifiers: *mut fmi3IntervalQualifier
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3GetIntervalDecimal", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3GetIntervalFraction", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _shifts: *mut fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3GetShiftDecimal", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3GetShiftFraction", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _intervals: *const fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3SetIntervalDecimal", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3SetIntervalFraction", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _shifts: *const fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3SetShiftDecimal", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3SetShiftFraction", &format!("{} has no clocks", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3EvaluateDiscreteStates", &format!("{} has no event mode (hasEventMode = false): its stops are located within each step", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                instance: fmi3Instance,
                discreteStatesNeedUpdate: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean,
                nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
                valuesOfContinuousStatesChanged: *mut fmi3Boolean,
                nextEventTimeDefined: *mut fmi3Boolean,
                nextEventTime: *mut fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::update_discrete_states::<M>(instance, discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::enter_continuous_time_mode::<M>(instance) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                instance: fmi3Instance,
                noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
                enterEventMode: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::completed_integrator_step::<M>(instance, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(
                instance: fmi3Instance,
                time: fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::set_time::<M>(instance, time) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                instance: fmi3Instance,
                continuousStates: *const fmi3Float64,
                nContinuousStates: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::set_continuous_states::<M>(instance, continuousStates, nContinuousStates) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                instance: fmi3Instance,
                derivatives: *mut fmi3Float64,
                nContinuousStates: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_continuous::<M>(instance, $crate::calls::Continuous::Derivatives, derivatives, nContinuousStates) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                instance: fmi3Instance,
                eventIndicators: *mut fmi3Float64,
                nEventIndicators: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_continuous::<M>(instance, $crate::calls::Continuous::EventIndicators, eventIndicators, nEventIndicators) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                instance: fmi3Instance,
                continuousStates: *mut fmi3Float64,
                nContinuousStates: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_continuous::<M>(instance, $crate::calls::Continuous::States, continuousStates, nContinuousStates) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                instance: fmi3Instance,
                nominals: *mut fmi3Float64,
                nContinuousStates: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_continuous::<M>(instance, $crate::calls::Continuous::Nominals, nominals, nContinuousStates) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                instance: fmi3Instance,
                nEventIndicators: *mut usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_number_of::<M>(instance, false, nEventIndicators) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                instance: fmi3Instance,
                nContinuousStates: *mut usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::get_number_of::<M>(instance, true, nContinuousStates) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterStepMode(
                instance: fmi3Instance
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3EnterStepMode", &format!("{} has no event mode (hasEventMode = false): its stops are located within each step", <M as $crate::model::Model>::INFO.identifier)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                instance: fmi3Instance,
                _valueReferences: *const fmi3ValueReference,
                _nValueReferences: usize,
                _orders: *const fmi3Int32,
                _values: *mut fmi3Float64,
                _nValues: usize
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3GetOutputDerivatives", "output derivatives are not provided (maxOutputDerivativeOrder = 0)") }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DoStep(
                instance: fmi3Instance,
                currentCommunicationPoint: fmi3Float64,
                communicationStepSize: fmi3Float64,
                noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
                eventHandlingNeeded: *mut fmi3Boolean,
                terminateSimulation: *mut fmi3Boolean,
                earlyReturn: *mut fmi3Boolean,
                lastSuccessfulTime: *mut fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::do_step::<M>(instance, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                instance: fmi3Instance,
                _clockReference: fmi3ValueReference,
                _activationTime: fmi3Float64
            ) -> fmi3Status {
                // SAFETY: the importer's arguments, as the layer's function takes them (the
                // standard's contract).
                unsafe { api::not_offered::<M>(instance, "fmi3ActivateModelPartition", "Scheduled Execution is not offered") }
            }

            // Each export has exactly the type that bindgen made from fmi3FunctionTypes.h.
            const _: [(); 0] = {
                let _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
                let _: fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
                let _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
                let _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
                let _: fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
                let _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
                let _: fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
                let _: fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
                let _: fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
                let _: fmi3TerminateTYPE = Some(fmi3Terminate);
                let _: fmi3ResetTYPE = Some(fmi3Reset);
                let _: fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
                let _: fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
                let _: fmi3GetInt8TYPE = Some(fmi3GetInt8);
                let _: fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
                let _: fmi3GetInt16TYPE = Some(fmi3GetInt16);
                let _: fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
                let _: fmi3GetInt32TYPE = Some(fmi3GetInt32);
                let _: fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
                let _: fmi3GetInt64TYPE = Some(fmi3GetInt64);
                let _: fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
                let _: fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
                let _: fmi3GetStringTYPE = Some(fmi3GetString);
                let _: fmi3GetBinaryTYPE = Some(fmi3GetBinary);
                let _: fmi3GetClockTYPE = Some(fmi3GetClock);
                let _: fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
                let _: fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
                let _: fmi3SetInt8TYPE = Some(fmi3SetInt8);
                let _: fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
                let _: fmi3SetInt16TYPE = Some(fmi3SetInt16);
                let _: fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
                let _: fmi3SetInt32TYPE = Some(fmi3SetInt32);
                let _: fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
                let _: fmi3SetInt64TYPE = Some(fmi3SetInt64);
                let _: fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
                let _: fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
                let _: fmi3SetStringTYPE = Some(fmi3SetString);
                let _: fmi3SetBinaryTYPE = Some(fmi3SetBinary);
                let _: fmi3SetClockTYPE = Some(fmi3SetClock);
                let _: fmi3GetNumberOfVariableDependenciesTYPE = Some(fmi3GetNumberOfVariableDependencies);
                let _: fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
                let _: fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
                let _: fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
                let _: fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
                let _: fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
                let _: fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
                let _: fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
                let _: fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
                let _: fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
                let _: fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
                let _: fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
                let _: fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
                let _: fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
                let _: fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
                let _: fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
                let _: fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
                let _: fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
                let _: fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
                let _: fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
                let _: fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
                let _: fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
                let _: fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
                let _: fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
                let _: fmi3SetTimeTYPE = Some(fmi3SetTime);
                let _: fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
                let _: fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
                let _: fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
                let _: fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
                let _: fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
                let _: fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
                let _: fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
                let _: fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
                let _: fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
                let _: fmi3DoStepTYPE = Some(fmi3DoStep);
                let _: fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);
                []
            };
        }
    };
}
