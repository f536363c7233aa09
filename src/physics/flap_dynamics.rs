//! The flap equations in time (`docs/theory/time.md` eqs. 1–2): a hinged or gimballed rotor's multi-blade state
//! y = (β0, β1c, β1s, β̇0, β̇1c, β̇1s) stepped over dt on the frozen flow.
//!
//! y' = f(y) = (β̇, β̈(β, β̇)), β̈ from [`FlapSettings::accelerations`] with the aerodynamic
//! moments of the rotor evaluated at y (they depend on β̇ through the flap velocity). The step
//! is the two-stage SDIRK scheme with γ = 1 − 1/√2 (Alexander 1977): L-stable, stiffly
//! accurate, second order, so the strong aerodynamic damping of the flap modes (γ_Lock Ω/16)
//! never limits dt. Each stage is solved by simplified Newton iterations on a Jacobian of f
//! (central differences; the previous step's while it serves), to 1e-13 rad. A steady state (f = 0, the harmonic
//! balance of `docs/theory/flapping.md` eq. 4) is a fixed point of the step, whatever dt.

use crate::physics::flap::{FlapMoments, FLAP_LIMIT};
use crate::physics::motion::HubRates;
use crate::rotor::blade::Flapping;
use crate::rotor::{FlapModel, FlapSettings};
use crate::util::math::Real;

/// The SDIRK coefficient γ = 1 − 1/√2.
const GAMMA: Real = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
/// A Newton iterate whose estimated error ([`error_left`]; angles [rad], rates over Ω) is
/// below this ends a stage (here and in an actuator line's blade steps,
/// [`crate::physics::blade_flap`]).
pub(crate) const TOLERANCE: Real = 1e-13;
/// Most Newton iterations per stage (or per blade step).
pub(crate) const ITERATIONS: usize = 50;
/// Step of the Jacobian's central differences [rad] (rates: times Ω).
const PERTURBATION: Real = 1e-5;

/// A rotor's blade motion in multi-blade coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlapState {
    /// β0, β1c, β1s \[rad].
    pub flapping: Flapping,
    /// β̇0, β̇1c, β̇1s [rad/s].
    pub rates: [Real; 3],
}

type Vector6 = nalgebra::SVector<Real, 6>;
type Matrix6 = nalgebra::SMatrix<Real, 6, 6>;

impl FlapState {
    fn to_vector(self) -> Vector6 {
        let [b0, b1, b2] = self.flapping.to_array();
        let [r0, r1, r2] = self.rates;
        Vector6::new(b0, b1, b2, r0, r1, r2)
    }

    fn from_vector(y: &Vector6) -> Self {
        FlapState {
            flapping: Flapping::from_array([y[0], y[1], y[2]]),
            rates: [y[3], y[4], y[5]],
        }
    }
}

/// Why a step failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    /// The aerodynamic moments were not finite at a trial state.
    NotFinite,
    /// Newton's iterations did not converge in a stage.
    NotConverged,
    /// A flap angle passed [`FLAP_LIMIT`].
    TooLarge,
}

/// The Jacobian ∂f/∂y of a rotor's last step, kept for its next one: simplified Newton
/// converges on a slightly stale Jacobian, and a stage that does not converge within
/// 8 iterations recomputes it (12 rotor evaluations saved per step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian(Matrix6);

impl Jacobian {
    /// Its 36 entries, column by column.
    pub(crate) fn to_values(self) -> Vec<Real> {
        self.0.as_slice().to_vec()
    }

    /// The Jacobian of 36 finite entries given column by column, else `None`.
    pub(crate) fn from_values(values: &[Real]) -> Option<Self> {
        (values.len() == 36 && values.iter().all(|v| v.is_finite()))
            .then(|| Jacobian(Matrix6::from_column_slice(values)))
    }
}

/// Newton iterations a stage may take on a kept Jacobian before it is recomputed.
const STALE_ITERATIONS: usize = 8;

/// One step of `dt` \[s] from `start` of a rotor with blade motion `settings`, turning at
/// `omega` [rad/s] on a hub turning at `hub`; `moments(state)` gives one blade's aerodynamic
/// flap moments at a state (`None` if they are not finite), and `at_start` are those at
/// `start` (the caller's evaluation of the rotor on this flow). `kept` is the Jacobian of the
/// rotor's last step (`None`: compute one); it holds this step's afterwards (`None` after a
/// failure). Returns the state at the end.
pub fn step(
    settings: &FlapSettings,
    (omega, hub): (Real, &HubRates),
    dt: Real,
    (start, at_start): (FlapState, FlapMoments),
    kept: &mut Option<Jacobian>,
    mut moments: impl FnMut(&FlapState) -> Option<FlapMoments>,
) -> Result<FlapState, StepFailure> {
    // The gimbal has no coning freedom: β0 and β̇0 stay.
    let active: &[usize] = match settings.model {
        FlapModel::Gimbal => &[1, 2, 4, 5],
        _ => &[0, 1, 2, 3, 4, 5],
    };
    // f(y) with the aerodynamic moments m at y.
    let slope = |y: &Vector6, m: &FlapMoments| -> Vector6 {
        let state = FlapState::from_vector(y);
        let a = settings.accelerations((&state.flapping, &state.rates), m, omega, hub);
        let full = Vector6::new(y[3], y[4], y[5], a[0], a[1], a[2]);
        let mut masked = Vector6::zeros();
        for &i in active {
            masked[i] = full[i];
        }
        masked
    };
    let mut f = |y: &Vector6| -> Result<Vector6, StepFailure> {
        let m = moments(&FlapState::from_vector(y)).ok_or(StepFailure::NotFinite)?;
        Ok(slope(y, &m))
    };
    let scale = Vector6::new(1.0, 1.0, 1.0, omega, omega, omega);
    let y0 = start.to_vector();
    let f0 = slope(&y0, &at_start);
    let mut stale = kept.take();
    loop {
        let (jacobian, limit) = match stale.take() {
            Some(Jacobian(j)) => (j, STALE_ITERATIONS),
            None => {
                // By central differences on the active entries, at the start.
                let mut j = Matrix6::zeros();
                for &k in active {
                    let delta = PERTURBATION * scale[k];
                    let (mut up, mut down) = (y0, y0);
                    up[k] += delta;
                    down[k] -= delta;
                    j.set_column(k, &((f(&up)? - f(&down)?) / (2.0 * delta)));
                }
                (j, ITERATIONS)
            }
        };
        match sdirk(&mut f, (y0, f0), dt, &jacobian, (scale, limit)) {
            Ok(end) => {
                *kept = Some(Jacobian(jacobian));
                return Ok(FlapState::from_vector(&end));
            }
            // A kept Jacobian too far off: once more with a fresh one.
            Err(StepFailure::NotConverged) if limit == STALE_ITERATIONS => continue,
            Err(failure) => return Err(failure),
        }
    }
}

/// The two SDIRK stages from y0 (where f is f0) over `dt` with simplified Newton on
/// `jacobian`, each within `limit` iterations; the state at the end.
fn sdirk(
    f: &mut impl FnMut(&Vector6) -> Result<Vector6, StepFailure>,
    (y0, f0): (Vector6, Vector6),
    dt: Real,
    jacobian: &Matrix6,
    (scale, limit): (Vector6, usize),
) -> Result<Vector6, StepFailure> {
    let h = GAMMA * dt;
    let newton = (Matrix6::identity() - jacobian * h)
        .try_inverse()
        .ok_or(StepFailure::NotConverged)?;
    // Solves Y = base + h f(Y) from Y = y0; returns Y and f(Y). Y is accepted once the error
    // left in it is below the tolerance, and f is not evaluated there: the stage equation gives
    // f(Y) = (Y − base)/h to the Newton residual (Hairer & Wanner 1996, IV.8).
    let mut stage = |base: Vector6| -> Result<(Vector6, Vector6), StepFailure> {
        let (mut y, mut fy) = (y0, f0);
        let mut previous = None;
        for _ in 0..limit {
            let correction = newton * (base + fy * h - y);
            y += correction;
            if !y.iter().all(|v| v.is_finite()) {
                return Err(StepFailure::NotFinite);
            }
            if y.iter().take(3).any(|b| b.abs() > FLAP_LIMIT) {
                return Err(StepFailure::TooLarge);
            }
            let size = correction.component_div(&scale).amax();
            if error_left(size, previous) < TOLERANCE {
                return Ok((y, (y - base) / h));
            }
            previous = Some(size);
            fy = f(&y)?;
        }
        Err(StepFailure::NotConverged)
    };
    let (_, f1) = stage(y0)?;
    let (y2, _) = stage(y0 + f1 * ((1.0 - GAMMA) * dt))?;
    Ok(y2)
}

/// The error left in a Newton iterate after a correction of scaled size `size`, the previous
/// one `previous` (none on the first): the correction itself on the first iteration, then
/// θ/(1 − θ) × `size` with θ = `size`/`previous` the observed contraction (Hairer & Wanner
/// 1996, IV.8); infinite while the iteration does not contract.
pub(crate) fn error_left(size: Real, previous: Option<Real>) -> Real {
    match previous {
        None => size,
        Some(previous) if size < previous => {
            let theta = size / previous;
            theta / (1.0 - theta) * size
        }
        Some(_) => Real::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`step`] from `start` with the moments there evaluated first (as the model's stage 1 does).
    fn step_from(
        settings: &FlapSettings,
        spin: (Real, &HubRates),
        dt: Real,
        start: FlapState,
        kept: &mut Option<Jacobian>,
        moments: &mut impl FnMut(&FlapState) -> Option<FlapMoments>,
    ) -> Result<FlapState, StepFailure> {
        let at_start = moments(&start).ok_or(StepFailure::NotFinite)?;
        step(settings, spin, dt, (start, at_start), kept, moments)
    }

    /// A centrally hinged blade with linear aerodynamic damping and stiffness,
    /// M = −c β̇ of the blade (per harmonic), for which f is linear: Newton's first iteration
    /// solves each stage.
    fn linear_blade() -> (FlapSettings, impl FnMut(&FlapState) -> Option<FlapMoments>) {
        let settings = FlapSettings {
            model: FlapModel::Hinged,
            inertia: 2.0,
            spring: 50.0,
            ..FlapSettings::default()
        };
        let damping = 0.5 * 2.0 * 10.0; // γ/8 IβΩ with γ = 4, Ω = 10
        let moments = move |s: &FlapState| {
            let b = s.flapping.to_array();
            Some(FlapMoments {
                moment: [
                    -damping * s.rates[0],
                    // The blade's 1/rev rate harmonics: β̇1c + Ωβ1s and β̇1s − Ωβ1c.
                    -damping * (s.rates[1] + 10.0 * b[2]),
                    -damping * (s.rates[2] - 10.0 * b[1]),
                ],
                shear: [0.0; 3],
            })
        };
        (settings, moments)
    }

    #[test]
    fn a_steady_state_is_a_fixed_point_and_a_disturbance_decays_at_second_order() {
        let (settings, mut moments) = linear_blade();
        let hub = HubRates::default();
        // The equilibrium of the linear blade is β = 0: it stays there bitwise.
        let rest = FlapState::default();
        let kept = step_from(&settings, (10.0, &hub), 0.05, rest, &mut None, &mut moments).unwrap();
        assert_eq!(kept, rest);
        // A coning disturbance: Iβ0'' = −(Ω²I + K)β0 − cβ0' is a damped oscillator,
        // β0(t) = e^{−ζt}(cos ωd t + ζ/ωd sin ωd t) with ζ = c/(2I), ωd² = k/I − ζ².
        let start = FlapState {
            flapping: Flapping {
                coning: 0.01,
                ..Flapping::default()
            },
            ..FlapState::default()
        };
        let (zeta, k_over_i): (Real, Real) = (10.0 / 4.0, (100.0 * 2.0 + 50.0) / 2.0);
        let wd = (k_over_i - zeta * zeta).sqrt();
        let exact = 0.01 * (-zeta).exp() * (wd.cos() + zeta / wd * wd.sin());
        let mut error = |steps: usize| {
            let dt = 1.0 / steps as Real;
            let (mut s, mut kept) = (start, None);
            for _ in 0..steps {
                s = step_from(&settings, (10.0, &hub), dt, s, &mut kept, &mut moments).unwrap();
            }
            (s.flapping.coning - exact).abs()
        };
        let (coarse, fine) = (error(50), error(100));
        let order = (coarse / fine).log2();
        assert!(
            (1.9..2.2).contains(&order),
            "order {order}: {coarse} {fine}"
        );
        assert!(fine < 1e-5, "{fine}");

        // Each blade is the same oscillator, so a tilt β1c = 0.01 with the blades at rest
        // (β̇1s = Ω β1c) is β_k(t) = 0.01 cos ψ_k(0) D(t) with D = exact/0.01: in multi-blade
        // coordinates β1c = 0.01 D cos Ωt, β1s = 0.01 D sin Ωt (the Coriolis terms at work).
        let mut s = FlapState {
            flapping: Flapping {
                cos: 0.01,
                ..Flapping::default()
            },
            rates: [0.0, 0.0, 0.1],
        };
        let mut kept = None;
        for _ in 0..400 {
            s = step_from(
                &settings,
                (10.0, &hub),
                1.0 / 400.0,
                s,
                &mut kept,
                &mut moments,
            )
            .unwrap();
        }
        let (c, d) = (s.flapping.cos, s.flapping.sin);
        let (sin10, cos10) = (10.0 as Real).sin_cos();
        assert!((c - exact * cos10).abs() < 1e-6, "{c} vs {}", exact * cos10);
        assert!((d - exact * sin10).abs() < 1e-6, "{d} vs {}", exact * sin10);
    }

    #[test]
    fn a_stage_stops_once_the_error_left_is_below_the_tolerance() {
        assert_eq!(error_left(1e-6, None), 1e-6);
        let left = error_left(1e-9, Some(1e-6));
        assert!((left - 1e-12 / 0.999).abs() < 1e-24, "{left}");
        assert_eq!(error_left(2e-6, Some(1e-6)), Real::INFINITY);
        // A blade with a cubic aerodynamic stiffness, so Newton does not end in one iteration:
        // the step on a stale Jacobian (kept from a step elsewhere) and the step on a fresh one
        // stop at the same state to the tolerance, the stale one after fewer evaluations than
        // a fresh Jacobian costs.
        let (settings, _) = linear_blade();
        let hub = HubRates::default();
        let calls = std::cell::Cell::new(0);
        let mut cubic = |s: &FlapState| {
            calls.set(calls.get() + 1);
            let b = s.flapping.to_array();
            Some(FlapMoments {
                moment: std::array::from_fn(|k| -10.0 * s.rates[k] - 2e4 * b[k].powi(3)),
                shear: [0.0; 3],
            })
        };
        let start = FlapState {
            flapping: Flapping::from_array([0.05, 0.02, -0.03]),
            rates: [0.1, -0.2, 0.3],
        };
        let elsewhere = FlapState {
            flapping: Flapping::from_array([0.04, 0.025, -0.02]),
            ..start
        };
        let mut kept = None;
        step_from(
            &settings,
            (10.0, &hub),
            1e-3,
            elsewhere,
            &mut kept,
            &mut cubic,
        )
        .unwrap();
        let at_start = cubic(&start).unwrap();
        calls.set(0);
        let spin = (10.0, &hub);
        let stale = step(
            &settings,
            spin,
            1e-3,
            (start, at_start),
            &mut kept,
            &mut cubic,
        )
        .unwrap();
        let stale_calls = calls.get();
        calls.set(0);
        let fresh = step(
            &settings,
            spin,
            1e-3,
            (start, at_start),
            &mut None,
            &mut cubic,
        )
        .unwrap();
        let fresh_calls = calls.get();
        let (a, b) = (stale.to_vector(), fresh.to_vector());
        let scale = Vector6::new(1.0, 1.0, 1.0, 10.0, 10.0, 10.0);
        let apart = (a - b).component_div(&scale).amax();
        assert!(apart < 1e-12, "{apart}");
        assert!((2..=4).contains(&stale_calls), "{stale_calls} evaluations");
        assert!(fresh_calls >= 12 + 2, "{fresh_calls} evaluations");
    }

    #[test]
    fn a_large_step_stays_bounded_on_a_stiff_blade() {
        // L-stability: a hundred periods in one step damp the disturbance, not amplify it.
        let (settings, mut moments) = linear_blade();
        let start = FlapState {
            flapping: Flapping {
                coning: 0.01,
                cos: 0.01,
                sin: -0.01,
            },
            ..FlapState::default()
        };
        let s = step_from(
            &settings,
            (10.0, &HubRates::default()),
            100.0,
            start,
            &mut None,
            &mut moments,
        )
        .unwrap();
        assert!(
            s.flapping.to_array().iter().all(|b| b.abs() < 1e-3),
            "{s:?}"
        );
    }

    #[test]
    fn moments_that_are_not_finite_fail_the_step() {
        let (settings, _) = linear_blade();
        // Finite at the start, not at the first trial state.
        let at_start = FlapMoments {
            moment: [1.0, 0.0, 0.0],
            shear: [0.0; 3],
        };
        let failed = step(
            &settings,
            (10.0, &HubRates::default()),
            0.01,
            (FlapState::default(), at_start),
            &mut None,
            |_| None,
        );
        assert_eq!(failed, Err(StepFailure::NotFinite));
    }
}
