//! Gain: y = k u + c with direct feedthrough, x' = u (an integrator, no feedthrough). It
//! discards the step that starts at or after `discard_at`, fails the one after `error_at`, and
//! ends the simulation at `terminate_at`.

use fmi_export::*;

#[derive(Debug, Clone)]
pub struct Gain {
    pub u: f64,
    pub x: f64,
    pub k: f64,
    pub c: f64,
    pub discard_at: f64,
    pub error_at: f64,
    pub terminate_at: f64,
    /// While true, x holds still.
    pub hold: bool,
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
            terminate_at: 1e300,
            hold: false,
        }
    }
}

type V = Variable<Gain>;

#[rustfmt::skip]
static VARS: &[V] = &[
    V::input("u", 1, field!(u)).unit("V"),
    V::input("hold", 4, field!(bool: hold)),
    V::output("y", 2, Access::real(|m| m.k * m.u + m.c)).unit("V").depends_on(&["u"]),
    V::output("x", 3, Access::real(|m| m.x)).unit("V.s"),
    V::parameter("k", 10, field!(k)),
    V::parameter("c", 11, field!(c)),
    V::parameter("discard_at", 12, field!(discard_at)),
    V::parameter("error_at", 13, field!(error_at)),
    V::parameter("terminate_at", 14, field!(terminate_at)),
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
    fn start(&mut self, _start_time: f64) {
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
        if t + h > self.terminate_at + 1e-12 {
            // Like the Reference FMUs' Stair: the simulation ends inside this step.
            self.x += self.u * (self.terminate_at - t).max(0.0);
            return Err(StepError::Terminate {
                at: self.terminate_at.max(t),
                why: format!("asked to terminate at t = {}", self.terminate_at),
            });
        }
        if !self.hold {
            self.x += self.u * h;
        }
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

fmi_export::export_fmi2!(crate::Gain);
