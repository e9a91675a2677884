//! Tasks 4 and 5: the linear model from the plant's own parameter table, checked against a
//! finite-difference Jacobian, its eigenvalues, controllability, observability, G(s) and its
//! reduction to third order.
#![allow(non_snake_case)]

use crate::tf::{Poly, Reduction, Zpk};
use heli_plant::physics::{self, ix, Coefficients, Params, SinCos};
use nalgebra::{Complex, DMatrix};

/// The linear model and what Tasks 4.1, 4.2 and 5 ask of it.
#[derive(Debug, Clone)]
pub struct LinearAnalysis {
    pub A: DMatrix<f64>,
    pub B: DMatrix<f64>,
    pub C: DMatrix<f64>,
    /// max |A - J| / max(|A|, 1e-3) over the entries, J the finite-difference Jacobian of (1.1)-(1.7).
    pub jacobian_deviation: f64,
    /// The same against HeliPlant.fmu's directional derivatives (fmi2GetDirectionalDerivative
    /// of its model, exact) of the derivatives and of y_H, y_V at the equilibrium: A, B, C.
    pub directional_derivative_deviation: f64,
    pub eigenvalues: Vec<Complex<f64>>,
    pub controllability_rank: usize,
    pub observability_rank: usize,
    /// G_ij as ss2tf + reduce.m gives it, i, j in 0..2.
    pub g: [[(Poly, Poly); 2]; 2],
    /// G_ij reduced to third order: the tolerance, the result and the cancelled pairs.
    pub reduced: [[Option<Reduction>; 2]; 2],
}

fn rank(m: &DMatrix<f64>) -> usize {
    let sv = m.clone().svd(false, false).singular_values;
    let max = sv.iter().fold(0.0f64, |a, &b| a.max(b));
    sv.iter().filter(|&&s| s > max * 1e-10).count()
}

/// max |M - J| / max(|M|, 1e-3) over A, B and C, J from HeliPlant's directional derivatives at
/// the equilibrium (the code behind fmi2GetDirectionalDerivative).
fn directional_derivative_deviation(
    p: &Params,
    A: &DMatrix<f64>,
    B: &DMatrix<f64>,
    C: &DMatrix<f64>,
) -> anyhow::Result<f64> {
    use fmi_model::Model;
    use heli_plant::HeliPlant;
    let mut plant = HeliPlant::default();
    plant.p = *p;
    plant.update().map_err(|e| anyhow::anyhow!("{e}"))?;
    plant.start(0.0);
    let vars = HeliPlant::variables();
    let index = |name: &str| {
        vars.iter()
            .position(|v| v.name == name)
            .ok_or_else(|| anyhow::anyhow!("HeliPlant has no variable {name}"))
    };
    let states = ["omega_R", "phi_H", "omega_H", "omega_S", "phi_V", "omega_V"];
    let mut unknowns = states
        .iter()
        .map(|s| index(&format!("der({s})")))
        .collect::<anyhow::Result<Vec<_>>>()?;
    unknowns.extend([index("y_H")?, index("y_V")?]);
    let mut deviation = 0.0f64;
    for (j, known) in states.iter().chain(&["U_R", "U_S"]).enumerate() {
        let mut column = vec![0.0; unknowns.len()];
        plant
            .directional_derivative(&unknowns, &[index(known)?], &[1.0], &mut column)
            .map_err(|e| anyhow::anyhow!("{e}"))?;
        for (i, d) in column.iter().enumerate() {
            let expected = match (i < 6, j < 6) {
                (true, true) => A[(i, j)],
                (true, false) => B[(i, j - 6)],
                (false, true) => C[(i - 6, j)],
                (false, false) => 0.0, // D = 0
            };
            deviation = deviation.max((d - expected).abs() / expected.abs().max(1e-3));
        }
    }
    Ok(deviation)
}

/// The analysis for parameters `p`.
pub fn analyse(p: &Params) -> anyhow::Result<LinearAnalysis> {
    let eq = physics::equilibrium(p).map_err(anyhow::Error::msg)?;
    let lin = physics::linear_model(p, &eq);
    let A = DMatrix::from_fn(6, 6, |i, j| lin.A[i][j]);
    let B = DMatrix::from_fn(6, 2, |i, j| lin.B[i][j]);
    let C = DMatrix::from_fn(2, 6, |i, j| lin.C[i][j]);
    // Central differences of the nonlinear right-hand side at the equilibrium.
    let c = Coefficients::new(p);
    let x0 = [eq.omega_R, 0.0, 0.0, eq.omega_S, 0.0, 0.0];
    let u0 = [eq.U_R, eq.U_S];
    let scale = [eq.omega_R, 1.0, 1.0, eq.omega_S, 1.0, 1.0];
    let mut deviation = 0.0f64;
    for j in 0..8 {
        let d = 1e-6 * if j < 6 { scale[j] } else { 1.0 };
        let (mut xp, mut xm, mut up, mut um) = (x0, x0, u0, u0);
        if j < 6 {
            xp[j] += d;
            xm[j] -= d;
        } else {
            up[j - 6] += d;
            um[j - 6] -= d;
        }
        let fp = physics::rhs(p, &c, &xp, up[0], up[1], SinCos::of(xp[ix::PHI_H]));
        let fm = physics::rhs(p, &c, &xm, um[0], um[1], SinCos::of(xm[ix::PHI_H]));
        for i in 0..6 {
            let fd = (fp[i] - fm[i]) / (2.0 * d);
            let analytic = if j < 6 { A[(i, j)] } else { B[(i, j - 6)] };
            deviation = deviation.max((fd - analytic).abs() / analytic.abs().max(1e-3));
        }
    }
    let directional = directional_derivative_deviation(p, &A, &B, &C)?;
    let mut ctrb = DMatrix::<f64>::zeros(6, 12);
    let mut obsv = DMatrix::<f64>::zeros(12, 6);
    let mut ak = DMatrix::<f64>::identity(6, 6);
    for k in 0..6 {
        ctrb.view_mut((0, 2 * k), (6, 2)).copy_from(&(&ak * &B));
        obsv.view_mut((2 * k, 0), (2, 6)).copy_from(&(&C * &ak));
        ak = &A * &ak;
    }
    let g = [0, 1].map(|i| [0, 1].map(|j| Zpk::ss2tf(&A, &B, &C, i, j)));
    let reduced =
        [0, 1].map(|i| [0, 1].map(|j| Zpk::from_tf(&g[i][j].0, &g[i][j].1).reduce_to_order(3)));
    Ok(LinearAnalysis {
        eigenvalues: crate::freq::eigenvalues(&A),
        controllability_rank: rank(&ctrb),
        observability_rank: rank(&obsv),
        jacobian_deviation: deviation,
        directional_derivative_deviation: directional,
        A,
        B,
        C,
        g,
        reduced,
    })
}
