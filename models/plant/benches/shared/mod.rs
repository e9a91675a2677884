//! What the criterion bench (benches/do_step.rs) and examples/step_vs_peer measure alike: the
//! plant's fmi2DoStep at h = 1 ms in free flight through the C entry point, and its peer, the
//! bare right-hand side (1.1)-(1.7) evaluated as a step's stages would be.

use fmi_export::testing::Instance;
use heli_plant::physics::{equilibrium, rhs, Coefficients, Equilibrium, Params, SinCos, State};
use heli_plant::HeliPlant;
use std::hint::black_box;

/// The plant swinging freely from phistart_H = 10 deg, started over every 0.2 s, before the
/// unstable pitch axis reaches a stop.
pub struct FreeFlight {
    pub instance: Instance<HeliPlant>,
    tolerance: Option<f64>,
    t: f64,
}

impl FreeFlight {
    /// At `tolerance` (None: the plant's default).
    pub fn new(tolerance: Option<f64>) -> Self {
        let flight = FreeFlight {
            instance: Instance::<HeliPlant>::new("bench"),
            tolerance,
            t: 0.0,
        };
        flight.start();
        flight
    }

    fn start(&self) {
        let i = &self.instance;
        assert_eq!(i.reset(), 0);
        assert_eq!(i.set_real(&[40], &[0.17]), 0); // phistart_H = 10 deg
        assert_eq!(i.setup(self.tolerance, 0.0, None), 0);
        assert_eq!(i.enter_init(), 0);
        assert_eq!(i.exit_init(), 0);
    }

    /// One fmi2DoStep of 1 ms, after `before` (given the instance and the step's time).
    #[inline(always)]
    pub fn step_after(&mut self, before: impl FnOnce(&Instance<HeliPlant>, f64)) {
        if self.t >= 0.2 {
            self.start();
            self.t = 0.0;
        }
        before(&self.instance, self.t);
        assert_eq!(self.instance.do_step(black_box(self.t), 1e-3), 0);
        self.t += 1e-3;
    }

    /// One fmi2DoStep of 1 ms.
    #[inline(always)]
    pub fn step(&mut self) {
        self.step_after(|_, _| {});
    }
}

/// The peer of a step: `stages` evaluations of the bare right-hand side with libm's sin and
/// cos near the equilibrium, every component moving between them, as between stages (so that
/// no sin or cos can be hoisted).
pub struct Peer {
    p: Params,
    co: Coefficients,
    eq: Equilibrium,
    x: State,
}

impl Peer {
    pub fn new() -> Self {
        let p = Params::default();
        let eq = equilibrium(&p).unwrap();
        Peer {
            co: Coefficients::new(&p),
            x: [eq.omega_R, 0.17, 0.0, eq.omega_S, 0.0, 0.0],
            p,
            eq,
        }
    }

    #[inline(always)]
    pub fn run(&self, stages: usize) -> State {
        let mut y = black_box(self.x);
        for _ in 0..stages {
            let (u_r, u_s) = (black_box(self.eq.U_R), black_box(self.eq.U_S));
            let d = rhs(&self.p, &self.co, &y, u_r, u_s, SinCos::of(y[1]));
            y = std::array::from_fn(|i| y[i] + 1e-9 * d[i]);
        }
        y
    }
}
