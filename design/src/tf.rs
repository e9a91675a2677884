//! Polynomials and SISO transfer functions, as the lab uses them in Matlab: `ss2tf`, `reduce`
//! (reduce.m), `minreal` with a tolerance, poles, zeros and gains.

use nalgebra::{Complex, DMatrix};
use serde::Serialize;

/// A polynomial by its coefficients, highest power first (Matlab's convention).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    /// The monic polynomial with these roots (complex roots in conjugate pairs).
    pub fn from_roots(roots: &[Complex<f64>]) -> Poly {
        let mut c = vec![Complex::new(1.0, 0.0)];
        for r in roots {
            let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
            for (i, ci) in c.iter().enumerate() {
                next[i] += ci;
                next[i + 1] -= ci * r;
            }
            c = next;
        }
        Poly(c.into_iter().map(|z| z.re).collect())
    }

    /// Degree, after leading zeros.
    pub fn degree(&self) -> usize {
        self.trimmed().0.len().saturating_sub(1)
    }

    /// Without leading zero coefficients.
    pub fn trimmed(&self) -> Poly {
        let first = self
            .0
            .iter()
            .position(|&c| c != 0.0)
            .unwrap_or(self.0.len());
        Poly(self.0[first..].to_vec())
    }

    /// reduce.m: coefficients smaller than `1e-8` times the largest are set to zero (they are
    /// rounding noise of ss2tf), then leading zeros dropped.
    pub fn reduce(&self) -> Poly {
        let max = self.0.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        Poly(
            self.0
                .iter()
                .map(|&c| if c.abs() < 1e-8 * max { 0.0 } else { c })
                .collect(),
        )
        .trimmed()
    }

    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        self.0
            .iter()
            .fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c)
    }

    pub fn add(&self, other: &Poly) -> Poly {
        let n = self.0.len().max(other.0.len());
        let get = |p: &Poly, i: usize| {
            if i + p.0.len() >= n {
                p.0[i + p.0.len() - n]
            } else {
                0.0
            }
        };
        Poly((0..n).map(|i| get(self, i) + get(other, i)).collect())
    }

    pub fn scale(&self, k: f64) -> Poly {
        Poly(self.0.iter().map(|c| c * k).collect())
    }

    /// The roots, as the eigenvalues of the companion matrix (as Matlab's `roots`).
    pub fn roots(&self) -> Vec<Complex<f64>> {
        let p = self.trimmed();
        let n = p.0.len().saturating_sub(1);
        if n == 0 {
            return vec![];
        }
        let mut m = DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            m[(0, j)] = -p.0[j + 1] / p.0[0];
        }
        for i in 1..n {
            m[(i, i - 1)] = 1.0;
        }
        m.complex_eigenvalues().iter().copied().collect()
    }
}

/// det(sI - A) by the Faddeev-LeVerrier recursion.
pub fn char_poly(a: &DMatrix<f64>) -> Poly {
    let n = a.nrows();
    let mut c = vec![0.0; n + 1];
    c[0] = 1.0;
    let mut m = DMatrix::<f64>::zeros(n, n);
    let id = DMatrix::<f64>::identity(n, n);
    for k in 1..=n {
        m = a * &m + &id * c[k - 1];
        c[k] = -(a * &m).trace() / k as f64;
    }
    Poly(c)
}

/// A SISO transfer function k * prod(s - z) / prod(s - p).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Zpk {
    pub k: f64,
    #[serde(serialize_with = "complex_list")]
    pub zeros: Vec<Complex<f64>>,
    #[serde(serialize_with = "complex_list")]
    pub poles: Vec<Complex<f64>>,
}

fn complex_list<S: serde::Serializer>(v: &[Complex<f64>], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for z in v {
        seq.serialize_element(&[z.re, z.im])?;
    }
    seq.end()
}

/// What `reduce_to_order` found: the tolerance, the reduced system, the cancelled pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct Reduction {
    pub tolerance: f64,
    pub reduced: Zpk,
    pub cancelled: Vec<Cancelled>,
}

/// A pole and a zero that `minreal` cancelled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cancelled {
    pub pole: Complex<f64>,
    pub zero: Complex<f64>,
}

impl Zpk {
    /// num/den as polynomials.
    pub fn from_tf(num: &Poly, den: &Poly) -> Zpk {
        let (n, d) = (num.trimmed(), den.trimmed());
        Zpk {
            k: n.0[0] / d.0[0],
            zeros: n.roots(),
            poles: d.roots(),
        }
    }

    /// The transfer function from input `j` to output `i` of (A, B, C), D = 0, as Matlab's
    /// `ss2tf` followed by reduce.m: num(s) = det(sI - A + B_j C_i) - det(sI - A).
    pub fn ss2tf(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &DMatrix<f64>,
        i: usize,
        j: usize,
    ) -> (Poly, Poly) {
        let den = char_poly(a);
        let bc = b.column(j) * c.row(i);
        let num = char_poly(&(a - bc)).add(&den.scale(-1.0));
        (num.reduce(), den)
    }

    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let n: Complex<f64> = self.zeros.iter().map(|z| s - z).product();
        let d: Complex<f64> = self.poles.iter().map(|p| s - p).product();
        n * self.k / d
    }

    /// The phase of G(j w) in radians, continuous in w: the sum of the factors' angles (each
    /// continuous for w > 0), so no unwrapping is needed.
    pub fn phase(&self, w: f64) -> f64 {
        let s = Complex::new(0.0, w);
        let k = if self.k < 0.0 {
            -std::f64::consts::PI
        } else {
            0.0
        };
        k + self.zeros.iter().map(|z| (s - z).arg()).sum::<f64>()
            - self.poles.iter().map(|p| (s - p).arg()).sum::<f64>()
    }

    pub fn magnitude(&self, w: f64) -> f64 {
        self.eval(Complex::new(0.0, w)).norm()
    }

    /// The series connection self * other.
    pub fn series(&self, other: &Zpk) -> Zpk {
        Zpk {
            k: self.k * other.k,
            zeros: self.zeros.iter().chain(&other.zeros).copied().collect(),
            poles: self.poles.iter().chain(&other.poles).copied().collect(),
        }
    }

    pub fn scaled(&self, g: f64) -> Zpk {
        Zpk {
            k: self.k * g,
            ..self.clone()
        }
    }

    pub fn order(&self) -> usize {
        self.poles.len()
    }

    /// The static gain G(0), infinite with a pole at 0 (after cancellation).
    pub fn dc_gain(&self) -> f64 {
        self.eval(Complex::new(0.0, 0.0)).re
    }

    /// Numerator and denominator polynomials.
    pub fn to_tf(&self) -> (Poly, Poly) {
        (
            Poly::from_roots(&self.zeros).scale(self.k),
            Poly::from_roots(&self.poles),
        )
    }

    /// Matlab's `minreal(G, tol)`: cancels each zero with the nearest pole closer than `tol`
    /// (closest pairs first). Returns the reduced system and what was cancelled.
    pub fn minreal(&self, tol: f64) -> (Zpk, Vec<Cancelled>) {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (i, z) in self.zeros.iter().enumerate() {
            for (j, p) in self.poles.iter().enumerate() {
                pairs.push(((z - p).norm(), i, j));
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut zi, mut pj) = (vec![false; self.zeros.len()], vec![false; self.poles.len()]);
        let mut cancelled = Vec::new();
        for (d, i, j) in pairs {
            if d < tol && !zi[i] && !pj[j] {
                zi[i] = true;
                pj[j] = true;
                cancelled.push(Cancelled {
                    pole: self.poles[j],
                    zero: self.zeros[i],
                });
            }
        }
        let keep = |v: &[Complex<f64>], gone: &[bool]| {
            v.iter()
                .zip(gone)
                .filter(|(_, g)| !**g)
                .map(|(x, _)| *x)
                .collect()
        };
        (
            Zpk {
                k: self.k,
                zeros: keep(&self.zeros, &zi),
                poles: keep(&self.poles, &pj),
            },
            cancelled,
        )
    }

    /// The smallest tolerance (with 1 % to spare) at which `minreal` leaves `order` poles, and
    /// the result; `None` if no tolerance does.
    pub fn reduce_to_order(&self, order: usize) -> Option<Reduction> {
        let mut distances: Vec<f64> = Vec::new();
        for z in &self.zeros {
            for p in &self.poles {
                distances.push((z - p).norm());
            }
        }
        distances.sort_by(f64::total_cmp);
        for d in distances {
            let tol = (d * 1.01).max(1e-12);
            let (r, c) = self.minreal(tol);
            if r.order() == order {
                return Some(Reduction {
                    tolerance: tol,
                    reduced: r,
                    cancelled: c,
                });
            }
            if r.order() < order {
                return None;
            }
        }
        None
    }
}

/// Roots as text, e.g. "-2.6774, 3.4981, -1 ± 2i".
pub fn roots_text(roots: &[Complex<f64>]) -> String {
    let mut out: Vec<String> = Vec::new();
    for r in roots {
        if r.im.abs() < 1e-9 {
            out.push(format!("{:.4}", r.re));
        } else if r.im > 0.0 {
            out.push(format!("{:.4} ± {:.4}i", r.re, r.im));
        }
    }
    out.join(", ")
}
