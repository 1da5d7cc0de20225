//! Levenberg–Marquardt on problems with many residuals and few parameters, handed to the
//! solver compressed: the Cholesky factor R of J^T J gives a (P + 1)-vector with the same norm
//! as the residuals and a (P + 1) x P Jacobian with the same J^T J and J^T r, so every step is
//! the one the full problem would take, at the cost of one pass over the data per evaluation.

use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::storage::Owned;
use nalgebra::{Const, DVector, Dyn, OMatrix, SMatrix, SVector};

/// A least-squares problem given by its normal equations at the current parameters.
pub(crate) trait NormalEquations<const P: usize> {
    /// The current parameters.
    fn params(&self) -> SVector<f64, P>;
    /// Sets the parameters.
    fn set_params(&mut self, x: &SVector<f64, P>);
    /// J^T J, J^T r and the residual sum of squares r^T r.
    fn normal_equations(&self) -> (SMatrix<f64, P, P>, SVector<f64, P>, f64);
}

/// Accumulates the upper triangle of [J r]^T [J r] from one residual row `w` (gradient, then
/// the residual in the last slot) into `m` (length (P + 1)(P + 2) / 2).
#[inline]
pub(crate) fn accumulate(m: &mut [f64], w: &[f64]) {
    let mut k = 0;
    for a in 0..w.len() {
        for b in a..w.len() {
            m[k] += w[a] * w[b];
            k += 1;
        }
    }
}

/// Unpacks what [`accumulate`] summed into J^T J, J^T r and r^T r.
pub(crate) fn unpack<const P: usize>(m: &[f64]) -> (SMatrix<f64, P, P>, SVector<f64, P>, f64) {
    let (mut jtj, mut jtr, mut rss) = (SMatrix::zeros(), SVector::zeros(), 0.0);
    let mut k = 0;
    for a in 0..=P {
        for b in a..=P {
            match (a == P, b == P) {
                (true, _) => rss = m[k],
                (false, true) => jtr[a] = m[k],
                _ => {
                    jtj[(a, b)] = m[k];
                    jtj[(b, a)] = m[k];
                }
            }
            k += 1;
        }
    }
    (jtj, jtr, rss)
}

/// The compressed form of a [`NormalEquations`] problem.
pub(crate) struct Compressed<T, const P: usize> {
    pub problem: T,
    r: SMatrix<f64, P, P>,
    c: SVector<f64, P>,
    rho: f64,
}

impl<T: NormalEquations<P>, const P: usize> Compressed<T, P> {
    pub fn new(problem: T) -> Self {
        let mut s = Compressed {
            problem,
            r: SMatrix::zeros(),
            c: SVector::zeros(),
            rho: 0.0,
        };
        s.update();
        s
    }

    fn update(&mut self) {
        let (jtj, jtr, rss) = self.problem.normal_equations();
        // Upper-triangular R with R^T R = J^T J; c = R^-T J^T r; rho^2 = rss - |c|^2.
        match jtj.cholesky() {
            Some(ch) => {
                let r = ch.l().transpose();
                let c = r
                    .transpose()
                    .solve_lower_triangular(&jtr)
                    .unwrap_or_else(SVector::zeros);
                self.rho = (rss - c.norm_squared()).max(0.0).sqrt();
                self.r = r;
                self.c = c;
            }
            None => {
                self.r = SMatrix::from_element(f64::NAN);
                self.c = SVector::from_element(f64::NAN);
                self.rho = f64::NAN;
            }
        }
    }
}

impl<T: NormalEquations<P>, const P: usize> LeastSquaresProblem<f64, Dyn, Const<P>>
    for Compressed<T, P>
{
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Const<P>>;
    type ParameterStorage = Owned<f64, Const<P>>;

    fn set_params(&mut self, x: &SVector<f64, P>) {
        self.problem.set_params(x);
        self.update();
    }

    fn params(&self) -> SVector<f64, P> {
        self.problem.params()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let v = DVector::from_fn(P + 1, |i, _| if i < P { self.c[i] } else { self.rho });
        v.iter().all(|x| x.is_finite()).then_some(v)
    }

    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, Const<P>>> {
        let j =
            OMatrix::<f64, Dyn, Const<P>>::from_fn(
                P + 1,
                |i, k| {
                    if i < P { self.r[(i, k)] } else { 0.0 }
                },
            );
        j.iter().all(|x| x.is_finite()).then_some(j)
    }
}
