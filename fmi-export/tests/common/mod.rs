//! A first-order lag y' = (u - y)/tau as a toy model for testing the layer.
//! u = -1 makes the step discard, u = 666 makes it panic.

use fmi_export::*;

#[derive(Debug, Clone)]
pub struct Lag {
    pub u: f64,
    pub y: f64,
    pub tau: f64,
    pub y0: f64,
    pub hold: bool,
    pub n: i32,
    pub rate: f64,
}

impl Default for Lag {
    fn default() -> Self {
        Lag {
            u: 0.0,
            y: 0.0,
            tau: 2.0,
            y0: 0.5,
            hold: false,
            n: 3,
            rate: 0.5,
        }
    }
}

pub const U: u32 = 1;
pub const Y: u32 = 2;
pub const TAU: u32 = 3;
pub const Y0: u32 = 4;
pub const HOLD: u32 = 5;
pub const N: u32 = 6;
pub const RATE: u32 = 7;

static VARS: &[Variable<Lag>] = &[
    Variable {
        unit: "V",
        ..Variable::new(
            "u",
            U,
            Causality::Input,
            Variability::Continuous,
            Access::Real {
                get: |m| m.u,
                set: Some(|m, x| m.u = x),
            },
        )
    },
    Variable {
        unit: "V",
        initial: Some(Initial::Calculated),
        dependencies: Dependencies::StatesOnly,
        ..Variable::new(
            "y",
            Y,
            Causality::Output,
            Variability::Continuous,
            Access::Real {
                get: |m| m.y,
                set: None,
            },
        )
    },
    Variable {
        unit: "s",
        min: Some(0.0),
        min_exclusive: true,
        max: Some(100.0),
        ..Variable::new(
            "tau",
            TAU,
            Causality::Parameter,
            Variability::Fixed,
            Access::Real {
                get: |m| m.tau,
                set: Some(|m, x| m.tau = x),
            },
        )
    },
    Variable {
        unit: "V",
        ..Variable::new(
            "y0",
            Y0,
            Causality::Parameter,
            Variability::Fixed,
            Access::Real {
                get: |m| m.y0,
                set: Some(|m, x| m.y0 = x),
            },
        )
    },
    Variable::new(
        "hold",
        HOLD,
        Causality::Parameter,
        Variability::Fixed,
        Access::Boolean {
            get: |m| m.hold,
            set: Some(|m, b| m.hold = b),
        },
    ),
    Variable {
        min: Some(0.0),
        max: Some(10.0),
        ..Variable::new(
            "n",
            N,
            Causality::Parameter,
            Variability::Fixed,
            Access::Integer {
                get: |m| m.n,
                set: Some(|m, i| m.n = i),
            },
        )
    },
    Variable {
        unit: "1/s",
        initial: Some(Initial::Calculated),
        ..Variable::new(
            "rate",
            RATE,
            Causality::CalculatedParameter,
            Variability::Fixed,
            Access::Real {
                get: |m| m.rate,
                set: None,
            },
        )
    },
];

impl Model for Lag {
    const INFO: ModelInfo = ModelInfo {
        identifier: "Lag",
        description: "first-order lag",
        version: "1",
        author: "tests",
        default_experiment: DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(1.0),
            tolerance: None,
            step_size: Some(0.1),
        },
    };
    fn variables() -> &'static [Variable<Self>] {
        VARS
    }
    fn update(&mut self) -> Result<(), ModelError> {
        if self.y0.abs() > 1e6 {
            return Err(ModelError(format!(
                "y0 = {} is too large together with tau = {}",
                self.y0, self.tau
            )));
        }
        self.rate = 1.0 / self.tau;
        Ok(())
    }
    fn start(&mut self, _start_time: f64) {
        self.y = self.y0;
    }
    fn do_step(&mut self, _t: f64, h: f64, ctx: &mut StepContext) -> Result<(), StepError> {
        if self.u == -1.0 {
            return Err(StepError::Discard("u = -1 asks for a discard".into()));
        }
        if self.u == 666.0 {
            panic!("u = 666 asks for a panic");
        }
        if !self.hold {
            self.y = self.u + (self.y - self.u) * (-h / self.tau).exp();
        }
        (ctx.events)("stepped");
        Ok(())
    }
    fn save_internal(&self, out: &mut Vec<f64>) {
        out.push(self.y);
    }
    fn load_internal(&mut self, data: &[f64]) -> Result<(), ModelError> {
        match data {
            [y] => {
                self.y = *y;
                Ok(())
            }
            _ => Err(ModelError("one value expected".into())),
        }
    }
}
