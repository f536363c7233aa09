//! An actuator line's evaluation in one `compute_sources` call (`docs/theory/actuator-line.md`):
//! its blades at the azimuth of the step's middle t_n+½, each element's kernel sums over this
//! rank's cells ([`gather`]: Σw of the force kernel, and Σw·u, Σw·ρ, Σw of the velocity
//! reading's, summed across the ranks by the caller), then each element's blade-element
//! force from the velocity it reads and its spreading
//! over the same cells with the weights normalised by the global Σw ([`evaluate`]): the cell
//! forces of all ranks add up to the element forces exactly.

use super::evaluation::{Flow, Summary};
use super::runtime::{LastEvaluation, RotorRuntime};
use crate::disk::line::KERNEL_REACH;
use crate::disk::Disk;
use crate::geometry::frames::DiskFrame;
use crate::physics::actuator_line::{
    add_to_blade, blade_azimuth, correction_velocities, element, element_position, BladeKernel,
    BladeLoads, CellSpan,
};
use crate::physics::blade_element::cell_source;
use crate::physics::blade_flap::{self, BladeFlap};
use crate::physics::flap::FlapMoments;
use crate::physics::flap_dynamics::StepFailure;
use crate::physics::loads::{self, LoadsAt, PartialSums, RotorLoads};
use crate::physics::motion::{Controls, HubRates, Rates};
use crate::physics::record::DiskRecord;
use crate::rotor::Rotor;
use crate::rotor::{FlapModel, Flapping, Fluid};
use crate::util::error::{Error, Result};
use crate::util::math::{vector_at, Real, Vector3};
use rayon::prelude::*;

type Vector2 = nalgebra::Vector2<Real>;
type Vector4 = nalgebra::Vector4<Real>;

/// Kernel sums per element: the force kernel's Σw, then the velocity reading's Σw·u (3),
/// Σw·ρ and Σw.
pub(super) const SUMS: usize = 6;

/// The velocity reading's Gaussian is cut at this many widths from the element.
const READING_REACH: Real = 6.0;

/// The number of elements of `rotor`'s line (all blades).
pub(super) fn element_count(rotor: &Rotor) -> usize {
    rotor
        .line()
        .map_or(0, |l| l.points * rotor.blades() as usize)
}

/// Places `rotor`'s elements with blade 0 at `psi` \[rad] (the step's middle) and each
/// blade flapped as `last.blade_controls` say into `last`'s element buffers, finds the cells
/// of `disk` (this rank's) each blade's kernels reach with their weights ([`CellSpan`]), and
/// writes each element's kernel sums over them into `sums` ([`SUMS`] per element), the blades
/// in parallel on `pool`. Returns the first of the disk's cells with a bad velocity or
/// density.
pub(super) fn gather<D: Fn(usize) -> Real + Sync>(
    pool: &rayon::ThreadPool,
    (rotor, disk): (&Rotor, &Disk),
    flow: &Flow<'_, D>,
    psi: Real,
    last: &mut LastEvaluation,
    sums: &mut [Real],
) -> Option<usize> {
    let (line, frame) = (rotor.line().expect("a line"), disk.frame());
    let cells = disk.line().expect("a line rotor's disk has its line cells");
    let span = (rotor.blade.root_radius, rotor.tip_radius());
    let (points, blades) = (line.points, rotor.blades() as usize);
    let count = points * blades;
    last.elements.resize(count, Default::default());
    last.element_forces.resize(count, Vector3::zeros());
    // The forces of the cells this buffer's last spreading wrote go back to zero: the other
    // cells in reach are zero already.
    for &c in &last.touched {
        last.forces[c as usize] = Vector3::zeros();
        last.marked[c as usize] = false;
    }
    last.touched.clear();
    last.element_cells.clear();
    last.positions.clear();
    last.kernels.clear();
    let (epsilon, reading) = (cells.epsilon(), cells.velocity_width());
    let reach = KERNEL_REACH * epsilon;
    for k in 0..blades {
        let azimuth = blade_azimuth(psi, k, rotor.blades());
        let controls = &last.blade_controls[k];
        for j in 0..points {
            let el = element(rotor, frame, line.element(j, span), azimuth, line.tip_loss);
            last.positions
                .push(element_position(rotor, frame, &el, controls));
            last.element_cells.push(el);
        }
        // The blade is straight: element j at x_0 + jΔ.
        let el = &last.element_cells[k * points];
        let beta = controls.flapping.at(el.cos_psi, el.sin_psi);
        let delta = (el.radial + frame.normal * beta.sin()) * line.element(0, span).1;
        let force = BladeKernel::new(&delta, points, epsilon, reach);
        // The velocity reading's own reach where it is narrower than the force kernel: its
        // weight falls below 2.4e-16 there.
        let read = (reading < epsilon).then(|| {
            BladeKernel::new(
                &delta,
                points,
                reading,
                (READING_REACH * reading).min(reach),
            )
        });
        last.kernels.push((delta, force, read));
    }
    last.spans.resize_with(blades, Vec::new);
    let (positions, kernels) = (&last.positions, &last.kernels);
    let blade = |k: usize, spans: &mut Vec<CellSpan>, out: &mut [Real]| {
        let x0 = positions[k * points];
        let (delta, force, read) = &kernels[k];
        let end = x0 + delta * (points - 1) as Real;
        out.fill(0.0);
        spans.clear();
        let mut bad = None;
        cells.for_each_near_segment((&x0, &end), |c, x| {
            let d = x - x0;
            let (a, b) = (d.norm_squared(), d.dot(delta));
            let Some(span) = force.span(a, b) else {
                return;
            };
            let at = flow.layout.index(&disk.cells()[c]);
            let (u, rho) = (vector_at(flow.velocity, at), (flow.density)(at));
            if !(u.iter().all(|v| v.is_finite()) && rho.is_finite() && rho > 0.0) {
                bad = Some(bad.map_or(c, |b: usize| b.min(c)));
                return;
            }
            spans.push(CellSpan {
                cell: c as u32,
                first: span.0 as u16,
                count: span.1 as u16,
                weight: span.2,
                ratio: span.3,
            });
            let add_reading = |s: &mut [Real], w: Real| {
                for i in 0..3 {
                    s[1 + i] += w * u[i];
                }
                s[4] += w * rho;
                s[5] += w;
            };
            force.for_each_weight(span, |j, w| {
                let s = &mut out[SUMS * j..SUMS * (j + 1)];
                s[0] += w;
                if read.is_none() {
                    add_reading(s, w);
                }
            });
            if let Some(read) = read {
                if let Some(span) = read.span(a, b) {
                    read.for_each_weight(span, |j, w| {
                        add_reading(&mut out[SUMS * j..SUMS * (j + 1)], w)
                    });
                }
            }
        });
        bad
    };
    pool.install(|| {
        (last.spans.par_iter_mut())
            .zip(sums[..SUMS * count].par_chunks_mut(SUMS * points))
            .enumerate()
            .map(|(k, (spans, out))| blade(k, spans, out))
            .reduce(|| None, |a, b| a.into_iter().chain(b).min())
    })
}

/// Reads each of `rotor`'s elements' velocity and density (placed by [`gather`]) from their
/// global kernel `sums` into `last.element_flows`. An element whose kernel touches no cell
/// anywhere is an error.
pub(super) fn read_flows(
    rotor: &Rotor,
    disk: &Disk,
    last: &mut LastEvaluation,
    sums: &[Real],
) -> Result<()> {
    let cells = disk.line().expect("a line rotor's disk has its line cells");
    last.element_flows.clear();
    for e in 0..element_count(rotor) {
        let s = &sums[SUMS * e..SUMS * (e + 1)];
        if s[0] <= 0.0 || s[5] <= 0.0 || s[0].is_nan() {
            let blade = e / rotor.line().expect("a line").points;
            return Err(Error::input(format!(
                "rotor \"{}\": the actuator-line element of blade {blade} at r = {:.4} m (position {:?}) touches no cell centre within 3ε = {:.4} m: it lies outside the mesh, or the kernel is narrower than the cells; raise line.epsilon to at least the cell size there",
                rotor.name(),
                last.element_cells[e].r,
                last.positions[e].coords.as_slice(),
                KERNEL_REACH * cells.epsilon()
            )));
        }
        last.element_flows
            .push((Vector3::new(s[1], s[2], s[3]) / s[5], s[4] / s[5]));
    }
    Ok(())
}

/// Evaluates `rotor`'s elements (placed by [`gather`], their flows read by [`read_flows`],
/// each blade at its `last.blade_controls`) into `last`: the element records and blade root
/// loads, the forces on this rank's cells of `disk` (the fluid receives the opposite), and
/// the rotor's load sums (the same on every rank). The force kernel's weights are normalised
/// by the global Σw in `sums`.
pub(super) fn evaluate<D: Fn(usize) -> Real + Sync>(
    (rotor, disk): (&Rotor, &Disk),
    flow: &Flow<'_, D>,
    last: &mut LastEvaluation,
    sums: &[Real],
) -> Result<Summary> {
    let line = rotor.line().expect("a line");
    let normal = disk.frame().normal;
    let hinge = rotor.flap.hinge_offset;
    let flap_sums = rotor.flap_settings().is_computed().then_some(hinge);
    last.blades.clear();
    let mut summary = Summary::default();
    for k in 0..rotor.blades() as usize {
        let mut blade = BladeLoads::default();
        let controls = last.blade_controls[k];
        for e in k * line.points..(k + 1) * line.points {
            let el = last.element_cells[e];
            let (u, rho) = last.element_flows[e];
            let result = cell_source::<false, false>(
                rotor, normal, flow.fluid, &controls, &el, u, rho, false,
            );
            if !result.force.iter().all(|v| v.is_finite()) {
                return Err(Error::input(format!(
                    "rotor \"{}\": the force of the actuator-line element of blade {k} at r = {:.4} m is not finite (velocity {:?}); nothing was written",
                    rotor.name(),
                    el.r,
                    u.as_slice()
                )));
            }
            let (dt, dq) = (result.record.dt, result.record.dq);
            summary.sums.add_cell(
                &el,
                &result.force,
                (dt, dq),
                flap_sums,
                (rho, -u.dot(&normal)),
            );
            summary.clamps.record(result.clamped);
            add_to_blade(&mut blade, &el, (dt, dq), &normal, &result.force, hinge);
            last.element_forces[e] = result.force;
            // Records name the element (blade by blade, root to tip), not a host cell.
            last.elements[e] = DiskRecord {
                cell: e,
                ..result.record
            };
        }
        last.blades.push(blade);
    }
    // Each element's force over the cells its kernel touches on this rank, normalised by its
    // global Σw.
    let points = line.points;
    last.scaled_forces.clear();
    let scaled = (last.element_forces.iter().enumerate()).map(|(e, f)| f / sums[SUMS * e]);
    last.scaled_forces.extend(scaled);
    for (k, spans) in last.spans.iter().enumerate() {
        let (_, kernel, _) = &last.kernels[k];
        let forces = &last.scaled_forces[k * points..(k + 1) * points];
        for s in spans {
            let mut force = Vector3::zeros();
            let span = (s.first as usize, s.count as usize, s.weight, s.ratio);
            kernel.for_each_weight(span, |j, w| force += forces[j] * w);
            let c = s.cell as usize;
            if !last.marked[c] {
                last.marked[c] = true;
                last.touched.push(s.cell);
            }
            last.forces[c] += force;
        }
    }
    Ok(summary)
}

/// Sets each blade's controls for the placement of its elements at the middle of a step of
/// `dt` \[s] from blade 0's azimuth `psi` \[rad]: the rotor's own; with a gimbal its tilt
/// predicted half a step ahead; with hinged blades each blade's own angle so predicted as
/// its coning (the blades start from the rotor's multi-blade flapping on their first step).
pub(super) fn place_blades(
    rotor: &Rotor,
    runtime: &mut RotorRuntime,
    psi: Real,
    dt: Real,
    last: &mut LastEvaluation,
) {
    let controls = runtime.controls;
    let blades = rotor.blades() as usize;
    last.blade_controls.clear();
    match rotor.flap_settings().model {
        FlapModel::Prescribed => last.blade_controls.resize(blades, controls),
        FlapModel::Gimbal => {
            let [_, c, s] = controls.rates.flap;
            let tilt = Controls {
                flapping: Flapping {
                    cos: controls.flapping.cos + 0.5 * dt * c,
                    sin: controls.flapping.sin + 0.5 * dt * s,
                    ..controls.flapping
                },
                ..controls
            };
            last.blade_controls.resize(blades, tilt);
        }
        FlapModel::Hinged => {
            if runtime.blade_flaps.len() != blades {
                runtime.blade_flaps = (0..blades)
                    .map(|k| {
                        let at = blade_azimuth(psi, k, rotor.blades()).sin_cos();
                        let (f, r) = (&controls.flapping, &controls.rates.flap);
                        BladeFlap::of(f, r, (at.1, at.0), controls.speed)
                    })
                    .collect();
            }
            last.blade_controls
                .extend(runtime.blade_flaps.iter().map(|b| {
                    let ahead = BladeFlap {
                        angle: b.angle + 0.5 * dt * b.rate,
                        ..*b
                    };
                    blade_controls(&controls, ahead)
                }));
        }
    }
}

/// The controls a blade flapping as `blade` is evaluated at: the rotor's `controls` with the
/// blade's own angle and rate as coning and coning rate (no cyclic flapping).
fn blade_controls(controls: &Controls, blade: BladeFlap) -> Controls {
    Controls {
        flapping: Flapping {
            coning: blade.angle,
            cos: 0.0,
            sin: 0.0,
        },
        rates: Rates {
            flap: [blade.rate, 0.0, 0.0],
            ..controls.rates
        },
        ..*controls
    }
}

/// One blade's aerodynamic moment about the flap hinge [N·m] with its elements `e` evaluated
/// at `controls` on the flows they read.
fn blade_moment(
    rotor: &Rotor,
    (normal, fluid): (Vector3, &Fluid),
    controls: &Controls,
    last: &LastEvaluation,
    elements: std::ops::Range<usize>,
) -> Real {
    let hinge = rotor.flap.hinge_offset;
    let mut moment = 0.0;
    for e in elements {
        let el = &last.element_cells[e];
        let (u, rho) = last.element_flows[e];
        let result = cell_source::<false, false>(rotor, normal, fluid, controls, el, u, rho, false);
        moment += (el.r - hinge) * result.record.dt * el.share;
    }
    moment
}

/// Steps `rotor`'s computed flapping (hinged: each blade; gimbal: the tilt) over `dt` \[s]
/// by the implicit midpoint rule on the flows its elements read (`docs/theory/actuator-line.md`),
/// blade 0 at `psi` \[rad] in the middle of the step: `last.blade_controls` get the blades at
/// the middle (where the forces are evaluated), `last.line_flapping` its multi-blade
/// coordinates, and `runtime` the state at the end. Nothing for prescribed flapping.
pub(super) fn step_flapping(
    (rotor, frame, fluid): (&Rotor, &DiskFrame, &Fluid),
    runtime: &mut RotorRuntime,
    psi: Real,
    dt: Real,
    last: &mut LastEvaluation,
) -> std::result::Result<(), StepFailure> {
    let flap = rotor.flap_settings();
    let (controls, omega) = (runtime.controls, runtime.controls.speed);
    let hub = HubRates::of(&controls.rates, frame);
    let (points, blades) = (
        rotor.line().expect("a line").points,
        rotor.blades() as usize,
    );
    let elements = |k: usize| k * points..(k + 1) * points;
    let azimuth = |k: usize, psi: Real| {
        let (sin, cos) = blade_azimuth(psi, k, rotor.blades()).sin_cos();
        (cos, sin)
    };
    let aero = (frame.normal, fluid);
    let end_psi = psi + 0.5 * dt * omega;
    last.line_flapping = None;
    match flap.model {
        FlapModel::Prescribed => return Ok(()),
        FlapModel::Hinged => {
            let scale = Vector2::new(1.0, omega);
            for k in 0..blades {
                let start = runtime.blade_flaps[k];
                let at = azimuth(k, psi);
                let f = |y: &Vector2| {
                    let blade = BladeFlap {
                        angle: y[0],
                        rate: y[1],
                    };
                    let c = blade_controls(&controls, blade);
                    let m = blade_moment(rotor, aero, &c, last, elements(k));
                    let a = flap.blade_acceleration(y[0], at, m, omega, &hub);
                    a.is_finite().then(|| Vector2::new(y[1], a))
                };
                let y0 = Vector2::new(start.angle, start.rate);
                let middle = blade_flap::midpoint(y0, dt, scale, f)?;
                let end = middle * 2.0 - y0;
                last.blade_controls[k] = blade_controls(
                    &controls,
                    BladeFlap {
                        angle: middle[0],
                        rate: middle[1],
                    },
                );
                runtime.blade_flaps[k] = BladeFlap {
                    angle: end[0],
                    rate: end[1],
                };
            }
            let middle = (last.blade_controls.iter()).map(|c| BladeFlap {
                angle: c.flapping.coning,
                rate: c.rates.flap[0],
            });
            last.line_flapping = Some(blade_flap::multi_blade(middle, |k| azimuth(k, psi), omega));
            let end = runtime.blade_flaps.iter().copied();
            let (flapping, rates) = blade_flap::multi_blade(end, |k| azimuth(k, end_psi), omega);
            runtime.controls.flapping = flapping;
            runtime.controls.rates.flap = rates;
        }
        FlapModel::Gimbal => {
            let tilt = |y: &Vector4| {
                let flapping = Flapping {
                    cos: y[0],
                    sin: y[1],
                    ..controls.flapping
                };
                (flapping, [0.0, y[2], y[3]])
            };
            let scale = Vector4::new(1.0, 1.0, omega, omega);
            let f = |y: &Vector4| {
                let (flapping, rates) = tilt(y);
                let mut m = FlapMoments::default();
                let n = blades as Real;
                for k in 0..blades {
                    let (cos, sin) = azimuth(k, psi);
                    let c = blade_controls(
                        &controls,
                        BladeFlap::of(&flapping, &rates, (cos, sin), omega),
                    );
                    let moment = blade_moment(rotor, aero, &c, last, elements(k));
                    m.moment[1] += 2.0 * moment * cos / n;
                    m.moment[2] += 2.0 * moment * sin / n;
                }
                let a = flap.accelerations((&flapping, &rates), &m, omega, &hub);
                let f = Vector4::new(y[2], y[3], a[1], a[2]);
                f.iter().all(|v| v.is_finite()).then_some(f)
            };
            let [_, c, s] = controls.rates.flap;
            let y0 = Vector4::new(controls.flapping.cos, controls.flapping.sin, c, s);
            let middle = blade_flap::midpoint(y0, dt, scale, f)?;
            let (flapping, rates) = tilt(&middle);
            let at_middle = Controls {
                flapping,
                rates: Rates {
                    flap: rates,
                    ..controls.rates
                },
                ..controls
            };
            last.blade_controls.fill(at_middle);
            last.line_flapping = Some((flapping, rates));
            let (flapping, rates) = tilt(&(middle * 2.0 - y0));
            runtime.controls.flapping = flapping;
            runtime.controls.rates.flap = rates;
        }
    }
    Ok(())
}

/// The loads of `rotor`'s line (its disk at `frame`) with its elements evaluated again on the
/// flows they read this step, each blade as `last.blade_controls` say but with the pitch and
/// speed of `controls` and its flapping moved by `controls`' less `flown` (a trim
/// controller's trial: a multi-blade change Δβ moves blade k by Δβ(ψ_k) and its rate by
/// Ω dΔβ/dψ), at the step's middle; `reference` the reference density if the host passed none.
pub(super) fn loads_at(
    (rotor, frame, fluid): (&Rotor, &DiskFrame, &Fluid),
    (controls, flown): (&Controls, &Flapping),
    last: &LastEvaluation,
    reference: Option<Real>,
) -> RotorLoads {
    let points = rotor.line().expect("a line").points;
    let normal = frame.normal;
    let flap_sums = rotor
        .flap_settings()
        .is_computed()
        .then_some(rotor.flap.hinge_offset);
    let moved = controls.flapping - *flown;
    let own_blades = rotor.flap_settings().model == FlapModel::Hinged;
    let mut sums = PartialSums::default();
    for (k, blade) in last.blade_controls.iter().enumerate() {
        let mut c = Controls {
            pitch: controls.pitch,
            speed: controls.speed,
            ..*blade
        };
        let root = &last.element_cells[k * points];
        if own_blades {
            let (cos, sin) = (root.cos_psi, root.sin_psi);
            c.flapping.coning += moved.at(cos, sin);
            c.rates.flap[0] += controls.speed * moved.slope(cos, sin);
        } else {
            c.flapping = blade.flapping + moved;
        }
        for e in k * points..(k + 1) * points {
            let (el, (u, rho)) = (&last.element_cells[e], last.element_flows[e]);
            let result = cell_source::<false, false>(rotor, normal, fluid, &c, el, u, rho, false);
            let (dt, dq) = (result.record.dt, result.record.dq);
            sums.add_cell(
                el,
                &result.force,
                (dt, dq),
                flap_sums,
                (rho, -u.dot(&normal)),
            );
        }
    }
    let (middle, flap) = last.line_flapping.unwrap_or((*flown, controls.rates.flap));
    let flapping = middle + moved;
    let at = LoadsAt {
        flapping: &flapping,
        rates: &Rates {
            flap,
            ..controls.rates
        },
        speed: controls.speed,
        advance_speed: None,
        in_time: true,
    };
    loads::finish(rotor, frame, &at, &sums, reference)
}

/// Adds `runtime`'s filtered lifting-line correction (`docs/theory/actuator-line.md`) to the
/// velocities `rotor`'s elements read this step. Nothing without the correction or before
/// its first step.
pub(super) fn apply_correction(runtime: &RotorRuntime, last: &mut LastEvaluation) {
    for ((u, _), du) in last.element_flows.iter_mut().zip(&runtime.line_correction) {
        *u += du;
    }
}

/// The filtered lifting-line correction of `rotor`'s elements for the next step (on `disk`),
/// from this step's element loads in `last`, relaxed into `runtime`'s by the line's
/// relaxation f: du ← du + f (du_step − du). Each element's bound circulation is
/// Γ = L′/(ρW) along its lift, L′ = dT′ cos φ + dQ′ sin φ, W the speed it meets. Nothing
/// without the correction.
pub(super) fn update_correction(
    (rotor, disk, fluid): (&Rotor, &Disk, &Fluid),
    runtime: &mut RotorRuntime,
    last: &mut LastEvaluation,
) {
    let line = rotor.line().expect("a line");
    let Some(relaxation) = line.correction else {
        return;
    };
    let (points, count) = (line.points, element_count(rotor));
    let frame = disk.frame();
    let epsilon = disk
        .line()
        .expect("a line rotor's disk has its line cells")
        .epsilon();
    runtime.line_correction.resize(count, Vector3::zeros());
    let span = line
        .element(0, (rotor.blade.root_radius, rotor.tip_radius()))
        .1;
    for k in 0..rotor.blades() as usize {
        let elements = k * points..(k + 1) * points;
        let controls = &last.blade_controls[k];
        last.stations.clear();
        last.chords.clear();
        last.circulation.clear();
        for e in elements.clone() {
            let (el, record) = (&last.element_cells[e], &last.elements[e]);
            let beta = controls.flapping.at(el.cos_psi, el.sin_psi);
            let blade_normal = frame.normal * beta.cos() - el.radial * beta.sin();
            let (sin_phi, cos_phi) = record.phi.sin_cos();
            let lift = record.dt * cos_phi + record.dq * sin_phi;
            let speed = record.mach * fluid.speed_of_sound;
            let rho = last.element_flows[e].1;
            let gamma = if speed > 0.0 {
                lift / (rho * speed)
            } else {
                0.0
            };
            let direction = blade_normal * cos_phi - el.tangential * sin_phi;
            last.stations.push(el.r);
            last.chords.push(el.chord);
            last.circulation.push(direction * gamma);
        }
        last.induction.resize(points, Vector3::zeros());
        correction_velocities(
            (&last.stations, span),
            &last.circulation,
            (epsilon, &last.chords),
            &mut last.induction,
        );
        for (du, step) in runtime.line_correction[elements]
            .iter_mut()
            .zip(&last.induction)
        {
            *du += (step - *du) * relaxation;
        }
    }
}
