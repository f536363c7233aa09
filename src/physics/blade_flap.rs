//! Each blade's flapping on an actuator line in time (`docs/theory/actuator-line.md`): a
//! hinged blade's own angle and rate, or a gimbal's tilt, stepped over dt by the implicit
//! midpoint rule, y_n+1 = y_n + dt f(y_n+½) with y_n+½ = (y_n + y_n+1)/2: second order,
//! A-stable, and its one evaluation point is the middle of the step, where the line places
//! its forces, so the forces spread into the flow are those that drive the blades.
//!
//! The midpoint state is found by Newton's iterations on a Jacobian of f taken by central
//! differences at the predictor y_n + ½dt f(y_n), to 1e-13 (angles in rad, rates over Ω).

use crate::physics::flap::FLAP_LIMIT;
use crate::physics::flap_dynamics::StepFailure;
use crate::rotor::blade::Flapping;
use crate::util::math::Real;

/// A Newton iterate whose estimated error ([`error_left`]; angles [rad], rates over Ω) is
/// below this ends a blade step.
const TOLERANCE: Real = 1e-13;
/// Most Newton iterations per blade step.
const ITERATIONS: usize = 50;

/// Step of the Jacobian's central differences [rad] (rates: times Ω).
const PERTURBATION: Real = 1e-6;

/// One blade's flap angle and rate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BladeFlap {
    /// β \[rad].
    pub angle: Real,
    /// β̇ [rad/s].
    pub rate: Real,
}

impl BladeFlap {
    /// The blade at azimuth (`cos_psi`, `sin_psi`) of a rotor flapping as `flapping` with the
    /// multi-blade rates `rates` [rad/s] at speed `omega` [rad/s]:
    /// β = β0 + β1c cos ψ + β1s sin ψ, β̇ = β̇0 + (β̇1c + Ωβ1s) cos ψ + (β̇1s − Ωβ1c) sin ψ.
    pub fn of(
        flapping: &Flapping,
        rates: &[Real; 3],
        (cos_psi, sin_psi): (Real, Real),
        omega: Real,
    ) -> Self {
        BladeFlap {
            angle: flapping.at(cos_psi, sin_psi),
            rate: rates[0]
                + (rates[1] + omega * flapping.sin) * cos_psi
                + (rates[2] - omega * flapping.cos) * sin_psi,
        }
    }
}

/// The multi-blade coordinates (β0, β1c, β1s and their rates [rad/s]) of `blades` at the
/// azimuths `azimuth(k)` = (cos ψ_k, sin ψ_k) of a rotor at speed `omega` [rad/s]: exact
/// for three or more evenly spaced blades (β0 the mean, β1c and β1s twice the mean of
/// β cos ψ and β sin ψ); for two blades the least-squares solution of least size (the
/// teetering mode along the blades' azimuth), for one its coning.
pub fn multi_blade(
    blades: impl ExactSizeIterator<Item = BladeFlap>,
    azimuth: impl Fn(usize) -> (Real, Real),
    omega: Real,
) -> (Flapping, [Real; 3]) {
    let n = blades.len() as Real;
    let cyclic = match blades.len() {
        0 | 1 => 0.0,
        2 => 1.0 / n,
        _ => 2.0 / n,
    };
    let (mut angle, mut rate) = ([0.0; 3], [0.0; 3]);
    for (k, b) in blades.enumerate() {
        let (cos, sin) = azimuth(k);
        let weights = [1.0 / n, cyclic * cos, cyclic * sin];
        for i in 0..3 {
            angle[i] += b.angle * weights[i];
            rate[i] += b.rate * weights[i];
        }
    }
    let flapping = Flapping::from_array(angle);
    let rates = [
        rate[0],
        rate[1] - omega * flapping.sin,
        rate[2] + omega * flapping.cos,
    ];
    (flapping, rates)
}

type Vector<const N: usize> = nalgebra::SVector<Real, N>;
type Matrix<const N: usize> = nalgebra::SMatrix<Real, N, N>;

/// The implicit midpoint step of y' = f(y) over `dt` \[s] from `start`: returns the
/// midpoint state y_n+½ (the end is 2y_n+½ − y_n). `scale` holds each entry's size for the
/// convergence test and the differences (1 for angles, Ω for rates); the first half of y
/// are angles, which may not pass [`FLAP_LIMIT`].
pub fn midpoint<const N: usize>(
    start: Vector<N>,
    dt: Real,
    scale: Vector<N>,
    mut f: impl FnMut(&Vector<N>) -> Option<Vector<N>>,
) -> Result<Vector<N>, StepFailure> {
    let mut f = |y: &Vector<N>| f(y).ok_or(StepFailure::NotFinite);
    let h = 0.5 * dt;
    let mut y = start + f(&start)? * h;
    // G(y) = y − y_n − h f(y) = 0, with G' = I − h f'.
    let mut jacobian = Matrix::<N>::zeros();
    for k in 0..N {
        let delta = PERTURBATION * scale[k];
        let (mut up, mut down) = (y, y);
        up[k] += delta;
        down[k] -= delta;
        jacobian.set_column(k, &((f(&up)? - f(&down)?) / (2.0 * delta)));
    }
    let newton = (Matrix::<N>::identity() - jacobian * h)
        .try_inverse()
        .ok_or(StepFailure::NotConverged)?;
    let mut previous = None;
    for _ in 0..ITERATIONS {
        let correction = newton * (start + f(&y)? * h - y);
        y += correction;
        if !y.iter().all(|v| v.is_finite()) {
            return Err(StepFailure::NotFinite);
        }
        if y.iter().take(N / 2).any(|b| b.abs() > FLAP_LIMIT) {
            return Err(StepFailure::TooLarge);
        }
        let size = correction.component_div(&scale).amax();
        if error_left(size, previous) < TOLERANCE {
            return Ok(y);
        }
        previous = Some(size);
    }
    Err(StepFailure::NotConverged)
}

/// The error left in a Newton iterate after a correction of scaled size `size`, the previous
/// one `previous` (none on the first): the correction itself on the first iteration, then
/// θ/(1 − θ) × `size` with θ = `size`/`previous` the observed contraction (Hairer & Wanner
/// 1996, IV.8); infinite while the iteration does not contract.
fn error_left(size: Real, previous: Option<Real>) -> Real {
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

    #[test]
    fn the_error_left_follows_the_observed_contraction() {
        assert_eq!(error_left(1e-6, None), 1e-6);
        let left = error_left(1e-9, Some(1e-6));
        assert!((left - 1e-12 / 0.999).abs() < 1e-24, "{left}");
        assert_eq!(error_left(2e-6, Some(1e-6)), Real::INFINITY);
    }

    #[test]
    fn multi_blade_coordinates_go_to_the_blades_and_back() {
        let flapping = Flapping {
            coning: 0.05,
            cos: -0.02,
            sin: 0.01,
        };
        let (rates, omega) = ([0.1, -0.4, 0.3], 25.0);
        for blades in [3usize, 4, 5] {
            let azimuth = |k: usize| {
                let psi = 1.1 + std::f64::consts::TAU * k as Real / blades as Real;
                (psi.cos(), psi.sin())
            };
            let each: Vec<_> = (0..blades)
                .map(|k| BladeFlap::of(&flapping, &rates, azimuth(k), omega))
                .collect();
            let (back, back_rates) = multi_blade(each.into_iter(), azimuth, omega);
            for (a, b) in back.to_array().iter().zip(flapping.to_array()) {
                assert!((a - b).abs() < 1e-15, "{blades} blades: {a} vs {b}");
            }
            for (a, b) in back_rates.iter().zip(rates) {
                assert!((a - b).abs() < 1e-13, "{blades} blades: {a} vs {b}");
            }
        }
        // Two blades: the coning and the teetering angle along blade 0.
        let two = [
            BladeFlap {
                angle: 0.07,
                rate: 0.0,
            },
            BladeFlap {
                angle: 0.03,
                rate: 0.0,
            },
        ];
        let (f, _) = multi_blade(two.into_iter(), |k| (1.0 - 2.0 * k as Real, 0.0), 0.0);
        assert!((f.coning - 0.05).abs() < 1e-15 && (f.cos - 0.02).abs() < 1e-15);
    }

    #[test]
    fn the_midpoint_rule_is_second_order_and_keeps_an_oscillator_s_energy() {
        // β'' = −ω²β: the midpoint rule conserves ½(β'² + ω²β²) exactly and errs in the
        // phase by ω³t dt²/24.
        let omega: Real = 10.0;
        let f = |y: &Vector<2>| Some(Vector::<2>::new(y[1], -omega * omega * y[0]));
        let scale = Vector::<2>::new(1.0, omega);
        let run = |steps: usize| {
            let dt = 1.0 / steps as Real;
            let mut y = Vector::<2>::new(0.01, 0.0);
            for _ in 0..steps {
                let middle = midpoint(y, dt, scale, f).unwrap();
                y = middle * 2.0 - y;
            }
            y
        };
        let exact = 0.01 * omega.cos();
        let (coarse, fine) = (run(100), run(200));
        let energy = 0.5 * (fine[1].powi(2) + omega * omega * fine[0].powi(2));
        assert!(
            (energy - 0.5 * omega * omega * 1e-4).abs() < 1e-15,
            "{energy}"
        );
        let order = ((coarse[0] - exact) / (fine[0] - exact)).abs().log2();
        assert!((1.95..2.05).contains(&order), "order {order}");
    }
}
