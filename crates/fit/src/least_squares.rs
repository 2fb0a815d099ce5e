//! Bounded least squares by Levenberg-Marquardt (the `levenberg-marquardt` crate), with standard
//! errors.
//!
//! The crate has no bounds, so each physical parameter theta is written theta = g(u) with u free:
//! g = exp for a positive parameter, the identity for a free one. At the optimum,
//! Cov(u) = s^2 (J_u^T J_u)^-1 with s^2 = SSR/(m - n), and by the delta method
//! stderr(theta) = |g'(u)| sqrt(Cov(u)_ii).

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use serde::Serialize;

/// A fit that cannot be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The data are unusable: the message names the file, row and column.
    #[error("{0}")]
    BadData(String),
    /// The model cannot be evaluated at the starting parameters or during the fit.
    #[error("the model cannot be evaluated: {0}")]
    Model(String),
    /// The fit did not converge.
    #[error("the fit did not converge ({0})")]
    NotConverged(String),
    /// The data do not determine these parameters (or a combination of them).
    #[error(
        "the data cannot identify {}: the residuals barely change along a combination of them \
         (more distinct data points, or fewer free parameters, are needed)",
        parameters.join(" and ")
    )]
    NotIdentifiable {
        /// The parameters involved.
        parameters: Vec<String>,
    },
}

/// The smallest ratio of singular values of the column-scaled Jacobian for which the parameters
/// count as identified: below it, standard errors would be 1/ratio times the noise at least.
const IDENTIFIABLE_CONDITION: f64 = 1e-7;

/// The parameters the column-scaled Jacobian `jacobian` does not identify: those with a weight
/// above 0.1 in its weakest right singular vector, if its singular values' ratio falls below
/// [`IDENTIFIABLE_CONDITION`] (or a column vanishes).
fn unidentified(jacobian: &DMatrix<f64>, names: &[String]) -> Vec<String> {
    let mut scaled = jacobian.clone();
    for (j, name) in names.iter().enumerate() {
        let norm = scaled.column(j).norm();
        if !(norm > 0.0) {
            return vec![name.clone()];
        }
        scaled.column_mut(j).unscale_mut(norm);
    }
    let svd = scaled.svd(false, true);
    let (Some(v_t), values) = (svd.v_t, svd.singular_values) else {
        return names.to_vec();
    };
    let (weakest, smallest) = values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or((0, 0.0), |(i, v)| (i, *v));
    let largest = values.max();
    if smallest >= IDENTIFIABLE_CONDITION * largest {
        return Vec::new();
    }
    names
        .iter()
        .enumerate()
        .filter(|(j, _)| v_t[(weakest, *j)].abs() > 0.1)
        .map(|(_, name)| name.clone())
        .collect()
}

/// How a parameter is kept in its physical range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transform {
    /// theta = exp(u) > 0.
    Positive,
    /// theta = u.
    Free,
}

impl Transform {
    fn to_physical(self, u: f64) -> f64 {
        match self {
            Self::Positive => u.exp(),
            Self::Free => u,
        }
    }

    fn to_free(self, theta: f64) -> f64 {
        match self {
            Self::Positive => theta.ln(),
            Self::Free => theta,
        }
    }

    /// d theta/du.
    fn slope(self, u: f64) -> f64 {
        match self {
            Self::Positive => u.exp(),
            Self::Free => 1.0,
        }
    }
}

/// A parameter to fit: its name, starting value and range.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name, as reported.
    pub name: String,
    /// Starting value (physical).
    pub start: f64,
    /// Its range.
    pub transform: Transform,
}

/// A fitted parameter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FittedParameter {
    /// The value.
    pub value: f64,
    /// Its standard error.
    pub stderr: f64,
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    /// Each parameter by name, in the order given.
    pub parameters: Vec<(String, FittedParameter)>,
    /// sqrt(SSR/m), in the units of the residuals.
    pub rms_residual: f64,
    /// m, the number of residuals.
    pub n_points: usize,
}

impl Fit {
    /// The fitted value and standard error of `name`.
    pub fn parameter(&self, name: &str) -> Option<FittedParameter> {
        self.parameters
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, p)| *p)
    }
}

/// Residuals r(theta) of a model against data.
pub type Residuals<'a> = dyn Fn(&[f64]) -> Result<Vec<f64>, String> + 'a;

struct Problem<'a> {
    residuals: &'a Residuals<'a>,
    transforms: Vec<Transform>,
    free: DVector<f64>,
    current: Option<DVector<f64>>,
    error: Option<String>,
}

impl Problem<'_> {
    fn physical(&self, free: &DVector<f64>) -> Vec<f64> {
        free.iter()
            .zip(&self.transforms)
            .map(|(u, t)| t.to_physical(*u))
            .collect()
    }

    fn evaluate(&self, free: &DVector<f64>) -> Result<DVector<f64>, String> {
        let r = (self.residuals)(&self.physical(free))?;
        if r.iter().all(|v| v.is_finite()) {
            Ok(DVector::from_vec(r))
        } else {
            Err("a residual is not finite".into())
        }
    }

    /// The Jacobian in the free parameters, by central differences.
    fn jacobian_at(&self, free: &DVector<f64>) -> Option<DMatrix<f64>> {
        let m = self.current.as_ref()?.len();
        let mut jacobian = DMatrix::zeros(m, free.len());
        for j in 0..free.len() {
            let step = 1e-6 * free[j].abs().max(1.0);
            let (mut up, mut down) = (free.clone(), free.clone());
            up[j] += step;
            down[j] -= step;
            let column = (self.evaluate(&up).ok()? - self.evaluate(&down).ok()?) / (2.0 * step);
            jacobian.set_column(j, &column);
        }
        Some(jacobian)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, free: &DVector<f64>) {
        self.free = free.clone();
        match self.evaluate(free) {
            Ok(r) => self.current = Some(r),
            Err(e) => {
                self.current = None;
                self.error = Some(e);
            }
        }
    }

    fn params(&self) -> DVector<f64> {
        self.free.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.current.clone()
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobian_at(&self.free)
    }
}

/// Minimise the sum of squares of `residuals` over `parameters`.
pub fn fit(parameters: &[Parameter], residuals: &Residuals) -> Result<Fit, FitError> {
    let transforms: Vec<Transform> = parameters.iter().map(|p| p.transform).collect();
    let start = DVector::from_iterator(
        parameters.len(),
        parameters.iter().map(|p| p.transform.to_free(p.start)),
    );
    let mut problem = Problem {
        residuals,
        transforms,
        free: start.clone(),
        current: None,
        error: None,
    };
    problem.set_params(&start);
    let first = problem
        .current
        .clone()
        .ok_or_else(|| FitError::Model(problem.error.clone().unwrap_or_default()))?;
    let (m, n) = (first.len(), parameters.len());
    if m <= n {
        return Err(FitError::BadData(format!(
            "{m} residuals for {n} parameters: need more points than parameters"
        )));
    }
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(400)
        .minimize(problem);
    if !report.termination.was_successful() {
        return Err(FitError::NotConverged(format!("{:?}", report.termination)));
    }
    let free = problem.free.clone();
    let r = problem
        .current
        .clone()
        .ok_or_else(|| FitError::Model(problem.error.clone().unwrap_or_default()))?;
    let jacobian = problem
        .jacobian_at(&free)
        .ok_or_else(|| FitError::Model("the Jacobian at the optimum".into()))?;
    let names: Vec<String> = parameters.iter().map(|p| p.name.clone()).collect();
    let unidentified = unidentified(&jacobian, &names);
    if !unidentified.is_empty() {
        return Err(FitError::NotIdentifiable {
            parameters: unidentified,
        });
    }
    let ssr = r.norm_squared();
    let s2 = ssr / (m - n) as f64;
    let normal = jacobian.transpose() * &jacobian;
    let covariance = normal.try_inverse().ok_or_else(|| {
        FitError::NotConverged(
            "the data do not determine every parameter (J^T J is singular)".into(),
        )
    })?;
    let parameters = parameters
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let u = free[i];
            let stderr = p.transform.slope(u).abs() * (s2 * covariance[(i, i)]).max(0.0).sqrt();
            (
                p.name.clone(),
                FittedParameter {
                    value: p.transform.to_physical(u),
                    stderr,
                },
            )
        })
        .collect();
    Ok(Fit {
        parameters,
        rms_residual: (ssr / m as f64).sqrt(),
        n_points: m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_with_textbook_standard_errors() {
        // y = a + b x at x = 0..4 with residuals +-0.1: the textbook errors of ordinary least
        // squares, s sqrt(1/n + xbar^2/Sxx) and s/sqrt(Sxx), with s^2 = SSR/(n - 2).
        let x = [0.0, 1.0, 2.0, 3.0, 4.0];
        let noise = [0.1, -0.1, 0.1, -0.1, 0.1];
        let y: Vec<f64> = x
            .iter()
            .zip(noise)
            .map(|(x, e)| 1.0 + 2.0 * x + e)
            .collect();
        let residuals = |p: &[f64]| -> Result<Vec<f64>, String> {
            Ok(x.iter().zip(&y).map(|(x, y)| p[0] + p[1] * x - y).collect())
        };
        let params = [
            Parameter {
                name: "a".into(),
                start: 0.0,
                transform: Transform::Free,
            },
            Parameter {
                name: "b".into(),
                start: 1.0,
                transform: Transform::Positive,
            },
        ];
        let fit = fit(&params, &residuals).unwrap();
        let (n, xbar, sxx) = (5.0, 2.0, 10.0);
        let b = (x.iter().zip(&y).map(|(x, y)| (x - xbar) * y).sum::<f64>()) / sxx;
        let a = y.iter().sum::<f64>() / n - b * xbar;
        let ssr: f64 = x.iter().zip(&y).map(|(x, y)| (a + b * x - y).powi(2)).sum();
        let s = (ssr / (n - 2.0)).sqrt();
        let fa = fit.parameter("a").unwrap();
        let fb = fit.parameter("b").unwrap();
        assert!((fa.value - a).abs() < 1e-9 && (fb.value - b).abs() < 1e-9);
        assert!((fa.stderr / (s * (1.0 / n + xbar * xbar / sxx).sqrt()) - 1.0).abs() < 1e-5);
        assert!((fb.stderr / (s / sxx.sqrt()) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn parameters_the_data_cannot_separate_are_named() {
        // y = (a + b) x: only the sum is determined.
        let x = [1.0, 2.0, 3.0, 4.0];
        let residuals = |p: &[f64]| -> Result<Vec<f64>, String> {
            Ok(x.iter()
                .map(|x| (p[0] + p[1]) * x - 3.0 * x - 0.01 * x * x)
                .collect())
        };
        let parameter = |name: &str| Parameter {
            name: name.into(),
            start: 1.0,
            transform: Transform::Free,
        };
        let error = fit(&[parameter("a"), parameter("b")], &residuals).unwrap_err();
        assert_eq!(
            error,
            FitError::NotIdentifiable {
                parameters: vec!["a".into(), "b".into()]
            }
        );
        // A parameter the residuals ignore.
        let residuals = |p: &[f64]| -> Result<Vec<f64>, String> {
            Ok(x.iter()
                .map(|x| p[0] * x - 2.0 * x - 0.01 * x * x)
                .collect())
        };
        let error = fit(&[parameter("a"), parameter("c")], &residuals).unwrap_err();
        assert_eq!(
            error,
            FitError::NotIdentifiable {
                parameters: vec!["c".into()]
            }
        );
    }

    #[test]
    fn too_few_points() {
        let residuals = |p: &[f64]| -> Result<Vec<f64>, String> { Ok(vec![p[0] - 1.0]) };
        let params = [Parameter {
            name: "a".into(),
            start: 0.0,
            transform: Transform::Free,
        }];
        assert!(matches!(
            fit(&params, &residuals),
            Err(FitError::BadData(_))
        ));
    }
}
