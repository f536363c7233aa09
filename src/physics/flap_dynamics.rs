//! The flap equations in time (`docs/theory/time.md` eqs. 1–2): a hinged or gimballed rotor's multi-blade state
//! y = (β0, β1c, β1s, β̇0, β̇1c, β̇1s) stepped over dt on the frozen flow.
//!
//! y' = f(y) = (β̇, β̈(β, β̇)), β̈ from [`FlapSettings::accelerations`] with the aerodynamic
//! moments of the rotor evaluated at y (they depend on β̇ through the flap velocity). The step
//! is the two-stage Rosenbrock scheme ROS2 (Verwer et al. 1999) with γ = 1 − 1/√2: second order
//! whatever Jacobian it is given (a W-method), and with the exact one L-stable, so the strong
//! aerodynamic damping of the flap modes (γ_Lock Ω/16) never limits dt. It solves two linear
//! systems and evaluates the rotor once per step, on a central-difference Jacobian of f kept
//! from the rotor's previous steps while it predicts f well. A steady state (f = 0, the
//! harmonic balance of `docs/theory/flapping.md` eq. 4) is a fixed point of the step, whatever dt.

use crate::physics::flap::{FlapMoments, FLAP_LIMIT};
use crate::physics::motion::HubRates;
use crate::rotor::blade::Flapping;
use crate::rotor::{FlapModel, FlapSettings};
use crate::util::math::Real;

/// The scheme's coefficient γ = 1 − 1/√2 (its stability function is then that of the
/// two-stage L-stable SDIRK scheme of Alexander 1977).
const GAMMA: Real = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
/// Step of the Jacobian's central differences [rad] (rates: times Ω).
const PERTURBATION: Real = 1e-5;
/// A kept Jacobian is rebuilt (and the step taken again) once the contraction that simplified
/// Newton iterations on it would show, estimated from its error in f at the second stage
/// ([`rosenbrock`]), passes this: at 0.05 such iterations would need about 8 steps to 1e-13.
const STALE_CONTRACTION: Real = 0.05;
/// Below this scaled move [rad] of the second stage from the start, its error in f is round-off
/// and says nothing about the Jacobian.
const MOVE_FLOOR: Real = 1e-12;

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
    /// Newton's iterations did not converge (an actuator line's blade step).
    NotConverged,
    /// The step's linear system I − γ dt ∂f/∂y was singular.
    Singular,
    /// A flap angle passed [`FLAP_LIMIT`].
    TooLarge,
}

/// The Jacobian ∂f/∂y of a rotor's last step, kept for its next one: the scheme is second
/// order on any Jacobian and stable on a slightly stale one, and a step whose second stage
/// shows it too far off (`docs/theory/time.md` eq. 2a) rebuilds it (12 rotor evaluations
/// saved per step).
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
        let (jacobian, rebuilt) = match stale.take() {
            Some(Jacobian(j)) => (j, false),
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
                (j, true)
            }
        };
        let (end, contraction) = rosenbrock(&mut f, (y0, f0), dt, &jacobian, scale)?;
        // A kept Jacobian too far off: once more with a fresh one.
        if !rebuilt && contraction > STALE_CONTRACTION {
            continue;
        }
        *kept = Some(Jacobian(jacobian));
        return Ok(FlapState::from_vector(&end));
    }
}

/// The two stages of ROS2 from y0 (where f is f0) over `dt` on `jacobian` A:
///
/// (I − γ dt A) k1 = f(y0),  (I − γ dt A) k2 = f(y0 + dt k1) − 2 k1,  y1 = y0 + dt (3 k1 + k2)/2.
///
/// Returns y1 and how far A is off: the contraction γ dt |f(Y) − f0 − A (Y − y0)| / |Y − y0|
/// that simplified Newton iterations on A would show along Y − y0, Y = y0 + dt k1 (norms
/// scaled by `scale`; zero if Y has not moved).
fn rosenbrock(
    f: &mut impl FnMut(&Vector6) -> Result<Vector6, StepFailure>,
    (y0, f0): (Vector6, Vector6),
    dt: Real,
    jacobian: &Matrix6,
    scale: Vector6,
) -> Result<(Vector6, Real), StepFailure> {
    let h = GAMMA * dt;
    let solve = (Matrix6::identity() - jacobian * h)
        .try_inverse()
        .ok_or(StepFailure::Singular)?;
    let k1 = solve * f0;
    let stage = checked(y0 + k1 * dt)?;
    let f_stage = f(&stage)?;
    let k2 = solve * (f_stage - k1 * 2.0);
    let end = checked(y0 + (k1 * 3.0 + k2) * (0.5 * dt))?;
    let moved = (stage - y0).component_div(&scale).amax();
    let off = ((f_stage - f0 - jacobian * (stage - y0)) * h)
        .component_div(&scale)
        .amax();
    let contraction = if moved > MOVE_FLOOR { off / moved } else { 0.0 };
    Ok((end, contraction))
}

/// `y` if it is finite and its flap angles within [`FLAP_LIMIT`].
fn checked(y: Vector6) -> Result<Vector6, StepFailure> {
    if !y.iter().all(|v| v.is_finite()) {
        return Err(StepFailure::NotFinite);
    }
    if y.iter().take(3).any(|b| b.abs() > FLAP_LIMIT) {
        return Err(StepFailure::TooLarge);
    }
    Ok(y)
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

    /// f(y) of a hinged blade at Ω = 10 rad/s on a still hub, with the moments `m` at y.
    fn slope_of(settings: &FlapSettings, y: &Vector6, m: &FlapMoments) -> Vector6 {
        let s = FlapState::from_vector(y);
        let hub = HubRates::default();
        let acc = settings.accelerations((&s.flapping, &s.rates), m, 10.0, &hub);
        Vector6::new(y[3], y[4], y[5], acc[0], acc[1], acc[2])
    }

    /// A blade with a cubic aerodynamic stiffness, so f is not linear, counting its calls.
    fn cubic_blade(
        calls: &std::cell::Cell<usize>,
    ) -> impl FnMut(&FlapState) -> Option<FlapMoments> + '_ {
        move |s: &FlapState| {
            calls.set(calls.get() + 1);
            let b = s.flapping.to_array();
            Some(FlapMoments {
                moment: std::array::from_fn(|k| -10.0 * s.rates[k] - 2e4 * b[k].powi(3)),
                shear: [0.0; 3],
            })
        }
    }

    #[test]
    fn a_step_is_the_rosenbrock_formula_and_costs_one_evaluation_on_a_kept_jacobian() {
        let (settings, _) = linear_blade();
        let hub = HubRates::default();
        let calls = std::cell::Cell::new(0);
        let mut cubic = cubic_blade(&calls);
        let start = FlapState {
            flapping: Flapping::from_array([0.05, 0.02, -0.03]),
            rates: [0.1, -0.2, 0.3],
        };
        let elsewhere = FlapState {
            flapping: Flapping::from_array([0.04, 0.025, -0.02]),
            ..start
        };
        let (spin, dt) = ((10.0, &hub), 1e-3);
        let mut kept = None;
        step_from(&settings, spin, dt, elsewhere, &mut kept, &mut cubic).unwrap();
        let Some(Jacobian(a)) = kept else {
            panic!("no Jacobian kept")
        };
        let at_start = cubic(&start).unwrap();
        // A step of `dt` from `start` on the Jacobian `kept` holds.
        let mut from_start = |dt: Real, kept: &mut Option<Jacobian>| {
            step(&settings, spin, dt, (start, at_start), kept, &mut cubic).unwrap()
        };
        calls.set(0);
        let end = from_start(dt, &mut kept);
        assert_eq!(calls.get(), 1);
        assert_eq!(kept, Some(Jacobian(a)));
        // The same step written out: the stages' linear systems on the kept Jacobian.
        let f = |y: &Vector6, m: &FlapMoments| slope_of(&settings, y, m);
        let y0 = start.to_vector();
        let w = Matrix6::identity() - a * (GAMMA * dt);
        let k1 = w.lu().solve(&f(&y0, &at_start)).unwrap();
        let y = y0 + k1 * dt;
        let k2 = w.lu().solve(
            &(f(
                &y,
                &cubic_blade(&calls)(&FlapState::from_vector(&y)).unwrap(),
            ) - 2.0 * k1),
        );
        let expected = y0 + (1.5 * k1 + 0.5 * k2.unwrap()) * dt;
        let apart = (end.to_vector() - expected).amax();
        assert!(apart < 1e-15, "{apart}");

        // A kept Jacobian far off (zero) at a step long enough for it to matter (γ dt |f'|
        // about 0.2) is rebuilt by central differences (12 calls) and the step taken again:
        // the result is the fresh Jacobian's step. At 1 ms it would serve (about 0.004).
        kept = Some(Jacobian(Matrix6::zeros()));
        calls.set(0);
        let again = from_start(0.05, &mut kept);
        assert_eq!(calls.get(), 1 + 12 + 1);
        let fresh = from_start(0.05, &mut None);
        assert_eq!(again, fresh);
        assert_ne!(kept, Some(Jacobian(Matrix6::zeros())));
    }

    #[test]
    fn a_step_stays_second_order_on_a_wrong_jacobian() {
        // W-method: the scheme is second order whatever its matrix. The linear blade's coning
        // oscillator stepped on 0.7 × its Jacobian, against the closed form of the first test.
        let (settings, mut moments) = linear_blade();
        let hub = HubRates::default();
        let start = FlapState {
            flapping: Flapping {
                coning: 0.01,
                ..Flapping::default()
            },
            ..FlapState::default()
        };
        let mut exact_jacobian = None;
        step_from(
            &settings,
            (10.0, &hub),
            1e-3,
            start,
            &mut exact_jacobian,
            &mut moments,
        )
        .unwrap();
        let Some(Jacobian(j)) = exact_jacobian else {
            panic!("no Jacobian kept")
        };
        let (zeta, k_over_i): (Real, Real) = (10.0 / 4.0, (100.0 * 2.0 + 50.0) / 2.0);
        let wd = (k_over_i - zeta * zeta).sqrt();
        let exact = 0.01 * (-zeta).exp() * (wd.cos() + zeta / wd * wd.sin());
        let scale = Vector6::new(1.0, 1.0, 1.0, 10.0, 10.0, 10.0);
        let mut error = |wrong: Real, steps: usize| {
            let dt = 1.0 / steps as Real;
            let mut y = start.to_vector();
            let mut f = |y: &Vector6| {
                let m = moments(&FlapState::from_vector(y)).unwrap();
                Ok(slope_of(&settings, y, &m))
            };
            for _ in 0..steps {
                let f0 = f(&y).unwrap();
                y = rosenbrock(&mut f, (y, f0), dt, &(j * wrong), scale)
                    .unwrap()
                    .0;
            }
            (y[0] - exact).abs()
        };
        for wrong in [1.0, 0.7] {
            let (coarse, fine) = (error(wrong, 50), error(wrong, 100));
            let order = (coarse / fine).log2();
            assert!(
                (1.9..2.2).contains(&order),
                "{wrong}: order {order}: {coarse} {fine}"
            );
        }
        // And the wrong Jacobian shows: the contraction estimate is 0 on the exact one (f is
        // linear) and about γ dt |0.3 f'| on the wrong one, past the limit at dt = 0.1.
        let mut f = |y: &Vector6| {
            let m = moments(&FlapState::from_vector(y)).unwrap();
            Ok(slope_of(&settings, y, &m))
        };
        let y0 = start.to_vector();
        let f0 = f(&y0).unwrap();
        let (_, exact_off) = rosenbrock(&mut f, (y0, f0), 0.1, &j, scale).unwrap();
        let (_, wrong_off) = rosenbrock(&mut f, (y0, f0), 0.1, &(j * 0.7), scale).unwrap();
        assert!(exact_off < 1e-9, "{exact_off}");
        assert!(wrong_off > STALE_CONTRACTION, "{wrong_off}");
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
