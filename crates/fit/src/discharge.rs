//! mu, alpha, k, tan_repose and/or head_reach from discharge curves M(t), with a free time offset per data set.

use siloflow_core::{DEFAULT_TOLERANCE, Discharge, Scene};

use crate::least_squares::{ModelError, Parameter, Transform, fit, jackknife};
use crate::{Fit, FitError};

/// One measured discharge and the scene that describes it.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Label for messages and offsets.
    pub name: String,
    /// The scene of the run.
    pub scene: Scene,
    /// t (s).
    pub times: Vec<f64>,
    /// M (kg).
    pub masses: Vec<f64>,
}

/// A curve's initial mass (kg) and its (t, M) points inside the fitting window.
pub(crate) type Window = (f64, Vec<(f64, f64)>);

/// A fitted parameter: its name and dotted scene field.
pub const FREE_PARAMETERS: [(&str, &str); 16] = [
    ("mu", "dissipation.mu"),
    ("alpha", "dissipation.alpha"),
    ("k", "orifice.k"),
    ("tan_repose", "material.tan_repose"),
    ("head_reach", "balance.head_reach"),
    ("mu_frictionless", "dissipation.mu_frictionless"),
    ("mu_saturated", "dissipation.mu_saturated"),
    ("k_frictionless", "dissipation.k_frictionless"),
    ("k_saturated", "dissipation.k_saturated"),
    ("reach_frictionless", "dissipation.reach_frictionless"),
    ("reach_saturated", "dissipation.reach_saturated"),
    ("friction_scale", "dissipation.friction_scale"),
    ("channel_angle", "hopper.channel_angle"),
    ("convergence_exponent", "hopper.convergence_exponent"),
    ("half_angle", "hopper.half_angle"),
    ("outlet", "hopper.outlet"),
];

/// Fit the named `free` parameters (of `mu`, `alpha`, `k`, `tan_repose`, `head_reach`) shared by every curve, and one time
/// offset per curve, to the points between `window.0` and `window.1` of each curve's initial
/// mass; residuals (M_model(t - t0) - M_data)/M_data(0). With one curve the errors are corrected
/// for the residuals' autocorrelation; with several, the shared parameters' errors are the
/// jackknife over whole curves (each refitted without one run).
pub fn fit_discharge(curves: &[Curve], free: &[&str], window: (f64, f64)) -> Result<Fit, FitError> {
    let fields = fields_of(free)?;
    distinct(curves)?;
    let windows = windows(curves, window)?;
    let start_values = start_values(curves, &fields)?;
    let shared = fit_shared(curves, &fields, free, &windows, &start_values)?;
    if curves.len() < 2 {
        return Ok(shared);
    }
    // Leave each run out in turn, starting from the fitted values.
    let fitted: Vec<f64> = free
        .iter()
        .filter_map(|name| shared.parameter(name))
        .map(|p| p.value)
        .collect();
    let mut leave_one_out = Vec::with_capacity(curves.len());
    for left_out in 0..curves.len() {
        let (rest, rest_windows): (Vec<Curve>, Vec<Window>) = curves
            .iter()
            .zip(&windows)
            .enumerate()
            .filter(|(i, _)| *i != left_out)
            .map(|(_, (c, w))| (c.clone(), w.clone()))
            .unzip();
        let without = fit_shared(&rest, &fields, free, &rest_windows, &fitted)?;
        leave_one_out.push(
            free.iter()
                .filter_map(|name| without.parameter(name))
                .map(|p| p.value)
                .collect(),
        );
    }
    jackknife(shared, &leave_one_out, fields.len())
}

/// The scene field a fitted parameter (`mu`, `alpha` or `k`) sets.
pub fn field_of(name: &str) -> Option<&'static str> {
    FREE_PARAMETERS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, f)| *f)
}

/// The scene fields of the named parameters (of `mu`, `alpha`, `k`, `tan_repose`, `head_reach`).
pub(crate) fn fields_of(free: &[&str]) -> Result<Vec<&'static str>, FitError> {
    free.iter()
        .map(|name| {
            field_of(name).ok_or_else(|| FitError::UnknownParameter {
                name: (*name).to_string(),
                allowed: "some of mu, alpha, k, tan_repose, head_reach, or of a friction law's \
                          mu_frictionless, mu_saturated, k_frictionless, k_saturated, \
                          reach_frictionless, reach_saturated, friction_scale, or of a hopper's \
                          channel_angle, convergence_exponent, half_angle, outlet (its \
                          effective_friction_angle sets the regime, not the discharge)",
            })
        })
        .collect()
}

/// The values `fields` hold in the first curve's scene: where a fit starts. A field the scene's
/// laws do not have (`dissipation.mu` of a mu(I) law) is [`FitError::NotInScene`].
pub(crate) fn start_values(curves: &[Curve], fields: &[&str]) -> Result<Vec<f64>, FitError> {
    let scene = &curves
        .first()
        .ok_or_else(|| FitError::BadData("no discharge curves to fit".into()))?
        .scene;
    fields
        .iter()
        .map(|f| {
            scene
                .field_value(f)
                .map_err(|_| FitError::NotInScene {
                    name: name_of_field(f).to_owned(),
                    field: (*f).to_owned(),
                    available: available_in(scene),
                })?
                .ok_or_else(|| FitError::MissingStart {
                    field: (*f).to_owned(),
                    example: start_example(f),
                })
        })
        .collect()
}

/// The parameter name of the dotted `field` (the inverse of [`field_of`]).
fn name_of_field(field: &str) -> &str {
    FREE_PARAMETERS
        .iter()
        .find(|(_, f)| *f == field)
        .map_or(field, |(n, _)| *n)
}

/// The free parameters whose fields `scene` has, as a clause for a message.
fn available_in(scene: &Scene) -> String {
    let names: Vec<&str> = FREE_PARAMETERS
        .iter()
        .filter(|(_, field)| scene.field_value(field).is_ok())
        .map(|(name, _)| *name)
        .collect();
    if names.is_empty() {
        "this scene has none of the parameters a discharge fit frees".to_owned()
    } else {
        format!("this scene can free {}", names.join(", "))
    }
}

/// An error if two curves hold the same points: the same run twice would make the jackknife
/// over runs report no spread at all.
fn distinct(curves: &[Curve]) -> Result<(), FitError> {
    for (i, a) in curves.iter().enumerate() {
        if let Some(b) = curves[..i]
            .iter()
            .find(|b| b.times == a.times && b.masses == a.masses)
        {
            return Err(FitError::BadData(format!(
                "{} and {} hold the same discharge: each run may be given once (the errors of \
                 several runs come from their spread)",
                b.name, a.name
            )));
        }
    }
    Ok(())
}

/// A scene line that gives the optional field `field` a starting value, for a message.
fn start_example(field: &str) -> &'static str {
    match field {
        "material.tan_repose" => "tan_repose = 0.3 in [material], docs/model.md §15",
        "balance.head_reach" => "head_reach = 1.5 in [balance], docs/model.md §16",
        "hopper.channel_angle" => "channel_angle = 60.0 in [hopper], docs/model.md §24",
        "hopper.convergence_exponent" => {
            "convergence_exponent = 0.35 in [hopper], docs/model.md §24"
        }
        "hopper.outlet" => "outlet = 0.008 in [hopper], docs/model.md §24",
        _ => "the field with a value in its range",
    }
}

/// Each curve's initial mass and its points between `window.0` and `window.1` of it.
pub(crate) fn windows(curves: &[Curve], window: (f64, f64)) -> Result<Vec<Window>, FitError> {
    let (hi, lo) = window;
    if !(0.0 < lo && lo < hi && hi <= 1.0) {
        return Err(FitError::BadData(format!(
            "the window {},{} must satisfy 1 >= high > low > 0 (fractions of the initial mass)",
            siloflow_check::number(hi),
            siloflow_check::number(lo)
        )));
    }
    let mut windows = Vec::new();
    for curve in curves {
        let m0 = *curve
            .masses
            .first()
            .ok_or_else(|| FitError::BadData(format!("{}: no rows", curve.name)))?;
        if !(m0 > 0.0) {
            return Err(FitError::BadData(format!(
                "{}: the first mass is {} kg: a discharge to fit starts with grains inside",
                curve.name,
                siloflow_check::number(m0)
            )));
        }
        let points: Vec<(f64, f64)> = curve
            .times
            .iter()
            .zip(&curve.masses)
            .filter(|(_, m)| **m <= hi * m0 && **m >= lo * m0)
            .map(|(t, m)| (*t, *m))
            .collect();
        if points.len() < 3 {
            return Err(FitError::BadData(format!(
                "{}: only {} points between {} and {} of the initial mass",
                curve.name,
                points.len(),
                siloflow_check::number(hi),
                siloflow_check::number(lo)
            )));
        }
        windows.push((m0, points));
    }
    Ok(windows)
}

/// The least-squares fit of the `fields` (named `free`) shared by `curves`, one time offset
/// per curve, to the `windows` of points, from `start_values`.
fn fit_shared(
    curves: &[Curve],
    fields: &[&str],
    free: &[&str],
    windows: &[Window],
    start_values: &[f64],
) -> Result<Fit, FitError> {
    let every: Vec<(&str, usize)> = fields.iter().copied().zip(0..).collect();
    let assignment = Assignment {
        names: free.iter().map(|n| (*n).to_owned()).collect(),
        starts: start_values.to_vec(),
        fields: vec![every; curves.len()],
    };
    fit_assigned(curves, &assignment, windows)
}

/// What a fit varies: named parameters with their starting values, and for each curve the scene
/// fields it sets from them (field, index of the parameter).
pub(crate) struct Assignment<'a> {
    pub names: Vec<String>,
    pub starts: Vec<f64>,
    pub fields: Vec<Vec<(&'a str, usize)>>,
}

/// The least-squares fit of `assignment`'s parameters (positive) and one time offset per curve
/// to the `windows` of points of `curves`.
pub(crate) fn fit_assigned(
    curves: &[Curve],
    assignment: &Assignment,
    windows: &[Window],
) -> Result<Fit, FitError> {
    let solve = |c: usize, values: &[f64]| -> Result<Discharge, ModelError> {
        let (fields, indices): (Vec<&str>, Vec<usize>) =
            assignment.fields[c].iter().copied().unzip();
        let own: Vec<f64> = indices.iter().map(|&i| values[i]).collect();
        let model = curves[c].scene.with_fields(&fields, &own)?.resolve()?;
        Ok(Discharge::solve(&model, DEFAULT_TOLERANCE)?)
    };
    let mut parameters: Vec<Parameter> = assignment
        .names
        .iter()
        .zip(&assignment.starts)
        .map(|(name, start)| Parameter {
            name: name.clone(),
            start: start.max(1e-3),
            transform: Transform::Positive,
        })
        .collect();
    for (c, (curve, (_, points))) in curves.iter().zip(windows).enumerate() {
        // Start the offset where the data and the starting model cross the window's top.
        let discharge = solve(c, &assignment.starts).map_err(|e| match e {
            ModelError::Scene(field) => FitError::BadData(format!(
                "{}: the run's scene (the given scene with the run's fill, bulk density and \
                 orifice) is not valid: {field}",
                curve.name
            )),
            other => FitError::Model(other.to_string()),
        })?;
        let offset = points[0].0 - discharge.time_to_reach(points[0].1);
        parameters.push(Parameter {
            name: format!("offset[{}]", curve.name),
            start: offset,
            transform: Transform::Free,
        });
    }
    let n_shared = assignment.names.len();
    let residuals = |p: &[f64]| -> Result<Vec<f64>, ModelError> {
        let mut r = Vec::new();
        for (c, (m0, points)) in windows.iter().enumerate() {
            let discharge = solve(c, &p[..n_shared])?;
            let offset = p[n_shared + c];
            r.extend(
                points
                    .iter()
                    .map(|(t, m)| (discharge.mass_at(t - offset) - m) / m0),
            );
        }
        Ok(r)
    };
    let series: Vec<usize> = windows.iter().map(|(_, points)| points.len()).collect();
    fit(&parameters, &residuals, &series)
}
