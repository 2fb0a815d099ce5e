//! The exact inertial discharge for a constant friction (docs/model.md §7): the squared flow
//! rate Y = Q^2 obeys a linear equation in the height, so Y(z) is known in closed form and the
//! time is a quadrature, as in the quasi-static balance.
//!
//! With lambda = K^2/(g C^2) (C = rho_b A_s, K = sqrt(2 g) rho_o A_o), m = a M + m_w and
//! dQ/dt = -Q dQ/dM, the inertial balance (a M + m_w) dQ/dt = c Q^2 + g C^2 (beta - Q^2/K^2)
//! becomes, for Y(z) while Q > 0 (z = M/C, w = m_w/C, L = (a z + w)/2):
//!
//! ```text
//! (1 - c lambda) Y - lambda L dY/dz = K^2 beta(z),   Y(z0) = 0.
//! ```
//!
//! Its solution is a particular one, the slow manifold Y_s, minus the homogeneous solution
//! (a z + w)^{1/theta} that starts the flow from rest:
//!
//! ```text
//! Y(z) = Y_s(z) - Y_s(z0) ((a z + w)/(a z0 + w))^{1/theta},   theta = lambda a/(2 (1 - c lambda)).
//! ```
//!
//! Y_s is the Neumann series of (1 - eps L d/dz)^{-1} applied to K^2 beta/(1 - c lambda),
//! eps = lambda/(1 - c lambda). Because beta is a line plus one exponential, beta^(j) =
//! (-b)^{j-2} beta'' for j >= 2, and (eps L d/dz)^n beta sums over Stirling numbers of the second
//! kind, whose generating functions resum the series to
//!
//! ```text
//! Y_s = K^2/(1 - c lambda) [beta + u beta'/(1 - theta) + u^2 beta'' S(v)],   u = eps L, v = -b u,
//! S(v) = sum_{m >= 0} v^m / prod_{i=1}^{m+2} (1 - i theta).
//! ```
//!
//! S is asymptotic in theta (its terms turn back up near m = 1/theta): it is used while it
//! converges to 1e-17 with (m + 2) theta < 1/2 and |v| < 1/2, and theta <= 1/40 keeps the
//! ambiguity of an asymptotic series (about e^{-1/theta}) out of sight. Elsewhere, and under a
//! rate-dependent friction (where the equation for Y is not linear), the inertial balance is
//! integrated in time instead ([`super::inertial`]).
//!
//! The time is t(z) = int_z^{z0} C dz/sqrt(Y), by the Chebyshev quadrature of the quasi-static
//! solver in two segments: from the top, in sigma = sqrt(z0 - z) (Y ~ z0 - z as the flow starts
//! from rest), across the start-up layer; then down to the end in the end variable of the
//! quasi-static discharge (z = z_r + s^2 about the root z_r of Y_s, the height, or a logarithm).

use super::Trajectory;
use super::regularisation::Variable;
use siloflow_pressure::phi1;

use crate::chebyshev::PiecewiseIntegral;
use crate::inertia::Inertia;
use crate::{Balance, EndPoint, Model, Outcome, SolveError, bracket};

/// The largest theta for which the slow-manifold series is used.
pub const MAX_THETA: f64 = 1.0 / 40.0;

/// Terms of S(v) below this fraction of the sum end it.
const SERIES_TOLERANCE: f64 = 1e-17;

/// The start-up layer ends where the homogeneous solution has fallen to e^{-LAYER_EXPONENT}.
const LAYER_EXPONENT: f64 = 70.0;

/// Start-up ends when Q first reaches this fraction of the quasi-static Q(M).
pub const STARTUP_FRACTION: f64 = 0.99;

/// The equation for Y = Q^2 of one model and its closed-form solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SquaredFlow {
    balance: Balance,
    /// K^2/(1 - c lambda) (kg^2/(s^2 m)).
    amplitude: f64,
    /// eps = lambda/(1 - c lambda).
    epsilon: f64,
    /// theta = eps a/2.
    theta: f64,
    /// a, the share of the column's mass that carries kinetic energy.
    mass_factor: f64,
    /// w = m_w/C (m).
    moving_height: f64,
    /// 1 - c lambda.
    fixed_point_share: f64,
    /// z0 (m).
    initial_height: f64,
    /// Y_s(z0) (kg^2/s^2).
    initial_manifold: f64,
    /// C = rho_b A_s (kg/m).
    column: f64,
}

impl SquaredFlow {
    /// The closed form for `model` under `inertia`, if it applies: a constant friction and a
    /// series that converges at the top and at the base.
    pub fn new(model: &Model, inertia: Inertia) -> Option<Self> {
        let balance = model.balance;
        if balance.rate_dependence.is_some() {
            return None;
        }
        let column = model.bulk_density * model.silo_area;
        let k = balance.flow_scale;
        let lambda = k * k / (model.gravity * column * column);
        let fixed_point_share = 1.0 - inertia.momentum_factor * lambda;
        let epsilon = lambda / fixed_point_share;
        let theta = 0.5 * epsilon * inertia.mass_factor;
        if !(theta > 0.0 && theta <= MAX_THETA) {
            return None;
        }
        let mut flow = Self {
            balance,
            amplitude: k * k / fixed_point_share,
            epsilon,
            theta,
            mass_factor: inertia.mass_factor,
            moving_height: model.overweight_mass / column,
            fixed_point_share,
            initial_height: model.initial_height,
            initial_manifold: 0.0,
            column,
        };
        flow.initial_manifold = flow.manifold(model.initial_height)?;
        (flow.initial_manifold > 0.0).then_some(flow)
    }

    /// u = eps (a z + w)/2 (m), the relaxation length.
    fn relaxation_length(&self, z: f64) -> f64 {
        0.5 * self.epsilon * self.mass_factor.mul_add(z, self.moving_height)
    }

    /// S(v) = sum_m v^m / prod_{i=1}^{m+2}(1 - i theta), or `None` where it does not converge.
    fn series(&self, v: f64) -> Option<f64> {
        if v.abs() >= 0.5 {
            return None;
        }
        let theta = self.theta;
        let mut term = 1.0 / ((1.0 - theta) * (1.0 - 2.0 * theta));
        let mut sum = term;
        for m in 1.. {
            let shrink = 1.0 - (m + 2) as f64 * theta;
            if shrink < 0.5 {
                return None;
            }
            term *= v / shrink;
            sum += term;
            if term.abs() <= SERIES_TOLERANCE * sum.abs() {
                return Some(sum);
            }
        }
        None
    }

    /// The bracket beta + u beta'/(1 - theta) + u^2 beta'' S(v) of Y_s at height `z`, with beta
    /// given (the caller may have it in a more accurate form).
    fn bracket_with(&self, z: f64, head: f64) -> Option<f64> {
        let u = self.relaxation_length(z);
        let slope = self.balance.head_slope(z);
        let curvature = self.balance.head_curvature(z);
        let first = u * slope / (1.0 - self.theta);
        let second = u * u * curvature;
        // S is within a factor 2 of 1 where it converges; a negligible term needs no series.
        let negligible = 2.0 * second.abs() <= SERIES_TOLERANCE * (head.abs() + first.abs());
        let second = if negligible || second == 0.0 {
            0.0
        } else {
            second * self.series(-self.balance.decay_rate * u)?
        };
        Some(head + first + second)
    }

    /// Y_s(z), the slow manifold (kg^2/s^2), or `None` where its series fails.
    pub fn manifold(&self, z: f64) -> Option<f64> {
        let head = if z == 0.0 {
            self.balance.head_at_base()
        } else {
            self.balance.head(z)
        };
        Some(self.amplitude * self.bracket_with(z, head)?)
    }

    /// S(v) - S(v0), term by term with v^m - v0^m = (v - v0) sum_k v^k v0^(m-1-k), so that it
    /// keeps its digits as v approaches v0; `None` where the series does not converge.
    fn series_difference(&self, v: f64, v0: f64) -> Option<f64> {
        if v.abs().max(v0.abs()) >= 0.5 {
            return None;
        }
        let theta = self.theta;
        let dv = v - v0;
        // coefficient t_m, and p_m = sum_{k<m} v^k v0^(m-1-k), with p_{m+1} = v p_m + v0^m.
        let mut coefficient = 1.0 / ((1.0 - theta) * (1.0 - 2.0 * theta));
        let (mut partial, mut power) = (0.0, 1.0);
        let mut sum = 0.0;
        for m in 1.. {
            let shrink = 1.0 - (m + 2) as f64 * theta;
            if shrink < 0.5 {
                return None;
            }
            coefficient /= shrink;
            partial = v * partial + power;
            power *= v0;
            let term = coefficient * dv * partial;
            sum += term;
            let size = coefficient * v.abs().max(v0.abs()).powi(m - 1) * dv.abs();
            if size <= SERIES_TOLERANCE * sum.abs().max(f64::MIN_POSITIVE) || size == 0.0 {
                return Some(sum);
            }
        }
        None
    }

    /// Y_s(z_r + step) - Y_s(z_r), every term's difference written exactly: beta's from its
    /// expansion about z_r (docs/model.md §6), beta' and beta'' from the pure exponential of
    /// beta'', u linear, and S term by term; so that it keeps its digits as the step vanishes,
    /// and when a heavy overweight makes u large.
    ///
    /// Beyond one decay length (b |step| > 1) the expansion's terms cancel in a tall column, and
    /// the difference, as large as the values themselves there, is taken directly.
    fn manifold_difference(&self, z0: f64, step: f64) -> Option<f64> {
        let b = self.balance.decay_rate;
        if b * step.abs() > 1.0 {
            return Some(self.manifold(z0 + step)? - self.manifold(z0)?);
        }
        let top = self.balance.expand(z0);
        let (slope0, curvature0) = (top.slope, top.curvature);
        let head_drop = step * top.secant_slope(step);
        let slope_drop = curvature0 * step * phi1(b * step);
        let curvature_drop = curvature0 * (-b * step).exp_m1();
        let (slope, curvature) = (slope0 + slope_drop, curvature0 + curvature_drop);
        let u0 = self.relaxation_length(z0);
        let u_drop = 0.5 * self.epsilon * self.mass_factor * step;
        let u = u0 + u_drop;
        let first_drop = (u_drop * slope + u0 * slope_drop) / (1.0 - self.theta);
        let head = top.value + head_drop;
        let size = |u: f64, slope: f64, curvature: f64, head: f64| {
            let second = u * u * curvature;
            let first = u * slope / (1.0 - self.theta);
            2.0 * second.abs() <= SERIES_TOLERANCE * (head.abs() + first.abs()) || second == 0.0
        };
        let second_drop =
            if size(u0, slope0, curvature0, top.value) && size(u, slope, curvature, head) {
                0.0
            } else {
                let (v0, v) = (-b * u0, -b * u);
                let series = self.series(v)?;
                let series0 = self.series(v0)?;
                // d(u^2 S) = du (u + u0) S(v) + u0^2 dS.
                let weight_drop =
                    u_drop * (u + u0) * series + u0 * u0 * self.series_difference(v, v0)?;
                weight_drop * curvature + u0 * u0 * series0 * curvature_drop
            };
        Some(self.amplitude * (head_drop + first_drop + second_drop))
    }

    /// ((a z + w)/(a z0 + w))^{1/theta} at `depth` = z0 - z: the homogeneous solution's decay.
    fn homogeneous_fraction(&self, depth: f64) -> f64 {
        let top = self
            .mass_factor
            .mul_add(self.initial_height, self.moving_height);
        let exponent = (-self.mass_factor * depth / top).ln_1p() / self.theta;
        if exponent < -745.0 {
            0.0
        } else {
            exponent.exp()
        }
    }

    /// Y(z_r + step) - Y(z_r) (kg^2/s^2), exactly: the slow manifold's difference and the
    /// homogeneous solution's, -Y_s(z0) (l_r/l0)^{1/theta} expm1(ln1p(a step/l_r)/theta) with
    /// l = a z + w. For z_r >= 0.
    pub fn difference(&self, reference: f64, step: f64) -> Option<f64> {
        let a = self.mass_factor;
        let here = a.mul_add(reference, self.moving_height);
        let growth = ((a * step / here).ln_1p() / self.theta).exp_m1();
        let fraction = |z: f64| self.homogeneous_fraction(self.initial_height - z);
        // Near the reference the fractions' difference is written through expm1; farther, where
        // it is as large as the fractions themselves, directly (the growth may overflow).
        let homogeneous = if growth.abs() <= 1.0 {
            self.initial_manifold * fraction(reference) * growth
        } else {
            self.initial_manifold * (fraction(reference + step) - fraction(reference))
        };
        Some(self.manifold_difference(reference, step)? - homogeneous)
    }

    /// Y at `depth` below the initial fill (kg^2/s^2): accurate as the depth vanishes (Y(z0) = 0).
    pub fn below_top(&self, depth: f64) -> Option<f64> {
        self.difference(self.initial_height, -depth)
    }

    /// Y at height `z` (kg^2/s^2), away from the top: Y_s(z) once the homogeneous solution has
    /// decayed; while it has not (a heavy overweight drains the silo before the flow relaxes),
    /// Y_s(z) - Y_s(z0) is small against both terms and is taken from [`Self::below_top`].
    pub fn at_height(&self, z: f64) -> Option<f64> {
        let depth = self.initial_height - z;
        let fraction = self.homogeneous_fraction(depth);
        if fraction > 1e-3 {
            return self.below_top(depth);
        }
        Some(self.manifold(z)? - self.initial_manifold * fraction)
    }

    /// The depth below z0 beyond which the homogeneous solution is below e^-70 of Y_s(z0).
    fn layer_depth(&self) -> f64 {
        let top = self
            .mass_factor
            .mul_add(self.initial_height, self.moving_height);
        // (1 - a d/top)^{1/theta} = e^{-70}: d = top (1 - e^{-70 theta})/a.
        -top * (-LAYER_EXPONENT * self.theta).exp_m1() / self.mass_factor
    }

    /// K^2 beta(z) (kg^2/s^2): the squared quasi-static flow rate.
    fn quasi_static(&self, z: f64) -> f64 {
        let head = if z == 0.0 {
            self.balance.head_at_base()
        } else {
            self.balance.head(z)
        };
        self.amplitude * self.fixed_point_share * head
    }
}

/// The segment of the discharge from the end of the start-up layer down to the end.
#[derive(Debug, Clone, Copy, PartialEq)]
struct EndMap {
    variable: Variable,
    /// The origin of the variable: the root z_r of Y_s for the square root, 0 for the height,
    /// the segment's top for the logarithm (m).
    origin: f64,
    /// Where the segment starts (m).
    top: f64,
    /// Where the discharge ends (m).
    end: f64,
    /// The origin is a computed root of Y, whose few-ulp residual is removed by evaluating Y
    /// as its exact difference from there (as the quasi-static solver does for beta).
    exact_root: bool,
}

impl EndMap {
    fn height(&self, v: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => v * v + self.origin,
            Variable::Height => self.origin + v,
            Variable::Logarithm | Variable::LogarithmAbove => self.top * (-v).exp(),
        }
    }

    fn variable_at(&self, z: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => (z - self.origin).max(0.0).sqrt(),
            Variable::Height => z - self.origin,
            Variable::Logarithm | Variable::LogarithmAbove => (self.top / z).ln(),
        }
    }

    /// |dz/dv|.
    fn stretch(&self, v: f64) -> f64 {
        match self.variable {
            Variable::SquareRoot => 2.0 * v,
            Variable::Height => 1.0,
            Variable::Logarithm | Variable::LogarithmAbove => self.height(v),
        }
    }

    /// The variable's interval, low end first, and whether it grows as the silo empties.
    fn interval(&self) -> (f64, f64, bool) {
        let (a, b) = (self.variable_at(self.end), self.variable_at(self.top));
        match self.variable {
            Variable::Logarithm | Variable::LogarithmAbove => (b, a, true),
            _ => (a, b, false),
        }
    }
}

/// A solved inertial discharge by the closed form of Y and quadrature.
#[derive(Debug, Clone, PartialEq)]
pub struct InertialQuadrature {
    flow: SquaredFlow,
    start: PiecewiseIntegral,
    /// sigma at the end of the start segment.
    start_span: f64,
    end_map: EndMap,
    rest: PiecewiseIntegral,
    end: EndPoint,
    peak_flow_rate: f64,
    startup_time: f64,
    evaluations: usize,
}

/// Why the closed form does not apply: the caller then integrates in time.
#[derive(Debug, Clone, PartialEq)]
pub enum Unavailable {
    /// The closed form does not apply to this scene.
    NotApplicable,
    /// It applies, but its quadrature failed.
    Failed(SolveError),
}

impl InertialQuadrature {
    /// Solve the inertial discharge of `model` to relative `tolerance`, given the quasi-static
    /// end point `end`.
    pub fn solve(
        model: &Model,
        inertia: Inertia,
        end: &EndPoint,
        tolerance: f64,
    ) -> Result<Self, Unavailable> {
        if !matches!(
            end.outcome,
            Outcome::Emptied | Outcome::Asymptotic | Outcome::Arrested
        ) {
            return Err(Unavailable::NotApplicable);
        }
        let flow = SquaredFlow::new(model, inertia).ok_or(Unavailable::NotApplicable)?;
        let z0 = model.initial_height;
        let (end_map, end) = Self::end_map(&flow, end, z0)?;
        let z_end = end.height;
        let start_depth = flow.layer_depth().min(0.5 * (z0 - z_end));
        let start_span = start_depth.sqrt();
        let column = flow.column;
        let mut invalid = false;
        let mut evaluations = 0;
        let start = {
            let density = |sigma: f64| {
                evaluations += 1;
                match flow.below_top(sigma * sigma) {
                    Some(y) if y > 0.0 => 2.0 * sigma * column / y.sqrt(),
                    _ => {
                        invalid = true;
                        f64::NAN
                    }
                }
            };
            PiecewiseIntegral::build(density, 0.0, start_span, tolerance)
        };
        let end_map = EndMap {
            top: z0 - start_depth,
            ..end_map
        };
        let (lo, hi, _) = end_map.interval();
        let rest = {
            let density = |v: f64| {
                evaluations += 1;
                let z = end_map.height(v);
                let y = if end_map.exact_root {
                    flow.difference(end_map.origin, v * v)
                } else {
                    flow.at_height(z)
                };
                match y {
                    Some(y) if y > 0.0 => end_map.stretch(v) * column / y.sqrt(),
                    _ => {
                        invalid = true;
                        f64::NAN
                    }
                }
            };
            PiecewiseIntegral::build(density, lo, hi, tolerance)
        };
        let (start, rest) = match (start, rest) {
            (Ok(s), Ok(r)) => (s, r),
            _ if invalid => return Err(Unavailable::NotApplicable),
            (Err(e), _) | (_, Err(e)) => return Err(Unavailable::Failed(e)),
        };
        let mut solution = Self {
            flow,
            start,
            start_span,
            end_map,
            rest,
            end,
            peak_flow_rate: 0.0,
            startup_time: 0.0,
            evaluations,
        };
        solution.startup_time = solution.locate_startup();
        solution.peak_flow_rate = solution.locate_peak();
        Ok(solution)
    }

    /// The end of the inertial discharge and its variable: about the root of Y where the grains
    /// stop (near the quasi-static arrest, slightly below it: inertia carries the column on), or
    /// where Y_s vanishes at the end (or just below the base under a small load), the height where
    /// Y stays large, a logarithm for q = 1.
    fn end_map(
        flow: &SquaredFlow,
        end: &EndPoint,
        z0: f64,
    ) -> Result<(EndMap, EndPoint), Unavailable> {
        let map = |variable, origin, end: f64| EndMap {
            variable,
            origin,
            top: z0,
            end,
            exact_root: false,
        };
        let emptied = EndPoint {
            outcome: Outcome::Emptied,
            height: 0.0,
        };
        match end.outcome {
            Outcome::Asymptotic => return Ok((map(Variable::Logarithm, 0.0, end.height), *end)),
            Outcome::Arrested => {
                if let Some(root) = Self::arrest(flow, end.height)? {
                    let end = EndPoint {
                        outcome: Outcome::Arrested,
                        height: root,
                    };
                    let exact = EndMap {
                        exact_root: true,
                        ..map(Variable::SquareRoot, root, root)
                    };
                    return Ok((exact, end));
                }
                // Inertia carries the column past the quasi-static arrest to the base.
            }
            _ => {}
        }
        let base = flow.at_height(0.0).ok_or(Unavailable::NotApplicable)?;
        if base == 0.0 {
            return Ok((map(Variable::SquareRoot, 0.0, 0.0), emptied));
        }
        if base < 0.0 {
            return Err(Unavailable::NotApplicable);
        }
        // Y(0) > 0: the root of Y_s below the base, if it is within one fill height.
        let slope = |z: f64| flow.amplitude * flow.balance.head_slope(z) / (1.0 - flow.theta);
        let value = |z: f64| flow.manifold(z).unwrap_or(f64::NAN);
        if !(slope(0.0) > 0.0) || flow.homogeneous_fraction(z0) > 1e-3 {
            return Ok((map(Variable::Height, 0.0, 0.0), emptied));
        }
        let reach = z0.min(if flow.balance.decay_rate > 0.0 {
            1.0 / flow.balance.decay_rate
        } else {
            f64::INFINITY
        });
        let mut depth = 2.0 * base / slope(0.0);
        while depth <= reach {
            if value(-depth) <= 0.0 {
                let root = bracket::solve(|z| (value(z), slope(z)), -depth, 0.0);
                if root < 0.0 {
                    return Ok((map(Variable::SquareRoot, root, 0.0), emptied));
                }
                break;
            }
            depth *= 2.0;
        }
        Ok((map(Variable::Height, 0.0, 0.0), emptied))
    }

    /// The first root of Y below the quasi-static arrest `resting` (m), where the grains stop;
    /// `None` if Y stays positive down to the base.
    fn arrest(flow: &SquaredFlow, resting: f64) -> Result<Option<f64>, Unavailable> {
        let y = |z: f64| flow.at_height(z).unwrap_or(f64::NAN);
        let at_rest = y(resting);
        if !(at_rest > 0.0) {
            return Err(Unavailable::NotApplicable);
        }
        let mut step = 4.0 * flow.relaxation_length(resting).max(1e-9 * resting);
        loop {
            let below = resting - step;
            if below <= 0.0 {
                return if y(0.0) < 0.0 {
                    Ok(Some(bracket::solve_unsloped(y, 0.0, resting)))
                } else {
                    Ok(None)
                };
            }
            let value = y(below);
            if value.is_nan() {
                return Err(Unavailable::NotApplicable);
            }
            if value < 0.0 {
                return Ok(Some(bracket::solve_unsloped(y, below, resting)));
            }
            step *= 2.0;
        }
    }

    /// The start segment's share of the time.
    fn start_time(&self) -> f64 {
        self.start.total()
    }

    /// The discharge time (s).
    fn discharge_time(&self) -> f64 {
        self.start.total() + self.rest.total()
    }

    /// Where and how the discharge ends.
    pub fn end(&self) -> EndPoint {
        self.end
    }

    /// Time at end-segment variable `v` (s).
    fn time_at_variable(&self, v: f64) -> f64 {
        let (_, _, increases) = self.end_map.interval();
        let within = if increases {
            self.rest.running(v)
        } else {
            self.rest.total() - self.rest.running(v)
        };
        self.start_time() + within
    }

    /// The time at which the column height is `z`, between z_e and z0 (s).
    fn time_at_height(&self, z: f64) -> f64 {
        let depth = self.flow.initial_height - z;
        if depth <= self.start_span * self.start_span {
            self.start.running(depth.max(0.0).sqrt())
        } else {
            self.time_at_variable(self.end_map.variable_at(z))
        }
    }

    /// Where the discharge is at `time` in (0, T): in the start segment (sigma) or the rest (v).
    fn locate(&self, time: f64) -> Position {
        if time <= self.start_time() {
            Position::Start(self.start.invert(time))
        } else {
            let within = time - self.start_time();
            let (_, _, increases) = self.end_map.interval();
            Position::Rest(if increases {
                self.rest.invert(within)
            } else {
                self.rest.invert(self.rest.total() - within)
            })
        }
    }

    /// Y at a position, and its height.
    fn state(&self, position: Position) -> (f64, f64) {
        let (z, y) = match position {
            Position::Start(sigma) => (
                self.flow.initial_height - sigma * sigma,
                self.flow.below_top(sigma * sigma),
            ),
            Position::Rest(v) => {
                let z = self.end_map.height(v);
                (z, self.flow.at_height(z))
            }
        };
        (y.unwrap_or(0.0), z)
    }

    /// The positions to scan, in time order: every piece's midpoint and end, in the start
    /// segment, then in the rest.
    fn scan(&self) -> Vec<Position> {
        let samples = |points: Vec<f64>| -> Vec<f64> {
            let mut out = Vec::with_capacity(2 * points.len());
            for pair in points.windows(2) {
                out.push(0.5 * (pair[0] + pair[1]));
                out.push(pair[1]);
            }
            out
        };
        let mut positions: Vec<Position> = samples(self.start.breakpoints())
            .into_iter()
            .map(Position::Start)
            .collect();
        let mut rest = self.rest.breakpoints();
        let (_, _, increases) = self.end_map.interval();
        if !increases {
            rest.reverse();
        }
        positions.extend(samples(rest).into_iter().map(Position::Rest));
        positions
    }

    /// The position in the rest segment's variable (the start segment's end is the rest's top).
    fn in_rest(&self, position: Position) -> f64 {
        match position {
            Position::Rest(v) => v,
            Position::Start(_) => self.end_map.variable_at(self.end_map.top),
        }
    }

    /// The root of `f` between two scan positions, with f(before) < 0 <= f(after).
    fn refine(&self, before: Position, after: Position, f: impl Fn(Position) -> f64) -> Position {
        match (before, after) {
            (Position::Start(a), Position::Start(b)) => {
                Position::Start(bracket::solve_unsloped(|s| f(Position::Start(s)), a, b))
            }
            (_, Position::Rest(b)) => {
                let a = self.in_rest(before);
                let (lo, hi, sign) = if a < b { (a, b, 1.0) } else { (b, a, -1.0) };
                Position::Rest(bracket::solve_unsloped(
                    |v| sign * f(Position::Rest(v)),
                    lo,
                    hi,
                ))
            }
            (Position::Rest(_), Position::Start(_)) => after,
        }
    }

    /// The maximum of `f` between two scan positions around a sampled maximum, by golden
    /// section in each segment they span (the value is then exact to second order in the
    /// position's error).
    fn maximise(&self, lo: Position, hi: Position, f: impl Fn(Position) -> f64) -> f64 {
        let golden = |a: f64, b: f64, wrap: fn(f64) -> Position| {
            let ratio = 0.5 * (5f64.sqrt() - 1.0);
            let (mut a, mut b) = (a, b);
            let mut c = b - ratio * (b - a);
            let mut d = a + ratio * (b - a);
            let (mut fc, mut fd) = (f(wrap(c)), f(wrap(d)));
            for _ in 0..80 {
                if fc >= fd {
                    (b, d, fd) = (d, c, fc);
                    c = b - ratio * (b - a);
                    fc = f(wrap(c));
                } else {
                    (a, c, fc) = (c, d, fd);
                    d = a + ratio * (b - a);
                    fd = f(wrap(d));
                }
            }
            fc.max(fd)
        };
        match (lo, hi) {
            (Position::Start(a), Position::Start(b)) => golden(a, b, Position::Start),
            (Position::Rest(a), Position::Rest(b)) => golden(a, b, Position::Rest),
            (Position::Start(a), Position::Rest(b)) => golden(a, self.start_span, Position::Start)
                .max(golden(self.in_rest(lo), b, Position::Rest)),
            (Position::Rest(_), Position::Start(_)) => f64::NEG_INFINITY,
        }
    }

    /// The time of a position (s).
    fn time_of(&self, position: Position) -> f64 {
        match position {
            Position::Start(sigma) => self.start.running(sigma),
            Position::Rest(v) => self.time_at_variable(v),
        }
    }

    /// The first time Q reaches 99 % of the quasi-static Q(M) (s): the first root of
    /// Y - 0.99^2 K^2 beta; the discharge time if it is never reached.
    fn locate_startup(&self) -> f64 {
        let target = STARTUP_FRACTION * STARTUP_FRACTION;
        let f = |p: Position| {
            let (y, z) = self.state(p);
            y - target * self.flow.quasi_static(z)
        };
        let mut before = Position::Start(0.0);
        for point in self.scan() {
            if f(point) >= 0.0 {
                return self.time_of(self.refine(before, point, f));
            }
            before = point;
        }
        self.discharge_time()
    }

    /// The largest Q (kg/s): the largest sampled Y, refined between its neighbours.
    fn locate_peak(&self) -> f64 {
        let mut positions = vec![Position::Start(0.0)];
        positions.extend(self.scan());
        let values: Vec<f64> = positions.iter().map(|p| self.state(*p).0).collect();
        let best = (0..values.len())
            .max_by(|&i, &j| values[i].total_cmp(&values[j]))
            .unwrap_or(0);
        let peak = if best + 1 == values.len() {
            values[best]
        } else {
            let lo = positions[best.saturating_sub(1)];
            let hi = positions[best + 1];
            self.maximise(lo, hi, |p| self.state(p).0).max(values[best])
        };
        peak.max(0.0).sqrt()
    }
}

impl Trajectory for InertialQuadrature {
    fn duration(&self) -> f64 {
        self.discharge_time()
    }

    fn height_at(&self, time: f64) -> f64 {
        match self.locate(time) {
            Position::Start(sigma) => self.flow.initial_height - sigma * sigma,
            Position::Rest(v) => self.end_map.height(v),
        }
    }

    fn time_at(&self, height: f64) -> f64 {
        self.time_at_height(height)
    }

    fn flow_rate_at(&self, time: f64) -> f64 {
        self.state(self.locate(time)).0.max(0.0).sqrt()
    }

    fn evaluations(&self) -> usize {
        self.evaluations
    }

    fn peak_flow_rate(&self) -> Option<f64> {
        Some(self.peak_flow_rate)
    }

    fn startup_time(&self) -> Option<f64> {
        Some(self.startup_time)
    }
}

/// A place along the discharge in one of the two segments' variables.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Position {
    Start(f64),
    Rest(f64),
}
