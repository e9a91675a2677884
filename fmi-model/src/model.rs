//! What a model provides: its variable table and its physics. Nothing here knows of C.

pub use model_description::{Causality, DefaultExperiment, Initial, Variability};

/// How the FMI layer reads and writes one variable of a model `M`.
///
/// `get` may compute (an output from states and inputs); `set` stores the raw value and is
/// also used to restore a serialized FMU state, so it exists for every settable variable.
pub enum Access<M> {
    Real {
        get: fn(&M) -> f64,
        set: Option<fn(&mut M, f64)>,
    },
    Integer {
        get: fn(&M) -> i32,
        set: Option<fn(&mut M, i32)>,
    },
    Boolean {
        get: fn(&M) -> bool,
        set: Option<fn(&mut M, bool)>,
    },
}

/// Which inputs an output depends on directly (direct feedthrough), for ModelStructure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dependencies {
    /// Not an output, or not declared.
    None,
    /// The output depends on the states only (no direct feedthrough).
    StatesOnly,
    /// The output depends on these inputs (by name) and on the states.
    Inputs(&'static [&'static str]),
}

/// One row of a model's variable table: everything modelDescription.xml says of the variable,
/// and how to reach it. The start value is not here: it is read from `M::default()`.
pub struct Variable<M> {
    pub name: &'static str,
    pub value_reference: u32,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// A unit name known to [`crate::units`], or "" for none.
    pub unit: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The value must be strictly greater than `min` (e.g. an inertia > 0). The XML can only
    /// say `min`; the layer enforces the strict bound and names it in its error.
    pub min_exclusive: bool,
    pub nominal: Option<f64>,
    pub dependencies: Dependencies,
    /// For the derivative of a continuous state (model exchange): the state's name.
    pub derivative_of: Option<&'static str>,
    pub access: Access<M>,
}

/// The settable [`Access`] of a field of the model (a path below it, e.g. `p.m_H`), for a
/// Real variable, or with `bool:` or `int:` before the path for a Boolean or Integer one.
#[macro_export]
macro_rules! field {
    (bool: $($f:ident).+) => {
        $crate::Access::Boolean { get: |m| m.$($f).+, set: Some(|m, b| m.$($f).+ = b) }
    };
    (int: $($f:ident).+) => {
        $crate::Access::Integer { get: |m| m.$($f).+, set: Some(|m, i| m.$($f).+ = i) }
    };
    ($($f:ident).+) => {
        $crate::Access::Real { get: |m| m.$($f).+, set: Some(|m, x| m.$($f).+ = x) }
    };
}

impl<M> Access<M> {
    /// A Real that is computed and cannot be set.
    pub const fn real(get: fn(&M) -> f64) -> Self {
        Access::Real { get, set: None }
    }

    /// A Boolean that is computed and cannot be set.
    pub const fn boolean(get: fn(&M) -> bool) -> Self {
        Access::Boolean { get, set: None }
    }
}

/// One row of a variable table reads `Variable::parameter("m_H", 6, field!(p.m_H)).unit("kg")
/// .above(0.0).text("...")`: a constructor per kind of variable, then what it has.
impl<M> Variable<M> {
    /// A fixed parameter.
    pub const fn parameter(name: &'static str, value_reference: u32, access: Access<M>) -> Self {
        Self::new(
            name,
            value_reference,
            Causality::Parameter,
            Variability::Fixed,
            access,
        )
    }

    /// An input: continuous, or discrete for an Integer or a Boolean.
    pub const fn input(name: &'static str, value_reference: u32, access: Access<M>) -> Self {
        let variability = match access {
            Access::Real { .. } => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Self::new(name, value_reference, Causality::Input, variability, access)
    }

    /// An output computed from the states only (no direct feedthrough; see
    /// [`Variable::depends_on`]); continuous, or discrete for a Boolean.
    pub const fn output(name: &'static str, value_reference: u32, access: Access<M>) -> Self {
        let variability = match access {
            Access::Real { .. } => Variability::Continuous,
            _ => Variability::Discrete,
        };
        Variable {
            initial: Some(Initial::Calculated),
            dependencies: Dependencies::StatesOnly,
            ..Self::new(
                name,
                value_reference,
                Causality::Output,
                variability,
                access,
            )
        }
    }

    /// A parameter computed from the others when initialization mode is entered or left.
    pub const fn calculated(name: &'static str, value_reference: u32, access: Access<M>) -> Self {
        Variable {
            initial: Some(Initial::Calculated),
            ..Self::new(
                name,
                value_reference,
                Causality::CalculatedParameter,
                Variability::Fixed,
                access,
            )
        }
    }

    /// A continuous state that is neither an output nor otherwise in the table (model
    /// exchange needs every state to be a variable): local, computed at initialization.
    pub const fn state(name: &'static str, value_reference: u32, access: Access<M>) -> Self {
        Variable {
            initial: Some(Initial::Calculated),
            ..Self::new(
                name,
                value_reference,
                Causality::Local,
                Variability::Continuous,
                access,
            )
        }
    }

    /// The derivative of the continuous state `state` (model exchange), computed from the
    /// states and inputs; the derivatives' order in the table is the order of the state vector
    /// of [`Model::continuous_states`]. [`Variable::depends_on`] names the states and inputs
    /// it depends on.
    pub const fn derivative(
        name: &'static str,
        value_reference: u32,
        state: &'static str,
        access: Access<M>,
    ) -> Self {
        // A computed local like a state, that names its state.
        Variable {
            dependencies: Dependencies::StatesOnly,
            derivative_of: Some(state),
            ..Self::state(name, value_reference, access)
        }
    }

    /// A parameter that may be changed between steps (variability tunable): the model's
    /// `update` runs after each such change.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// The nominal value (of a continuous state: its scale for the importer's error control).
    pub const fn nominal(mut self, nominal: f64) -> Self {
        self.nominal = Some(nominal);
        self
    }

    /// The description.
    pub const fn text(mut self, description: &'static str) -> Self {
        self.description = description;
        self
    }

    /// The unit, a name known to [`crate::units`].
    pub const fn unit(mut self, unit: &'static str) -> Self {
        self.unit = unit;
        self
    }

    /// Values from `min` to `max`, both allowed.
    pub const fn range(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.max = Some(max);
        self
    }

    /// Values of at least `min`.
    pub const fn at_least(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    /// Values strictly greater than `min` (an inertia > 0).
    pub const fn above(mut self, min: f64) -> Self {
        self.min = Some(min);
        self.min_exclusive = true;
        self
    }

    /// Values strictly greater than `min` and at most `max`.
    pub const fn above_to(mut self, min: f64, max: f64) -> Self {
        self.min = Some(min);
        self.min_exclusive = true;
        self.max = Some(max);
        self
    }

    /// An output with direct feedthrough from these inputs (by name); for a derivative, the
    /// states and inputs it depends on.
    pub const fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.dependencies = Dependencies::Inputs(inputs);
        self
    }

    /// A variable with no unit, bounds or dependencies; see the constructors above.
    pub const fn new(
        name: &'static str,
        value_reference: u32,
        causality: Causality,
        variability: Variability,
        access: Access<M>,
    ) -> Self {
        Variable {
            name,
            value_reference,
            description: "",
            causality,
            variability,
            initial: None,
            unit: "",
            min: None,
            max: None,
            min_exclusive: false,
            nominal: None,
            dependencies: Dependencies::None,
            derivative_of: None,
            access,
        }
    }

    /// The FMI type of the variable.
    pub fn kind(&self) -> model_description::VariableType {
        match self.access {
            Access::Real { .. } => model_description::VariableType::Real,
            Access::Integer { .. } => model_description::VariableType::Integer,
            Access::Boolean { .. } => model_description::VariableType::Boolean,
        }
    }

    /// The allowed range as text for error messages, e.g. "(0, inf)" or "[-1.0472, 1.0472]".
    pub fn range_text(&self) -> String {
        let lo = self.min.map_or("-inf".to_string(), |x| x.to_string());
        let hi = self.max.map_or("inf".to_string(), |x| x.to_string());
        let open = if self.min_exclusive || self.min.is_none() {
            '('
        } else {
            '['
        };
        let close = if self.max.is_none() { ')' } else { ']' };
        format!("{open}{lo}, {hi}{close}")
    }

    /// Whether `x` is allowed (finite and within the bounds).
    #[inline]
    pub fn admits(&self, x: f64) -> bool {
        Bounds::of(self).contains(x)
    }
}

/// The values a Real or Integer variable admits as one closed interval of finite numbers:
/// two comparisons per value, which NaN and the infinities fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    lo: f64,
    hi: f64,
}

impl Bounds {
    pub fn of<M>(v: &Variable<M>) -> Self {
        let lo = match v.min {
            // The least float above min: x > min exactly where x >= it.
            Some(min) if v.min_exclusive => min.next_up(),
            Some(min) => min,
            None => -f64::MAX,
        };
        let hi = v.max.unwrap_or(f64::MAX);
        // Infinite bounds admit the finite numbers up to them (a NaN bound stays: it admits
        // nothing, as its comparisons did).
        Bounds {
            lo: if lo < -f64::MAX { -f64::MAX } else { lo },
            hi: if hi > f64::MAX { f64::MAX } else { hi },
        }
    }

    #[inline(always)]
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
}

/// The identity of a model: what modelDescription.xml and the documentation say of it.
pub struct ModelInfo {
    /// modelIdentifier: the name of the shared library and of the .fmu.
    pub identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub author: &'static str,
    pub default_experiment: DefaultExperiment,
}

/// An error a model reports; the layer turns it into fmi2Error and a log line.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelError(pub String);

impl std::error::Error for ModelError {}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// How a step can go wrong.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step could not be completed but the instance is intact (fmi2Discard); the model
    /// must leave its state as it was before the step.
    Discard(String),
    /// The instance cannot go on (fmi2Error).
    Error(String),
    /// The simulation is over as the model defines it (fmi2Discard, and fmi2Terminated is
    /// true): the model has advanced to `at`, within the step, and says why.
    Terminate { at: f64, why: String },
}

/// What a step may use from the importer: the tolerance given to fmi2SetupExperiment and a
/// sink for event messages (category logEvents).
pub struct StepContext<'a> {
    pub tolerance: Option<f64>,
    pub events: &'a mut dyn FnMut(&str),
}

/// A model that the layer can export as an FMI 2.0 co-simulation FMU.
///
/// The layer owns the call sequence, argument checks, logging and FMU state; the model owns its
/// variables and physics. `Clone` is the deep copy behind fmi2GetFMUstate.
pub trait Model: Clone + Default + Send + 'static {
    /// Who the model is.
    const INFO: ModelInfo;

    /// The variable table: the single source of the value references, modelDescription.xml,
    /// the documentation and the GUID.
    fn variables() -> &'static [Variable<Self>];

    /// Checks the parameters together (beyond each variable's own range) and computes what
    /// depends on them (calculated parameters, cached matrices). Called when the importer
    /// enters and leaves initialization mode, after each set in initialization mode, and after
    /// an FMU state was deserialized.
    fn update(&mut self) -> Result<(), ModelError>;

    /// Sets the initial state at `start_time` from the start parameters (after
    /// [`Model::update`] succeeded).
    fn start(&mut self, start_time: f64);

    /// The folder of the FMU's `resources/` (from fmuResourceLocation), given after the model
    /// is made (at instantiation and reset); a model that reads files keeps it.
    fn resources(&mut self, _folder: &std::path::Path) {}

    /// Advances the model from `t` to `t + h` with the inputs held constant.
    fn do_step(&mut self, t: f64, h: f64, ctx: &mut StepContext) -> Result<(), StepError>;

    /// Whether every output is finite, asked after each successful step (fmi2DoStep never
    /// returns fmi2OK with an output that is not). The default evaluates every Real output;
    /// a model whose outputs cost more than a check of what they are made of overrides it.
    fn outputs_finite(&self) -> bool {
        real_outputs_finite(self)
    }

    /// The internal state that is not in the variable table (integrator states, contact
    /// flags), for serialization. Together with the settable variables it must determine the
    /// model completely.
    fn save_internal(&self, out: &mut Vec<f64>);

    /// Restores what [`Model::save_internal`] wrote; an error if it cannot be the model's.
    fn load_internal(&mut self, data: &[f64]) -> Result<(), ModelError>;

    // Model exchange, offered by a model whose table has derivatives
    // ([`Variable::derivative`]); the defaults are those of a model without states.

    /// The number of event indicators.
    const EVENT_INDICATORS: usize = 0;

    /// The names of the event indicators, which FMI 3.0 makes variables (one per indicator,
    /// or none: then `event_indicator_1`, ...).
    const EVENT_INDICATOR_NAMES: &'static [&'static str] = &[];

    /// The continuous states, in the order of the derivatives in the table.
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Sets the continuous states (the importer's integrator moves them).
    fn set_continuous_states(&mut self, _x: &[f64]) {}

    /// The derivatives of the continuous states at the current states and inputs.
    fn derivatives(&self, _dx: &mut [f64]) {}

    /// The event indicators at the current states and inputs: an event is a change of sign
    /// (from > 0 to <= 0 or back) of one of them.
    fn event_indicators(&self, _z: &mut [f64]) {}

    /// At an event at time `t` (fmi2NewDiscreteStates): makes the discrete state consistent
    /// with the continuous one, which it may change; returns whether it changed the
    /// continuous states.
    fn event_update(&mut self, _t: f64, _ctx: &mut StepContext) -> bool {
        false
    }

    /// Whether [`Model::directional_derivative`] is offered (providesDirectionalDerivative).
    const DIRECTIONAL_DERIVATIVE: bool = false;

    /// The derivatives of the variables `unknowns` (indices into the table: derivatives and
    /// outputs) along the direction `seed` of the variables `knowns` (states and inputs),
    /// into `out`, at the current point; exact (not a finite difference).
    fn directional_derivative(
        &self,
        _unknowns: &[usize],
        _knowns: &[usize],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<(), ModelError> {
        Err(ModelError("no directional derivatives".into()))
    }
}

/// Whether the model offers model exchange: its table has derivatives.
pub fn has_model_exchange<M: Model>() -> bool {
    M::variables().iter().any(|v| v.derivative_of.is_some())
}

/// The position of continuous state `name` in the state vector (the table's order of the
/// derivatives), if it is one.
pub fn state_index<M: Model>(name: &str) -> Option<usize> {
    M::variables()
        .iter()
        .filter_map(|v| v.derivative_of)
        .position(|s| s == name)
}

/// The direction of a [`Model::directional_derivative`] call: `seed` on `knowns` (table
/// indices), split into the continuous states (see [`state_index`]) and the inputs named in
/// `inputs` (in that order); a known that is neither is refused, with what is allowed.
pub fn direction<M: Model>(
    knowns: &[usize],
    seed: &[f64],
    inputs: &[&str],
) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
    let (mut dx, mut du) = (vec![0.0; state_count::<M>()], vec![0.0; inputs.len()]);
    for (&k, &s) in knowns.iter().zip(seed) {
        let name = M::variables()[k].name;
        if let Some(i) = state_index::<M>(name) {
            dx[i] += s;
        } else if let Some(i) = inputs.iter().position(|n| *n == name) {
            du[i] += s;
        } else {
            let states: Vec<&str> = M::variables()
                .iter()
                .filter_map(|v| v.derivative_of)
                .collect();
            return Err(ModelError(format!(
                "vKnown_ref names {name}; the knowns must be continuous states ({}) or inputs ({})",
                states.join(", "),
                inputs.join(", ")
            )));
        }
    }
    Ok((dx, du))
}

/// What an unknown of a [`Model::directional_derivative`] call is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Unknown {
    /// The derivative of continuous state `i` (see [`state_index`]).
    Derivative(usize),
    /// Continuous state `i` itself (an output that is a state, or a state as a local).
    State(usize),
    /// Any other variable, by name: the model says whether it is an output it differentiates.
    Other(&'static str),
}

/// Fills `out[k]` with the derivative of `unknowns[k]` (table indices) that `value` gives for
/// it; `value` answers None for a variable that is no allowed unknown, which is refused with
/// the allowed kinds named. The part of a directional derivative that every model shares.
pub fn unknowns_along<M: Model>(
    unknowns: &[usize],
    out: &mut [f64],
    mut value: impl FnMut(Unknown) -> Option<f64>,
) -> Result<(), ModelError> {
    for (o, &u) in out.iter_mut().zip(unknowns) {
        let v = &M::variables()[u];
        let unknown = match (
            v.derivative_of.and_then(state_index::<M>),
            state_index::<M>(v.name),
        ) {
            (Some(i), _) => Unknown::Derivative(i),
            (None, Some(i)) => Unknown::State(i),
            (None, None) => Unknown::Other(v.name),
        };
        *o = value(unknown).ok_or_else(|| {
            ModelError(format!(
                "vUnknown_ref names {}; the unknowns must be state derivatives, states or Real \
                 outputs",
                v.name
            ))
        })?;
    }
    Ok(())
}

/// Whether every Real output of `m` is finite, each evaluated by its getter: the default of
/// [`Model::outputs_finite`], and the reference of a model's own.
pub fn real_outputs_finite<M: Model>(m: &M) -> bool {
    M::variables().iter().all(|v| match v.access {
        Access::Real { get, .. } if v.causality == Causality::Output => get(m).is_finite(),
        _ => true,
    })
}

/// The number of continuous states.
pub fn state_count<M: Model>() -> usize {
    M::variables()
        .iter()
        .filter(|v| v.derivative_of.is_some())
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule, as the standard says it: finite, at least min (above it where exclusive),
    /// at most max.
    fn allowed(min: Option<f64>, exclusive: bool, max: Option<f64>, x: f64) -> bool {
        x.is_finite()
            && min.is_none_or(|lo| if exclusive { x > lo } else { x >= lo })
            && max.is_none_or(|hi| x <= hi)
    }

    #[test]
    fn bounds_admit_exactly_the_finite_values_the_rule_admits() {
        let edges = [
            f64::NEG_INFINITY,
            -f64::MAX,
            -1.0,
            -f64::MIN_POSITIVE,
            -0.0,
            0.0,
            f64::MIN_POSITIVE,
            1e-300,
            0.5,
            1.0,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        let near = |b: f64| [b, b.next_down(), b.next_up()];
        let values: Vec<f64> = edges.iter().flat_map(|&b| near(b)).collect();
        let bounds: Vec<Option<f64>> = std::iter::once(None)
            .chain(values.iter().map(|&b| Some(b)))
            .collect();
        let mut v = Variable::<()>::input("u", 0, Access::real(|_| 0.0));
        for &min in &bounds {
            for exclusive in [false, true] {
                for &max in &bounds {
                    (v.min, v.min_exclusive, v.max) = (min, exclusive, max);
                    let b = Bounds::of(&v);
                    for &x in &values {
                        assert_eq!(
                            b.contains(x),
                            allowed(min, exclusive, max, x),
                            "min {min:?} (exclusive {exclusive}), max {max:?}, x {x:e}"
                        );
                    }
                }
            }
        }
    }
}
