//! The controller as a model for the FMI layer: parameters, inputs, the LTI state, and the
//! exact step.
#![allow(non_snake_case)]

use crate::lead::{self, Design, Discrete, Lti, NW, NZ};
use fmi_model::cpu::Cpu;
use fmi_model::{ModelError, StepContext, StepError, Unknown};
use nalgebra::SVector;

/// The decoupled controllers of the lab: a double lead (2.9) on phi, a lead (2.8) on psi.
#[derive(Debug, Clone)]
pub struct HeliController {
    pub design: Design,
    /// Feed-forward voltages added to the compensator outputs: the equilibrium (2.5).
    pub U_FF_phi: f64,
    pub U_FF_psi: f64,
    /// The manual's factor -1 on the phi loop (G11 has a negative gain), +1 on psi.
    pub sign_phi: f64,
    pub sign_psi: f64,
    // Inputs.
    pub y_H: f64,
    pub y_V: f64,
    pub phi_ref: f64,
    pub psi_ref: f64,
    sys: Lti,
    /// The largest magnitudes in C and in D of `sys`, and of the feed-forward voltages: the
    /// outputs' bound in [`fmi_model::Model::outputs_finite`].
    largest: [f64; 3],
    discrete: Option<Discrete>,
    z: SVector<f64, NZ>,
    /// The CPU's features, asked once when the instance is made.
    cpu: Cpu,
}

/// The largest magnitude in `values` (NaN if one is NaN).
fn largest<'a>(values: impl IntoIterator<Item = &'a f64>) -> f64 {
    values.into_iter().fold(
        0.0,
        |m: f64, v| if v.is_nan() { f64::NAN } else { m.max(v.abs()) },
    )
}

impl Default for HeliController {
    /// The design chosen by `heli design` (see `crate::defaults`).
    fn default() -> Self {
        let design = crate::defaults::DESIGN;
        let mut c = HeliController {
            design,
            U_FF_phi: crate::defaults::U_FF_PHI,
            U_FF_psi: crate::defaults::U_FF_PSI,
            sign_phi: crate::defaults::SIGN_PHI,
            sign_psi: crate::defaults::SIGN_PSI,
            y_H: 0.0,
            y_V: 0.0,
            phi_ref: 0.0,
            psi_ref: 0.0,
            sys: lead::controller(&design),
            largest: [0.0; 3],
            discrete: None,
            z: SVector::zeros(),
            cpu: Cpu::detect(),
        };
        c.keep_largest();
        c
    }
}

impl HeliController {
    /// Keeps the largest magnitudes of the current C, D and feed-forward voltages.
    fn keep_largest(&mut self) {
        self.largest = [
            largest(self.sys.C.iter()),
            largest(self.sys.D.iter()),
            largest([self.U_FF_phi, self.U_FF_psi].iter()),
        ];
    }

    fn inputs(&self) -> SVector<f64, NW> {
        SVector::from([self.phi_ref, self.psi_ref, self.y_H, self.y_V])
    }

    /// The controller with these compensators and feed-forward voltages, no reference filter,
    /// started: what the design workflow closes its loops with.
    pub fn with_design(design: Design, U_FF_phi: f64, U_FF_psi: f64) -> Result<Self, ModelError> {
        let mut c = HeliController {
            design,
            U_FF_phi,
            U_FF_psi,
            ..HeliController::default()
        };
        fmi_model::Model::update(&mut c)?;
        fmi_model::Model::start(&mut c, 0.0);
        Ok(c)
    }

    /// The LTI system of the current parameters (without sign and feed-forward).
    pub fn lti(&self) -> &Lti {
        &self.sys
    }

    /// Advances the controller from t to t + h with its inputs held: the exact zero-order hold.
    #[inline]
    pub fn advance(&mut self, h: f64) -> Result<(), StepError> {
        self.advance_on(self.cpu, h)
    }

    fmi_model::avx_multiversion! {
        /// [`HeliController::advance_inline`] in the build for `cpu`.
        fn advance_on(&mut self, cpu, h: f64) -> Result<(), StepError>
            = advance_inline, portable advance_portable, avx advance_avx;
    }

    #[inline(always)]
    fn advance_inline(&mut self, h: f64) -> Result<(), StepError> {
        if self.discrete.as_ref().is_none_or(|d| d.h != h) {
            self.discrete = Some(lead::discretize(&self.sys, h));
        }
        let d = self.discrete.as_ref().expect("just made");
        let z = d.Phi * self.z + d.Gamma * self.inputs();
        if z.iter().any(|v| !v.is_finite()) {
            return Err(StepError::Discard(format!(
                "the controller state became non-finite with h = {h}"
            )));
        }
        self.z = z;
        Ok(())
    }

    /// The continuous state: the two reference filters, the double lead's two sections, the
    /// lead.
    pub fn states(&self) -> &SVector<f64, NZ> {
        &self.z
    }

    /// Its derivative A z + B w (model exchange: the continuous-time controller).
    pub fn state_derivative(&self) -> SVector<f64, NZ> {
        self.sys.A * self.z + self.sys.B * self.inputs()
    }

    /// Output `i` of [U_R, U_S, e_phi, e_psi] now.
    #[inline]
    pub fn output(&self, i: usize) -> f64 {
        let y = lead::output(&self.sys, &self.z, &self.inputs(), i);
        match i {
            0 => self.U_FF_phi + self.sign_phi * y,
            1 => self.U_FF_psi + self.sign_psi * y,
            _ => y,
        }
    }
}

impl fmi_model::Model for HeliController {
    const INFO: fmi_model::ModelInfo = crate::variables::INFO;

    fn variables() -> &'static [fmi_model::Variable<Self>] {
        crate::variables::VARIABLES
    }

    fn update(&mut self) -> Result<(), ModelError> {
        for (name, s) in [("sign_phi", self.sign_phi), ("sign_psi", self.sign_psi)] {
            if s != 1.0 && s != -1.0 {
                return Err(ModelError(format!(
                    "{name} = {s} is not allowed; allowed values are -1 and +1"
                )));
            }
        }
        self.sys = lead::controller(&self.design);
        self.keep_largest();
        self.discrete = None;
        Ok(())
    }

    fn start(&mut self, _start_time: f64) {
        // The filters start at the references, so that the start causes no transient; the
        // compensators start at rest.
        self.z = SVector::zeros();
        self.z[0] = self.phi_ref;
        self.z[1] = self.psi_ref;
    }

    #[inline]
    fn do_step(&mut self, _t: f64, h: f64, _ctx: &mut StepContext) -> Result<(), StepError> {
        self.advance(h)
    }

    /// By a bound first: |C z + D w| <= max|C| sum|z| + max|D| sum|w|, and the feed-forward;
    /// far below overflow, every output is finite. Else (or with a NaN anywhere) all four
    /// outputs in one product, C z + D w, then the feed-forward on the voltages.
    #[inline]
    fn outputs_finite(&self) -> bool {
        let [c, d, ff] = self.largest;
        let sum = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>();
        let bound = c * sum(self.z.as_slice()) + d * sum(self.inputs().as_slice()) + ff;
        if bound < 1e300 {
            return true;
        }
        let y = self.sys.C * self.z + self.sys.D * self.inputs();
        y.iter().all(|v| v.is_finite())
            && (self.U_FF_phi + self.sign_phi * y[0]).is_finite()
            && (self.U_FF_psi + self.sign_psi * y[1]).is_finite()
    }

    fn save_internal(&self, out: &mut Vec<f64>) {
        out.extend(self.z.iter());
    }

    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.z.as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.z = SVector::from_column_slice(x);
    }

    fn derivatives(&self, dx: &mut [f64]) {
        dx.copy_from_slice(self.state_derivative().as_slice());
    }

    const DIRECTIONAL_DERIVATIVE: bool = true;

    /// The controller is linear: A and B for the derivatives, C and D for the outputs (with
    /// the signs of the loops).
    fn directional_derivative(
        &self,
        unknowns: &[usize],
        knowns: &[usize],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        // w = [phi_ref, psi_ref, y_H, y_V], as in `inputs`.
        let (dz, dw) =
            fmi_model::direction::<Self>(knowns, seed, &["phi_ref", "psi_ref", "y_H", "y_V"])?;
        let (dz, dw) = (
            SVector::<f64, NZ>::from_column_slice(&dz),
            SVector::<f64, NW>::from_column_slice(&dw),
        );
        let ddz = self.sys.A * dz + self.sys.B * dw;
        let dy = self.sys.C * dz + self.sys.D * dw;
        fmi_model::unknowns_along::<Self>(unknowns, out, |u| match u {
            Unknown::Derivative(i) => Some(ddz[i]),
            Unknown::State(i) => Some(dz[i]),
            Unknown::Other("U_R") => Some(self.sign_phi * dy[0]),
            Unknown::Other("U_S") => Some(self.sign_psi * dy[1]),
            Unknown::Other("e_phi") => Some(dy[2]),
            Unknown::Other("e_psi") => Some(dy[3]),
            Unknown::Other(_) => None,
        })
    }

    fn load_internal(&mut self, data: &[f64]) -> Result<(), ModelError> {
        if data.len() != NZ || data.iter().any(|v| !v.is_finite()) {
            return Err(ModelError(format!(
                "serialized controller state: {} values, expected {NZ} finite ones",
                data.len()
            )));
        }
        self.z = SVector::from_column_slice(data);
        self.discrete = None;
        Ok(())
    }
}
