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
//! The time t(z) = int_z^{z0} C dz/sqrt(Y) is a quadrature (`inertial_quadrature.rs`).

use siloflow_pressure::phi1;

use crate::balance::HeadExpansion;
use crate::inertia::Inertia;
use crate::{Balance, Model};

/// The largest theta for which the slow-manifold series is used.
pub const MAX_THETA: f64 = 1.0 / 40.0;

/// Terms of S(v) below this fraction of the sum end it.
const SERIES_TOLERANCE: f64 = 1e-17;

/// The start-up layer ends where the homogeneous solution has fallen to e^{-LAYER_EXPONENT}.
const LAYER_EXPONENT: f64 = 50.0;

/// Start-up ends when Q first reaches this fraction of the quasi-static Q(M).
pub const STARTUP_FRACTION: f64 = 0.99;

/// The equation for Y = Q^2 of one model and its closed-form solution.
#[derive(Debug, Clone)]
pub struct SquaredFlow {
    pub(super) balance: Balance,
    /// K^2/(1 - c lambda) (kg^2/(s^2 m)).
    pub(super) amplitude: f64,
    /// eps = lambda/(1 - c lambda).
    epsilon: f64,
    /// theta = eps a/2.
    pub(super) theta: f64,
    /// a, the share of the column's mass that carries kinetic energy.
    mass_factor: f64,
    /// w = m_w/C (m).
    moving_height: f64,
    /// 1 - c lambda.
    fixed_point_share: f64,
    /// z0 (m).
    pub(super) initial_height: f64,
    /// Y_s(z0) (kg^2/s^2).
    initial_manifold: f64,
    /// C = rho_b A_s (kg/m).
    pub(super) column: f64,
    /// What differences from the top need, computed once.
    top: Anchor,
}

/// The pieces of Y_s and of the homogeneous solution at a reference height z_r, computed once
/// for the many differences [`SquaredFlow::difference`] takes from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// z_r (m).
    height: f64,
    /// beta and its derivatives at z_r.
    head: HeadExpansion,
    /// u(z_r) (m).
    relaxation: f64,
    /// S(-b u(z_r)), `None` where the series does not converge there.
    series: Option<f64>,
    /// a z_r + w (m).
    moving: f64,
    /// The homogeneous solution's decay from z0 to z_r.
    fraction: f64,
}

impl SquaredFlow {
    /// The closed form for `model` under `inertia`, if it applies: a constant friction and a
    /// series that converges at the top and at the base.
    pub fn new(model: &Model, inertia: Inertia) -> Option<Self> {
        let balance = &model.balance;
        if balance.rate_dependence.is_some() {
            return None;
        }
        let column = model.mass_per_height();
        let k = balance.flow_scale;
        let lambda = k * k / (model.gravity * column * column);
        let fixed_point_share = 1.0 - inertia.momentum_factor * lambda;
        let epsilon = lambda / fixed_point_share;
        let theta = 0.5 * epsilon * inertia.mass_factor;
        if !(theta > 0.0 && theta <= MAX_THETA) {
            return None;
        }
        let mut flow = Self {
            balance: balance.clone(),
            amplitude: k * k / fixed_point_share,
            epsilon,
            theta,
            mass_factor: inertia.mass_factor,
            moving_height: model.overweight_mass / column,
            fixed_point_share,
            initial_height: model.initial_height,
            initial_manifold: 0.0,
            column,
            top: Anchor {
                height: model.initial_height,
                head: balance.expand(model.initial_height),
                relaxation: 0.0,
                series: None,
                moving: 0.0,
                fraction: 1.0,
            },
        };
        flow.initial_manifold = flow.manifold(model.initial_height)?;
        flow.top = flow.anchor(model.initial_height);
        (flow.initial_manifold > 0.0).then_some(flow)
    }

    /// The anchor of differences from height `z` (m).
    pub fn anchor(&self, z: f64) -> Anchor {
        let relaxation = self.relaxation_length(z);
        Anchor {
            height: z,
            head: self.balance.expand(z),
            relaxation,
            series: self.series(-self.balance.decay_rate * relaxation),
            moving: self.mass_factor.mul_add(z, self.moving_height),
            fraction: self.homogeneous_fraction(self.initial_height - z),
        }
    }

    /// u = eps (a z + w)/2 (m), the relaxation length.
    pub(super) fn relaxation_length(&self, z: f64) -> f64 {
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
        let (larger, mut larger_power) = (v.abs().max(v0.abs()), 1.0);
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
            // coefficient max(|v|, |v0|)^(m-1) |dv| bounds the term.
            let size = coefficient * larger_power * dv.abs();
            larger_power *= larger;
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
    /// Beyond one decay length (b |step| > 1) the expansion's terms may cancel in a tall column:
    /// there the difference is taken directly if the expansion's terms, bounded as in
    /// [`crate::discharge::regularisation`], outgrow those of beta itself (a heavy load makes
    /// beta's terms the larger, and its direct difference the one that cancels), or if the
    /// expansion's series does not converge.
    fn manifold_difference(&self, anchor: &Anchor, step: f64) -> Option<f64> {
        let b = self.balance.decay_rate;
        let z0 = anchor.height;
        let direct = || Some(self.manifold(z0 + step)? - self.manifold(z0)?);
        if b * step.abs() > 1.0 {
            let top = anchor.head;
            let expansion_size = (top.slope.abs() + top.curvature.abs() / b) * step.abs();
            if expansion_size > self.balance.head_magnitude(z0 + step) {
                return direct();
            }
            return self.expanded_difference(anchor, step).or_else(direct);
        }
        self.expanded_difference(anchor, step)
    }

    /// [`Self::manifold_difference`] from the expansion about the anchor, exact for any step.
    fn expanded_difference(&self, anchor: &Anchor, step: f64) -> Option<f64> {
        let b = self.balance.decay_rate;
        let top = anchor.head;
        let (slope0, curvature0) = (top.slope, top.curvature);
        let head_drop = step * top.secant_slope(step);
        // beta'' is a pure exponential: where it vanishes it vanishes everywhere, and its drops
        // are 0 (not 0 times an exponential that overflows many decay lengths down).
        let (slope_drop, curvature_drop) = if curvature0 == 0.0 {
            (0.0, 0.0)
        } else {
            (
                curvature0 * step * phi1(b * step),
                curvature0 * (-b * step).exp_m1(),
            )
        };
        let (slope, curvature) = (slope0 + slope_drop, curvature0 + curvature_drop);
        let u0 = anchor.relaxation;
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
                let series0 = anchor.series?;
                // d(u^2 S) = du (u + u0) S(v) + u0^2 dS.
                let weight_drop =
                    u_drop * (u + u0) * series + u0 * u0 * self.series_difference(v, v0)?;
                weight_drop * curvature + u0 * u0 * series0 * curvature_drop
            };
        Some(self.amplitude * (head_drop + first_drop + second_drop))
    }

    /// ((a z + w)/(a z0 + w))^{1/theta} at `depth` = z0 - z: the homogeneous solution's decay.
    pub(super) fn homogeneous_fraction(&self, depth: f64) -> f64 {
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

    /// Y(z_r + step) - Y(z_r) (kg^2/s^2) from the anchor at z_r, exactly: the slow manifold's
    /// difference and the homogeneous solution's, -Y_s(z0) (l_r/l0)^{1/theta}
    /// expm1(ln1p(a step/l_r)/theta) with l = a z + w. For z_r >= 0.
    pub fn difference(&self, anchor: &Anchor, step: f64) -> Option<f64> {
        let growth = ((self.mass_factor * step / anchor.moving).ln_1p() / self.theta).exp_m1();
        // Near the reference the fractions' difference is written through expm1; farther, where
        // it is as large as the fractions themselves, directly (the growth may overflow).
        let homogeneous = if growth.abs() <= 1.0 {
            self.initial_manifold * anchor.fraction * growth
        } else {
            let below = self.homogeneous_fraction(self.initial_height - anchor.height - step);
            self.initial_manifold * (below - anchor.fraction)
        };
        Some(self.manifold_difference(anchor, step)? - homogeneous)
    }

    /// Y at `depth` below the initial fill (kg^2/s^2): accurate as the depth vanishes (Y(z0) = 0).
    pub fn below_top(&self, depth: f64) -> Option<f64> {
        self.difference(&self.top, -depth)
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

    /// The depth below z0 beyond which the homogeneous solution is below e^-50 (2e-22) of
    /// Y_s(z0), far below any tolerance: the rest of the discharge sees no trace of the layer.
    pub(super) fn layer_depth(&self) -> f64 {
        let top = self
            .mass_factor
            .mul_add(self.initial_height, self.moving_height);
        // (1 - a d/top)^{1/theta} = e^{-50}: d = top (1 - e^{-50 theta})/a.
        -top * (-LAYER_EXPONENT * self.theta).exp_m1() / self.mass_factor
    }

    /// K^2 beta(z)/(1 - c lambda) (kg^2/s^2): the Y at which dY/dz = 0 by the equation for Y
    /// (docs/model.md §7), where the flow rate turns (its peak, when it rises first).
    pub(super) fn turning(&self, z: f64) -> f64 {
        self.quasi_static(z) / self.fixed_point_share
    }

    /// K^2 beta(z) (kg^2/s^2): the squared quasi-static flow rate.
    pub(super) fn quasi_static(&self, z: f64) -> f64 {
        let head = if z == 0.0 {
            self.balance.head_at_base()
        } else {
            self.balance.head(z)
        };
        self.amplitude * self.fixed_point_share * head
    }
}
