//! sin and cos of angles close to one whose sin and cos are known.
//!
//! The stages of the integrator's steps evaluate the right-hand side at angles phi_H that
//! differ by omega_H*h, a few milliradians at the lab's steps. libm's sincos costs as much as
//! the rest of the right-hand side; the angle-addition theorem with short Taylor series for the
//! difference from an anchor angle gives the same values to rounding (the series' truncation
//! error is below 1e-18 for differences up to [`NEAR`]) at a fraction of the cost. The plant
//! keeps its anchor over many steps ([`Anchor::kept_near`]).

/// sin and cos of one angle (of f64, or of a [`crate::dual::Dual`] for derivatives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinCos<T = f64> {
    pub sin: T,
    pub cos: T,
}

impl<T: crate::dual::Number> SinCos<T> {
    /// By libm, with the derivatives for a dual number.
    pub fn of_number(phi: T) -> Self {
        let (sin, cos) = phi.sin_cos();
        SinCos { sin, cos }
    }
}

impl SinCos {
    /// By libm.
    pub fn of(phi: f64) -> Self {
        let (sin, cos) = phi.sin_cos();
        SinCos { sin, cos }
    }
}

/// sin and cos of an angle far from the anchor, by libm, in a function of its own: LLVM takes
/// libm's sin and cos for cheap and may otherwise compute them ahead of the branch.
#[cold]
#[inline(never)]
fn far(phi: f64) -> SinCos {
    SinCos::of(phi)
}

/// Differences up to this size use the series: the first omitted terms, d^11/11! and d^10/10!,
/// are below 2e-21 and 3e-19 there.
pub const NEAR: f64 = 1.0 / 16.0;

/// How far an anchor is kept from the angle: half of [`NEAR`], so that the stages of a step of
/// a few milliradians stay on the series.
pub const KEEP: f64 = 1.0 / 32.0;

/// An anchor angle with its sin and cos.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    phi: f64,
    at: SinCos,
}

impl Anchor {
    pub fn new(phi: f64) -> Self {
        Anchor {
            phi,
            at: SinCos::of(phi),
        }
    }

    /// The anchor's angle.
    pub fn phi(&self) -> f64 {
        self.phi
    }

    /// This anchor while `phi` is within [`KEEP`] of it, else a new one at `phi` (NaN: a new
    /// one).
    #[inline]
    pub fn kept_near(&self, phi: f64) -> Self {
        if (phi - self.phi).abs() <= KEEP {
            *self
        } else {
            Anchor::new(phi)
        }
    }

    /// sin and cos of `phi`: by angle addition from the anchor when it is near, else by libm.
    #[inline(always)]
    pub fn sin_cos(&self, phi: f64) -> SinCos {
        let d = phi - self.phi;
        // One comparison that NaN fails too (two where it is written as > NEAR || is_nan).
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(d.abs() <= NEAR) {
            return far(phi);
        }
        // d - d^3/3! + ... + d^9/9! and 1 - d^2/2! + ... + d^8/8!, grouped in powers of d^4
        // (Estrin's scheme) rather than nested (Horner's): the groups evaluate in parallel.
        let d2 = d * d;
        let d4 = d2 * d2;
        let sin_d = d
            + (d * d2)
                * ((-1.0 / 6.0 + d2 * (1.0 / 120.0))
                    + d4 * (-1.0 / 5040.0 + d2 * (1.0 / 362880.0)));
        let cos_d = 1.0
            + d2 * (-0.5 + d2 * (1.0 / 24.0))
            + (d4 * d2) * (-1.0 / 720.0 + d2 * (1.0 / 40320.0));
        SinCos {
            sin: self.at.sin * cos_d + self.at.cos * sin_d,
            cos: self.at.cos * cos_d - self.at.sin * sin_d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equals_libm_to_rounding_near_the_anchor_and_is_libm_beyond() {
        for anchor in [-1.2, -0.3, 0.0, 0.17, 1.0, 2.9] {
            let a = Anchor::new(anchor);
            for k in -400..=400 {
                let phi = anchor + k as f64 * (1.5 * NEAR / 400.0);
                let got = a.sin_cos(phi);
                let (s, c) = phi.sin_cos();
                assert!(
                    (got.sin - s).abs() <= 4e-16 && (got.cos - c).abs() <= 4e-16,
                    "anchor {anchor}, phi {phi}: {got:?} vs ({s}, {c})"
                );
            }
        }
        let a = Anchor::new(0.3);
        assert_eq!(a.sin_cos(0.3), SinCos::of(0.3));
        assert_eq!(a.sin_cos(2.0), SinCos::of(2.0));
        assert!(a.sin_cos(f64::NAN).sin.is_nan());
    }

    #[test]
    fn an_anchor_is_kept_within_keep_and_moved_beyond() {
        let a = Anchor::new(0.3);
        assert_eq!(a.kept_near(0.3), a);
        assert_eq!(a.kept_near(0.3 + KEEP), a);
        assert_eq!(a.kept_near(0.3 - KEEP), a);
        assert_eq!(
            a.kept_near(0.3 + 1.01 * KEEP),
            Anchor::new(0.3 + 1.01 * KEEP)
        );
        assert!(a.kept_near(f64::NAN).phi().is_nan());
    }
}
