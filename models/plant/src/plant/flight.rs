//! One doStep's integration: the plant as the integrator's hybrid system (voltages held,
//! contact modes, stop events), and the step in the portable and the AVX build.

use super::*;

/// States this close to zero are zero: far below any physical meaning (a rotor that has
/// spun down for minutes), and it keeps the arithmetic out of subnormal numbers, which make
/// every operation about a hundred times slower.
pub(super) const TINY: f64 = 1e-150;

#[inline(always)]
pub(super) fn flush_tiny(x: State) -> State {
    x.map(|v| if v.abs() < TINY { 0.0 } else { v })
}

/// The plant during one doStep for the integrator: the voltages held, the contact modes, and
/// where the stop contacts are reported. `LINEAR` is the plant's `linear`, fixed for the
/// step, so that the stages do not test it.
pub(super) struct Flight<'a, const LINEAR: bool> {
    plant: &'a HeliPlant,
    contact: [Contact; 2],
    u_r: f64,
    u_s: f64,
    events: &'a mut dyn FnMut(&str),
}

impl<const LINEAR: bool> ode::Hybrid<6, N_EVENTS> for Flight<'_, LINEAR> {
    type Local = Anchor;

    #[inline(always)]
    fn local(&self, x: &State) -> Anchor {
        Anchor::new(x[ix::PHI_H])
    }

    #[inline(always)]
    fn local_after(&self, previous: &Anchor, x: &State) -> Anchor {
        previous.kept_near(x[ix::PHI_H])
    }

    #[inline(always)]
    fn derivative(&self, near: &Anchor, x: &State) -> State {
        self.plant
            .derivative::<LINEAR>(&self.contact, x, self.u_r, self.u_s, near)
    }

    #[inline(always)]
    fn events(&self, x: &State) -> [f64; N_EVENTS] {
        self.plant
            .event_values::<LINEAR>(&self.contact, x, self.u_r, self.u_s)
    }

    #[inline(always)]
    fn after_step(&self, x: State) -> State {
        flush_tiny(x)
    }

    fn on_event(&mut self, t: f64, x: &mut State) {
        self.plant
            .settle(t, &mut self.contact, x, self.u_r, self.u_s, self.events);
    }
}

impl HeliPlant {
    /// The derivative of the state in the current contact mode; sin and cos of phi_H come
    /// from `near`, an anchor close to x's phi_H; `LINEAR` is the plant's `linear`. Inlined into
    /// the integrator's stages.
    #[inline(always)]
    pub(super) fn derivative<const LINEAR: bool>(
        &self,
        contact: &[Contact; 2],
        x: &State,
        u_r: f64,
        u_s: f64,
        near: &Anchor,
    ) -> State {
        if LINEAR {
            return self.lin.rhs(x, [u_r - self.eq.U_R, u_s - self.eq.U_S]);
        }
        let trig = near.sin_cos(x[ix::PHI_H]);
        let dx = physics::rhs(&self.p, &self.coefficients, x, u_r, u_s, trig);
        held_at_stops(dx, contact)
    }

    /// Never inlined: only an axis at rest on a stop needs them, and LLVM, which takes libm's
    /// sin and cos for cheap, would otherwise compute them ahead of that test in every event
    /// function evaluation.
    #[inline(never)]
    pub(super) fn torques(&self, x: &State, u_r: f64, u_s: f64) -> [f64; 2] {
        let trig = physics::SinCos::of(x[ix::PHI_H]);
        let t = physics::axis_torques(&self.p, &self.coefficients, x, u_r, u_s, trig);
        [t.M_H, t.M_V]
    }

    /// The integration of [`HeliPlant::integrate`] as a [`Flight`]; where it ended, and the
    /// contact modes there.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn fly<const LINEAR: bool>(
        &self,
        t0: f64,
        t_end: f64,
        start: ode::Start<6, Anchor>,
        control: &ode::Control<6>,
        u_r: f64,
        u_s: f64,
        events: &mut dyn FnMut(&str),
    ) -> (
        Result<ode::Integrated<6, Anchor>, ode::Failure<6>>,
        [Contact; 2],
    ) {
        let mut flight = Flight::<LINEAR> {
            plant: self,
            contact: self.contact,
            u_r,
            u_s,
            events,
        };
        let end = ode::integrate(&mut flight, t0, t_end, start, control);
        (end, flight.contact)
    }

    /// Integrates from `t0` to `t_end` with the inputs held; on failure nothing changes.
    #[inline(always)]
    pub(super) fn integrate(
        &mut self,
        t0: f64,
        t_end: f64,
        rtol: f64,
        events: &mut dyn FnMut(&str),
    ) -> Result<(), StepError> {
        let (u_r, u_s) = self.saturated_inputs();
        let nominal_R = self.eq.omega_R.abs().max(1.0);
        let nominal_S = self.eq.omega_S.abs().max(1.0);
        let control = ode::Control {
            method: method_for(rtol),
            rtol,
            atol: [rtol * nominal_R, rtol, rtol, rtol * nominal_S, rtol, rtol],
            h: self.h_next,
        };
        let near = self.anchor.kept_near(self.x[ix::PHI_H]);
        let derivative = self.first_stage(&near, u_r, u_s);
        let start = ode::Start {
            x: self.x,
            local: near,
            derivative,
        };
        let (end, contact) = for_model!(self, fly(t0, t_end, start, &control, u_r, u_s, events));
        let end = end.map_err(|f| StepError::Discard(f.to_string()))?;
        self.contact = contact;
        self.x = end.x;
        self.h_next = end.h_next;
        self.anchor = end.local;
        self.carried = Some(Carried {
            x: end.x,
            contact: self.contact,
            u_r,
            u_s,
            dx: end.derivative,
            near: end.local,
            attitude: self.attitude(&end.local, &end.x),
        });
        Ok(())
    }

    /// Advances from `t` to `t + h` with the inputs held, at the relative tolerance `rtol`
    /// (default: the parameter `tolerance`), telling `events` of each stop contact; on failure
    /// nothing changes.
    #[inline]
    pub fn advance(
        &mut self,
        t: f64,
        h: f64,
        rtol: Option<f64>,
        events: &mut dyn FnMut(&str),
    ) -> Result<(), StepError> {
        let rtol = rtol.unwrap_or(self.tolerance).max(1e-13);
        self.integrate_on(self.cpu, t, t + h, rtol, events)
    }

    fmi_model::avx_multiversion! {
        /// [`HeliPlant::integrate`] in the build for `cpu`.
        pub(super) fn integrate_on(
            &mut self,
            cpu,
            t0: f64,
            t_end: f64,
            rtol: f64,
            events: &mut dyn FnMut(&str),
        ) -> Result<(), StepError> = integrate, portable integrate_portable, avx integrate_avx;
    }
}
