//! Bounded least squares by Levenberg-Marquardt (the `levenberg-marquardt` crate), with standard
//! errors that survive correlated residuals (docs/model.md §12).
//!
//! The crate has no bounds, so each physical parameter theta is written theta = g(u) with u free:
//! g = exp for a positive parameter, the identity for a free one. At the optimum,
//! Cov(u) = s^2 (J_u^T J_u)^-1 with s^2 = SSR/(m - n), and by the delta method
//! stderr(theta) = |g'(u)| sqrt(Cov(u)_ii). That covariance assumes independent residuals; the
//! residuals of a fitted curve are a series with a lag-1 autocorrelation rho near 1 (a smooth
//! misfit and correlated noise), worth only m (1 - rho)/(1 + rho) independent points: Cov(u) is
//! scaled by (1 + rho)/(1 - rho) (the long-run variance of an AR(1) series) and the 95 %
//! intervals use Student's t with n_eff - n degrees of freedom. Several runs are resampled
//! whole by [`jackknife`].

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A fit that cannot be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// The data are unusable: the message names the file, row and column.
    #[error("{0}")]
    BadData(String),
    /// A parameter asked to be free is not one this fit can vary.
    #[error("free parameter `{name}`: expected {allowed}")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The parameters this fit can vary.
        allowed: &'static str,
    },
    /// A free parameter has no starting value in the scene (an optional field it does not give).
    #[error(
        "`{field}` is not in the scene: the fit starts from the scene's value, so give one there \
         ({example})"
    )]
    MissingStart {
        /// The dotted field.
        field: String,
        /// A line that gives it, for the message.
        example: &'static str,
    },
    /// A free parameter names a field that the scene's laws do not have.
    #[error(
        "free parameter `{name}`: the scene has no `{field}` (its laws do not take it); {available}"
    )]
    NotInScene {
        /// The parameter given.
        name: String,
        /// Its dotted field.
        field: String,
        /// What the scene can free instead, as a clause.
        available: String,
    },
    /// The model cannot be evaluated at the starting parameters or during the fit.
    #[error("the model cannot be evaluated: {0}")]
    Model(String),
    /// The fit did not converge.
    #[error("the fit did not converge ({0})")]
    NotConverged(String),
    /// The best fit drives a parameter out of its physical range: the scene's model cannot
    /// describe the data with these parameters free.
    #[error(
        "the data drive {parameter} out of its range ({reason}): this scene's model does not \
         describe these data with {free} free; free fewer parameters, or start from a scene \
         whose laws match the experiment"
    )]
    RunAway {
        /// The parameter (or field) that ran away.
        parameter: String,
        /// The range error at the step.
        reason: String,
        /// The free parameters, for the message.
        free: String,
    },
    /// The fit converged but the data bound a parameter's 95 % interval too weakly to report.
    #[error(
        "the data cannot identify {}: {reason} (more distinct data points, or fewer free \
         parameters, are needed)",
        parameters.join(" and ")
    )]
    Unbounded {
        /// The parameters involved.
        parameters: Vec<String>,
        /// Why, with the numbers.
        reason: String,
    },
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

/// Why the model could not be evaluated at a trial set of parameters.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A fitted field is not a numeric field of the scene.
    #[error(transparent)]
    UnknownField(#[from] siloflow_core::fields::UnknownField),
    /// The trial values make the scene invalid (a field out of its range).
    #[error(transparent)]
    Scene(#[from] siloflow_check::FieldError),
    /// Its discharge could not be solved.
    #[error(transparent)]
    Solve(#[from] siloflow_core::SolveError),
    /// A residual came out NaN or infinite.
    #[error("a residual is not finite")]
    NotFinite,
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
    /// Its standard error, by the fit's [`Uncertainty`] method.
    pub stderr: f64,
    /// The 95 % interval (Student's t with the fit's degrees of freedom, in the free variable u,
    /// so that a positive parameter's interval stays positive).
    pub interval95: [f64; 2],
}

/// How the standard errors were estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum Uncertainty {
    /// s^2 (J^T J)^-1: the residuals' lag-1 autocorrelation is at most [`INDEPENDENT_LAG1`].
    Independent,
    /// s^2 (J^T J)^-1 times (1 + rho)/(1 - rho): the residuals as an AR(1) series.
    Autocorrelated {
        /// rho, pooled over the residual series.
        lag1_autocorrelation: f64,
        /// m (1 - rho)/(1 + rho).
        effective_points: f64,
    },
    /// The jackknife over whole runs, (g - 1)/g sum_i (u_(i) - u_bar)^2 with u_(i) fitted
    /// without run i, for the shared parameters; each run's own parameters (time offsets)
    /// keep their within-run errors.
    Jackknife {
        /// g, the number of runs.
        runs: usize,
    },
}

impl Uncertainty {
    /// A short description for reports.
    pub fn describe(&self) -> String {
        match self {
            Self::Independent => "s^2 (J^T J)^-1, residuals uncorrelated".to_owned(),
            Self::Autocorrelated {
                lag1_autocorrelation,
                effective_points,
            } => format!(
                "s^2 (J^T J)^-1 corrected for autocorrelated residuals (lag-1 autocorrelation \
                 {lag1_autocorrelation:.4}, worth {effective_points:.1} independent points)"
            ),
            Self::Jackknife { runs } => format!("jackknife over the {runs} runs (leave one out)"),
        }
    }
}

/// The largest lag-1 autocorrelation of the residuals for which they count as independent.
pub const INDEPENDENT_LAG1: f64 = 0.05;

/// The fewest consecutive pairs of residuals a lag-1 autocorrelation is estimated from: with
/// fewer, its standard error (about 1/sqrt(pairs)) exceeds 0.3 and the residuals (a handful of
/// separate experiments, as in `fit orifice`) count as independent.
pub const MIN_LAG1_PAIRS: usize = 9;

/// The result of a fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    /// Each parameter by name, in the order given.
    pub parameters: Vec<(String, FittedParameter)>,
    /// How the standard errors and intervals were estimated.
    pub uncertainty: Uncertainty,
    /// The degrees of freedom of the intervals' t quantile.
    pub degrees_of_freedom: f64,
    /// The parameters' correlation matrix, from the within-fit covariance (order of
    /// `parameters`).
    pub correlation: Vec<Vec<f64>>,
    /// sqrt(SSR/m), in the units of the residuals.
    pub rms_residual: f64,
    /// m, the number of residuals.
    pub n_points: usize,
    /// The free variables u at the optimum, and the transforms back to the parameters.
    #[serde(skip)]
    free: Vec<(f64, Transform)>,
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
pub type Residuals<'a> = dyn Fn(&[f64]) -> Result<Vec<f64>, ModelError> + 'a;

struct Problem<'a> {
    residuals: &'a Residuals<'a>,
    transforms: Vec<Transform>,
    free: DVector<f64>,
    current: Option<DVector<f64>>,
    error: Option<ModelError>,
}

impl Problem<'_> {
    fn physical(&self, free: &DVector<f64>) -> Vec<f64> {
        free.iter()
            .zip(&self.transforms)
            .map(|(u, t)| t.to_physical(*u))
            .collect()
    }

    fn evaluate(&self, free: &DVector<f64>) -> Result<DVector<f64>, ModelError> {
        let r = (self.residuals)(&self.physical(free))?;
        if r.iter().all(|v| v.is_finite()) {
            Ok(DVector::from_vec(r))
        } else {
            Err(ModelError::NotFinite)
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

impl Problem<'_> {
    /// Why the residuals are missing: the model's error at the last parameters.
    fn failure(&self) -> FitError {
        FitError::Model(
            self.error
                .as_ref()
                .map(ToString::to_string)
                .unwrap_or_default(),
        )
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

/// The pooled lag-1 autocorrelation of `r`, made of consecutive series of the lengths `series`
/// (each in its natural order: time, mass): sum r_t r_(t+1) / sum r_t^2, pairs within a series.
fn lag1_autocorrelation(r: &DVector<f64>, series: &[usize]) -> f64 {
    let (mut products, mut squares, mut start) = (0.0, 0.0, 0);
    for &length in series {
        let end = (start + length).min(r.len());
        let part = &r.as_slice()[start..end];
        products += part.windows(2).map(|w| w[0] * w[1]).sum::<f64>();
        squares += part.iter().map(|v| v * v).sum::<f64>();
        start = end;
    }
    if squares > 0.0 {
        products / squares
    } else {
        0.0
    }
}

/// The t quantile of a two-sided 95 % interval with `degrees_of_freedom`.
fn t_quantile(degrees_of_freedom: f64) -> f64 {
    StudentsT::new(0.0, 1.0, degrees_of_freedom.max(1.0)).map_or(12.706, |t| t.inverse_cdf(0.975))
}

/// The parameters of `free` with standard errors and 95 % intervals from the variances of u.
fn fitted(
    free: &[(f64, Transform)],
    variances: &[f64],
    degrees_of_freedom: f64,
) -> Vec<FittedParameter> {
    let t = t_quantile(degrees_of_freedom);
    free.iter()
        .zip(variances)
        .map(|(&(u, transform), variance)| {
            let spread = variance.max(0.0).sqrt();
            FittedParameter {
                value: transform.to_physical(u),
                stderr: transform.slope(u).abs() * spread,
                interval95: [
                    transform.to_physical(u - t * spread),
                    transform.to_physical(u + t * spread),
                ],
            }
        })
        .collect()
}

/// The most a positive parameter's 95 % interval may span (upper/lower) and still count as
/// identified: six decades (docs/model.md §12). Beyond, the data say next to nothing about it.
pub const MAX_INTERVAL_SPAN: f64 = 1e6;

/// An error unless every parameter of `values` (named `names`, kept in range by `transforms`)
/// has a finite standard error, positive unless `zero_allowed` (an exact fit), and a finite 95 %
/// interval, and a positive one's interval spans at most [`MAX_INTERVAL_SPAN`] (docs/model.md
/// §12): a zero error from s^2 (J^T J)^-1 or an interval to 0 or infinity is certainty or
/// ignorance the fit does not have.
fn bounded(
    names: &[String],
    transforms: &[Transform],
    values: &[FittedParameter],
    zero_allowed: bool,
) -> Result<(), FitError> {
    let weak: Vec<(String, String)> = names
        .iter()
        .zip(transforms)
        .zip(values)
        .filter_map(|((name, transform), p)| {
            let [lo, hi] = p.interval95;
            let span_bounded = match transform {
                Transform::Positive => lo > 0.0 && hi / lo <= MAX_INTERVAL_SPAN,
                Transform::Free => true,
            };
            let fine = p.stderr.is_finite()
                && (p.stderr > 0.0 || (zero_allowed && p.stderr == 0.0))
                && lo.is_finite()
                && hi.is_finite()
                && span_bounded;
            (!fine).then(|| {
                (
                    name.clone(),
                    format!(
                        "{name} = {} with standard error {} and 95 % interval [{}, {}]",
                        siloflow_check::number(p.value),
                        siloflow_check::number(p.stderr),
                        siloflow_check::number(lo),
                        siloflow_check::number(hi)
                    ),
                )
            })
        })
        .collect();
    if weak.is_empty() {
        return Ok(());
    }
    let (parameters, reasons): (Vec<String>, Vec<String>) = weak.into_iter().unzip();
    Err(FitError::Unbounded {
        parameters,
        reason: format!(
            "{}; an interval must be finite, of nonzero width and, for a positive parameter, \
             within a factor {MAX_INTERVAL_SPAN:e} end to end",
            reasons.join("; ")
        ),
    })
}

/// Replace the errors of the first `shared` parameters of `fit` by the jackknife over runs:
/// `leave_one_out[i]` holds those parameters fitted without run i.
///
/// An error where the resampled errors are zero or unbounded ([`FitError::Unbounded`]): runs
/// that agree exactly (the same run twice) carry no spread to estimate an error from.
pub fn jackknife(mut fit: Fit, leave_one_out: &[Vec<f64>], shared: usize) -> Result<Fit, FitError> {
    let runs = leave_one_out.len();
    if runs < 2 {
        return Ok(fit);
    }
    let g = runs as f64;
    let variances: Vec<f64> = (0..shared)
        .map(|j| {
            let transform = fit.free[j].1;
            let u: Vec<f64> = leave_one_out
                .iter()
                .map(|values| transform.to_free(values[j]))
                .collect();
            let mean = u.iter().sum::<f64>() / g;
            (g - 1.0) / g * u.iter().map(|v| (v - mean).powi(2)).sum::<f64>()
        })
        .collect();
    let degrees_of_freedom = g - 1.0;
    for ((_, parameter), new) in
        fit.parameters
            .iter_mut()
            .zip(fitted(&fit.free[..shared], &variances, degrees_of_freedom))
    {
        *parameter = new;
    }
    fit.uncertainty = Uncertainty::Jackknife { runs };
    fit.degrees_of_freedom = degrees_of_freedom;
    let (names, values): (Vec<String>, Vec<FittedParameter>) =
        fit.parameters[..shared].iter().cloned().unzip();
    let transforms: Vec<Transform> = fit.free[..shared].iter().map(|(_, t)| *t).collect();
    // Distinct runs that agree to the last bit (noise-free data) leave a jackknife error of 0.
    bounded(&names, &transforms, &values, true)?;
    Ok(fit)
}

/// How the residuals' correlation widens the error bars: an AR(1) series of lag-1
/// autocorrelation rho carries (1 + rho)/(1 - rho) times the variance of independent residuals
/// into every linear estimate (its long-run variance); below [`INDEPENDENT_LAG1`], or from fewer
/// than [`MIN_LAG1_PAIRS`] pairs, the residuals count as independent (factor 1).
fn variance_inflation(residuals: &DVector<f64>, series: &[usize]) -> (Uncertainty, f64) {
    let m = residuals.len() as f64;
    let pairs: usize = series.iter().map(|l| l.saturating_sub(1)).sum();
    if pairs < MIN_LAG1_PAIRS {
        return (Uncertainty::Independent, 1.0);
    }
    let rho = lag1_autocorrelation(residuals, series).min(1.0 - 1e-12);
    if rho > INDEPENDENT_LAG1 {
        let inflation = (1.0 + rho) / (1.0 - rho);
        (
            Uncertainty::Autocorrelated {
                lag1_autocorrelation: rho,
                effective_points: m / inflation,
            },
            inflation,
        )
    } else {
        (Uncertainty::Independent, 1.0)
    }
}

/// The correlation matrix of `covariance` (0 where a variance vanishes).
fn correlation(covariance: &DMatrix<f64>) -> Vec<Vec<f64>> {
    let n = covariance.nrows();
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let scale = (covariance[(i, i)] * covariance[(j, j)]).sqrt();
                    if scale > 0.0 {
                        covariance[(i, j)] / scale
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect()
}

/// Minimise the sum of squares of `residuals` over `parameters`; the residual vector is made of
/// consecutive series of the lengths `series` (one entry per measured curve, in its order), whose
/// autocorrelation sets the standard errors.
pub fn fit(
    parameters: &[Parameter],
    residuals: &Residuals,
    series: &[usize],
) -> Result<Fit, FitError> {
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
    let first = problem.current.clone().ok_or_else(|| problem.failure())?;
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
        return Err(match (&report.termination, &problem.error) {
            (TerminationReason::User(_), Some(ModelError::Scene(field))) => FitError::RunAway {
                parameter: format!("`{}`", field.field),
                reason: field.to_string(),
                free: parameters
                    .iter()
                    .filter(|p| p.transform == Transform::Positive)
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(","),
            },
            (TerminationReason::User(_), Some(error)) => FitError::NotConverged(format!(
                "a step led to parameters where the model fails: {error}"
            )),
            (termination, _) => FitError::NotConverged(format!("{termination:?}")),
        });
    }
    let free = problem.free.clone();
    let r = problem.current.clone().ok_or_else(|| problem.failure())?;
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
    let inverse = normal.try_inverse().ok_or_else(|| {
        FitError::NotConverged(
            "the data do not determine every parameter (J^T J is singular)".into(),
        )
    })?;
    let (uncertainty, inflation) = variance_inflation(&r, series);
    let covariance = inverse * (s2 * inflation);
    let degrees_of_freedom = (m as f64 / inflation - n as f64).max(1.0);
    let free: Vec<(f64, Transform)> = parameters
        .iter()
        .enumerate()
        .map(|(i, p)| (free[i], p.transform))
        .collect();
    let variances: Vec<f64> = (0..n).map(|i| covariance[(i, i)]).collect();
    let effective_points = m as f64 / inflation;
    if effective_points < 1.0 {
        return Err(FitError::Unbounded {
            parameters: names,
            reason: format!(
                "the residuals' lag-1 autocorrelation makes the {m} points worth \
                 {effective_points:.1} independent ones: less than one point says nothing of \
                 the noise"
            ),
        });
    }
    let correlation = correlation(&covariance);
    let values = fitted(&free, &variances, degrees_of_freedom);
    // A zero error is the truth only where the data are fitted exactly.
    bounded(&names, &problem.transforms, &values, ssr == 0.0)?;
    Ok(Fit {
        parameters: parameters
            .iter()
            .map(|p| p.name.clone())
            .zip(values)
            .collect(),
        uncertainty,
        degrees_of_freedom,
        correlation,
        rms_residual: (ssr / m as f64).sqrt(),
        n_points: m,
        free,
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
        let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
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
        let fit = fit(&params, &residuals, &[5]).unwrap();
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
        let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
            Ok(x.iter()
                .map(|x| (p[0] + p[1]) * x - 3.0 * x - 0.01 * x * x)
                .collect())
        };
        let parameter = |name: &str| Parameter {
            name: name.into(),
            start: 1.0,
            transform: Transform::Free,
        };
        let error = fit(&[parameter("a"), parameter("b")], &residuals, &[4]).unwrap_err();
        assert_eq!(
            error,
            FitError::NotIdentifiable {
                parameters: vec!["a".into(), "b".into()]
            }
        );
        // A parameter the residuals ignore.
        let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
            Ok(x.iter()
                .map(|x| p[0] * x - 2.0 * x - 0.01 * x * x)
                .collect())
        };
        let error = fit(&[parameter("a"), parameter("c")], &residuals, &[4]).unwrap_err();
        assert_eq!(
            error,
            FitError::NotIdentifiable {
                parameters: vec!["c".into()]
            }
        );
    }

    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use rand_distr::{Distribution, Normal};

    /// Does the 95 % interval of `parameter` hold `truth`?
    fn covers(fit: &Fit, parameter: &str, truth: f64) -> bool {
        let [lo, hi] = fit.parameter(parameter).unwrap().interval95;
        lo <= truth && truth <= hi
    }

    #[test]
    fn intervals_cover_the_truth_under_autocorrelated_noise() {
        // y_t = a + b t/n + e_t with AR(1) noise e_t = 0.9 e_(t-1) + 0.01 w_t, 400 points: the
        // independent-residual intervals are about 4.4 times too narrow ((1.9/0.1)^(1/2)).
        let (a, b, n, rho) = (1.0, 2.0, 400, 0.9_f64);
        let x: Vec<f64> = (0..n).map(|t| f64::from(t) / f64::from(n)).collect();
        let (mut corrected, mut naive) = (0, 0);
        let seeds = 200;
        for seed in 0..seeds {
            let mut rng = StdRng::seed_from_u64(seed);
            let normal = Normal::new(0.0, 0.01).unwrap();
            let mut e = normal.sample(&mut rng) / (1.0 - rho * rho).sqrt();
            let y: Vec<f64> = x
                .iter()
                .map(|x| {
                    e = rho * e + normal.sample(&mut rng);
                    a + b * x + e
                })
                .collect();
            let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
                Ok(x.iter().zip(&y).map(|(x, y)| p[0] + p[1] * x - y).collect())
            };
            let parameter = |name: &str, start| Parameter {
                name: name.into(),
                start,
                transform: Transform::Free,
            };
            let fit = fit(
                &[parameter("a", 0.0), parameter("b", 1.0)],
                &residuals,
                &[x.len()],
            )
            .unwrap();
            let Uncertainty::Autocorrelated {
                effective_points, ..
            } = fit.uncertainty
            else {
                panic!("seed {seed}: {:?}", fit.uncertainty);
            };
            corrected += usize::from(covers(&fit, "b", b));
            // The independent-residual interval: the same centre, the uncorrected width.
            let p = fit.parameter("b").unwrap();
            let width = 1.97 * p.stderr * (effective_points / n as f64).sqrt();
            naive += usize::from((p.value - b).abs() <= width);
        }
        let share = |count: usize| count as f64 / seeds as f64;
        assert!(
            (0.9..=0.99).contains(&share(corrected)),
            "coverage {}",
            share(corrected)
        );
        assert!(share(naive) < 0.6, "naive coverage {}", share(naive));
    }

    #[test]
    fn the_jackknife_over_runs_covers_a_parameter_that_scatters_between_runs() {
        // Six runs y = a_i + (b + delta_i) x + white noise, delta_i ~ N(0, 0.05): b is shared,
        // a_i is each run's own (as a time offset is); the run-to-run scatter is what a
        // prediction for another run must carry.
        let (b, runs, n) = (2.0, 6, 50);
        let x: Vec<f64> = (0..n).map(|t| f64::from(t) / f64::from(n)).collect();
        let seeds = 200;
        let (mut covered, mut within) = (0, 0);
        for seed in 0..seeds {
            let mut rng = StdRng::seed_from_u64(1000 + seed);
            let scatter = Normal::new(0.0, 0.05).unwrap();
            let noise = Normal::new(0.0, 0.001).unwrap();
            let data: Vec<Vec<f64>> = (0..runs)
                .map(|i| {
                    let slope = b + scatter.sample(&mut rng);
                    let offset = i as f64;
                    x.iter()
                        .map(|x| offset + slope * x + noise.sample(&mut rng))
                        .collect()
                })
                .collect();
            let fit_runs = |chosen: &[usize]| -> Fit {
                let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
                    Ok(chosen
                        .iter()
                        .enumerate()
                        .flat_map(|(k, &i)| {
                            x.iter()
                                .zip(&data[i])
                                .map(move |(x, y)| p[1 + k] + p[0] * x - y)
                        })
                        .collect())
                };
                let mut parameters = vec![Parameter {
                    name: "b".into(),
                    start: 1.0,
                    transform: Transform::Free,
                }];
                parameters.extend(chosen.iter().map(|i| Parameter {
                    name: format!("a{i}"),
                    start: 0.0,
                    transform: Transform::Free,
                }));
                fit(&parameters, &residuals, &vec![x.len(); chosen.len()]).unwrap()
            };
            let all: Vec<usize> = (0..runs).collect();
            let whole = fit_runs(&all);
            within += usize::from(covers(&whole, "b", b));
            let leave_one_out: Vec<Vec<f64>> = all
                .iter()
                .map(|&out| {
                    let rest: Vec<usize> = all.iter().copied().filter(|&i| i != out).collect();
                    vec![fit_runs(&rest).parameter("b").unwrap().value]
                })
                .collect();
            let jack = jackknife(whole, &leave_one_out, 1).unwrap();
            assert_eq!(jack.uncertainty, Uncertainty::Jackknife { runs: 6 });
            covered += usize::from(covers(&jack, "b", b));
        }
        let share = |count: usize| count as f64 / seeds as f64;
        assert!(
            (0.9..=0.99).contains(&share(covered)),
            "coverage {}",
            share(covered)
        );
        // The within-fit errors see the run-to-run scatter only through the residuals'
        // autocorrelation (each run's slope misfit is a smooth residual): they undercover.
        assert!(
            share(within) < share(covered),
            "within-fit coverage {}",
            share(within)
        );
    }

    #[test]
    fn too_few_points() {
        let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> { Ok(vec![p[0] - 1.0]) };
        let params = [Parameter {
            name: "a".into(),
            start: 0.0,
            transform: Transform::Free,
        }];
        assert!(matches!(
            fit(&params, &residuals, &[1]),
            Err(FitError::BadData(_))
        ));
    }
}
