//! Gain: y = k u + c with direct feedthrough, x' = u (an integrator, no feedthrough). It
//! discards the step that starts at or after `discard_at`, and fails the one after `error_at`.

use fmi2_export::*;

#[derive(Debug, Clone)]
pub struct Gain {
    pub u: f64,
    pub x: f64,
    pub k: f64,
    pub c: f64,
    pub discard_at: f64,
    pub error_at: f64,
}

impl Default for Gain {
    fn default() -> Self {
        Gain {
            u: 0.0,
            x: 0.0,
            k: 1.0,
            c: 0.0,
            discard_at: 1e300,
            error_at: 1e300,
        }
    }
}

macro_rules! param {
    ($f:ident, $vr:expr) => {
        Variable::new(
            stringify!($f),
            $vr,
            Causality::Parameter,
            Variability::Fixed,
            Access::Real {
                get: |m: &Gain| m.$f,
                set: Some(|m: &mut Gain, v| m.$f = v),
            },
        )
    };
}

static VARS: &[Variable<Gain>] = &[
    Variable {
        unit: "V",
        ..Variable::new(
            "u",
            1,
            Causality::Input,
            Variability::Continuous,
            Access::Real {
                get: |m| m.u,
                set: Some(|m, v| m.u = v),
            },
        )
    },
    Variable {
        unit: "V",
        initial: Some(Initial::Calculated),
        dependencies: Dependencies::Inputs(&["u"]),
        ..Variable::new(
            "y",
            2,
            Causality::Output,
            Variability::Continuous,
            Access::Real {
                get: |m| m.k * m.u + m.c,
                set: None,
            },
        )
    },
    Variable {
        unit: "V.s",
        initial: Some(Initial::Calculated),
        dependencies: Dependencies::StatesOnly,
        ..Variable::new(
            "x",
            3,
            Causality::Output,
            Variability::Continuous,
            Access::Real {
                get: |m| m.x,
                set: None,
            },
        )
    },
    param!(k, 10),
    param!(c, 11),
    param!(discard_at, 12),
    param!(error_at, 13),
];

impl Model for Gain {
    const INFO: ModelInfo = ModelInfo {
        identifier: "Gain",
        description: "y = k u + c, x' = u; Discard or Error on request (a test FMU of the harness)",
        version: "1",
        author: "heli-fmu tests",
        default_experiment: DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(1.0),
            tolerance: None,
            step_size: Some(0.01),
        },
    };
    fn variables() -> &'static [Variable<Self>] {
        VARS
    }
    fn update(&mut self) -> Result<(), ModelError> {
        Ok(())
    }
    fn start(&mut self) {
        self.x = 0.0;
    }
    fn do_step(&mut self, t: f64, h: f64, _ctx: &mut StepContext) -> Result<(), StepError> {
        if t >= self.discard_at - 1e-12 {
            return Err(StepError::Discard(format!(
                "asked to discard from t = {}",
                self.discard_at
            )));
        }
        if t >= self.error_at - 1e-12 {
            return Err(StepError::Error(format!(
                "asked to fail from t = {}",
                self.error_at
            )));
        }
        self.x += self.u * h;
        Ok(())
    }
    fn save_internal(&self, out: &mut Vec<f64>) {
        out.push(self.x);
    }
    fn load_internal(&mut self, d: &[f64]) -> Result<(), ModelError> {
        self.x = *d
            .first()
            .ok_or_else(|| ModelError("one value expected".into()))?;
        Ok(())
    }
}

fmi2_export::export_fmi2!(crate::Gain);
