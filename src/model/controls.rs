//! What a host changes between calls: a rotor's pitch, flapping, advance speed, trim
//! controller and body rates, and time.

use super::{Clock, Model};
use crate::physics::flap::FLAP_LIMIT;
use crate::physics::motion::HubRates;
use crate::physics::trim::Trim;
use crate::rotor::{FlapModel, Flapping, Pitch, Rotor, TorqueLaw};
use crate::util::error::{Error, Result};
use crate::util::math::{Real, Vector3};

impl Model {
    /// Sets rotor `index`'s blade pitch (collective, cyclic \[rad], finite); the next
    /// `compute_sources` evaluates it there (a trimming rotor's controller goes on from it).
    pub fn set_rotor_pitch(&mut self, index: usize, pitch: Pitch) -> Result<()> {
        self.check_rotor("set_rotor_pitch", index)?;
        let angles = [pitch.collective, pitch.cyclic_cos, pitch.cyclic_sin];
        if !angles.iter().all(|a| a.is_finite()) {
            return Err(Error::input(format!(
                "collective, cosine and sine cyclic {angles:?} rad must be finite"
            ))
            .in_call("set_rotor_pitch"));
        }
        self.runtimes[index].controls.pitch = pitch;
        Ok(())
    }

    /// Sets rotor `index`'s rotor speed `rpm` [rev/min] (finite, > 0); the next
    /// `compute_sources` evaluates it there (an rpm trim goes on from it). The coefficients
    /// then count on the new tip speed ΩR.
    pub fn set_rotor_speed(&mut self, index: usize, rpm: Real) -> Result<()> {
        self.check_rotor("set_rotor_speed", index)?;
        if !(rpm.is_finite() && rpm > 0.0) {
            return Err(Error::input(format!(
                "the rotor speed must be a positive number of rev/min, got {rpm}"
            ))
            .in_call("set_rotor_speed"));
        }
        self.set_rotor_omega(index, rpm * std::f64::consts::TAU / 60.0);
        Ok(())
    }

    /// Sets rotor `index`'s (checked) rotor speed `omega` [rad/s] exactly.
    pub(crate) fn set_rotor_omega(&mut self, index: usize, omega: Real) {
        self.runtimes[index].controls.speed = omega;
    }

    /// Sets the shaft torque `torque` [N·m] (finite; positive: taken from the rotor, as a
    /// generator's) that rotor `index`'s drive takes from the next time step on: for a drive
    /// whose torque is the host's (`"drive": {"torque": "host"}`).
    pub fn set_rotor_drive_torque(&mut self, index: usize, torque: Real) -> Result<()> {
        self.check_rotor("set_rotor_drive_torque", index)?;
        let rotor = &self.rotors[index];
        if !matches!(rotor.drive().map(|d| &d.law), Some(TorqueLaw::Host)) {
            return Err(Error::input(format!(
                "rotor \"{}\" has no drive whose torque the host sets; give it \"drive\": {{\"inertia\": J, \"torque\": \"host\"}}",
                rotor.name
            ))
            .in_call("set_rotor_drive_torque"));
        }
        if !torque.is_finite() {
            return Err(
                Error::input(format!("the torque {torque} N·m must be finite"))
                    .in_call("set_rotor_drive_torque"),
            );
        }
        self.runtimes[index].drive.host_torque = torque;
        Ok(())
    }

    /// Sets rotor `index`'s flapping (β0, β1c, β1s \[rad], finite, |β| ≤ 30°); the next
    /// `compute_sources` evaluates it there (a computed model's controller goes on from it; a
    /// hinged actuator line's blades start again from it).
    pub fn set_rotor_flapping(&mut self, index: usize, flapping: Flapping) -> Result<()> {
        self.check_rotor("set_rotor_flapping", index)?;
        let angles = flapping.to_array();
        if !angles
            .iter()
            .all(|a| a.is_finite() && a.abs() <= FLAP_LIMIT)
        {
            return Err(Error::input(format!(
                "coning, cosine and sine flapping {angles:?} rad must be finite and at most {FLAP_LIMIT} (30°) in size"
            )).in_call("set_rotor_flapping"));
        }
        self.runtimes[index].controls.flapping = flapping;
        self.runtimes[index].blade_flaps.clear();
        Ok(())
    }

    /// Sets rotor `index`'s flight speed along its axis V [m/s] (air arriving against n; finite),
    /// from which the next evaluations report the propeller advance ratio J = V/(nD) and
    /// efficiency η = TV/P; `None` falls back to the configuration's `advance_speed`. Hosts
    /// that know the free stream V∞ set V = −V∞·n.
    pub fn set_rotor_advance_speed(&mut self, index: usize, speed: Option<Real>) -> Result<()> {
        self.check_rotor("set_rotor_advance_speed", index)?;
        if let Some(v) = speed.filter(|v| !v.is_finite()) {
            return Err(Error::input(format!("the speed {v} m/s must be finite"))
                .in_call("set_rotor_advance_speed"));
        }
        self.runtimes[index].advance_speed = speed.or(self.rotors[index].advance_speed);
        Ok(())
    }

    /// Replaces rotor `index`'s trim controller: new settings (e.g. a new target, or switched
    /// off for a host that trims on its own), or a host's controller whose history
    /// `rotor_state` and `trim_history` then report.
    ///
    /// In time (after [`Model::advance`]) the flapping follows its equations: the controller
    /// moves the pitch only.
    pub fn set_trim(&mut self, index: usize, mut trim: Trim) -> Result<()> {
        self.check_rotor("set_trim", index)?;
        if self.clock.is_some() {
            trim.settings.flap = FlapModel::Prescribed;
        }
        self.runtimes[index].trim = trim;
        Ok(())
    }

    /// Sets rotor `index`'s hub angular velocity (body rates) `omega` [rad/s], global frame,
    /// finite. It enters the velocity triangle (an element at r r̂ moves at ω × r r̂) and the
    /// flap equations (the blades' spin Ω + s ω·n and the gyroscopic moments). In time (after
    /// [`Model::advance`]) the blades keep their angular momentum across a jump of ω: the
    /// flapping rates jump ([`crate::rotor::FlapSettings::rate_jump`]).
    pub fn set_rotor_rates(&mut self, index: usize, omega: [Real; 3]) -> Result<()> {
        self.check_rotor("set_rotor_rates", index)?;
        if !omega.iter().all(|w| w.is_finite()) {
            return Err(
                Error::input(format!("the hub rates {omega:?} rad/s must be finite"))
                    .in_call("set_rotor_rates"),
            );
        }
        let omega = Vector3::from(omega);
        let (rotor, frame) = (&self.rotors[index], self.disks[index].frame());
        let flap = rotor.flap_settings();
        if flap.is_computed() && flap.inertia <= 0.0 && omega != Vector3::zeros() {
            return Err(needs_inertia(rotor, "body rates"));
        }
        let controls = &mut self.runtimes[index].controls;
        if self.clock.is_some() && flap.is_computed() {
            let change = HubRates::new(omega - controls.rates.hub, frame);
            let jump = flap.rate_jump(&change);
            for (rate, jump) in controls.rates.flap.iter_mut().zip(jump) {
                *rate += jump;
            }
        }
        controls.rates.hub = omega;
        Ok(())
    }

    /// Sets rotor `index`'s hub linear acceleration `acceleration` [m/s²], global frame,
    /// finite (a load factor n in a steady pull-up is (n − 1) g upward). The blades then feel the
    /// apparent gravity g − a (g the configuration's `fluid.gravity`): in their flap equations
    /// (the weight's moment about the hinge) and in the hub's thrust
    /// (`docs/theory/flapping.md` eq. 10).
    pub fn set_rotor_acceleration(&mut self, index: usize, acceleration: [Real; 3]) -> Result<()> {
        self.check_rotor("set_rotor_acceleration", index)?;
        if !acceleration.iter().all(|a| a.is_finite()) {
            return Err(Error::input(format!(
                "the hub acceleration {acceleration:?} m/s² must be finite"
            ))
            .in_call("set_rotor_acceleration"));
        }
        let gravity = self.fluid.gravity - Vector3::from(acceleration);
        self.runtimes[index].controls.rates.gravity = gravity;
        Ok(())
    }

    /// Tells the model that time moves on by `dt` \[s] (finite, > 0) before the next
    /// `compute_sources`, which integrates the flap equations of every hinged or gimballed
    /// rotor over it on the flow it is given ([`crate::physics::flap_dynamics`]; `docs/theory/time.md`) and returns
    /// the sources at the new state. From the first call on, the flapping follows its
    /// equations in time and the trim controllers move the pitch only; a model never advanced
    /// stays steady. A bad `dt`, a gimbal without its inertia, or a rotor of fewer than three
    /// blades with computed flapping, is an error that changes nothing.
    pub fn advance(&mut self, dt: Real) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::input(format!(
                "the time step must be a positive number of seconds, got {dt}"
            ))
            .in_call("advance"));
        }
        if let Some(rotor) = self
            .rotors
            .iter()
            .find(|r| r.flap_settings().is_computed() && r.flap_settings().inertia <= 0.0)
        {
            return Err(needs_inertia(rotor, "time"));
        }
        if let Some(rotor) = self.rotors.iter().find(|r| {
            let hinged_line = r.line().is_some() && r.flap_settings().model == FlapModel::Hinged;
            r.flap_settings().is_computed() && r.blades() < 3 && !hinged_line
        }) {
            return Err(Error::input(format!(
                "rotor \"{}\" has {} blades: its flapping in time needs three or more (the three multi-blade coordinates of a two-bladed rotor are not independent, and a teetering rotor's one degree of freedom is not modelled in time); run it steady, where its harmonic balance holds, prescribe its flapping, or hinge its blades on an actuator line (each blade its own flap equation)",
                rotor.name,
                rotor.blades()
            ))
            .in_call("advance"));
        }
        let clock = self.clock.get_or_insert_with(|| {
            for e in &mut self.runtimes {
                e.trim.settings.flap = FlapModel::Prescribed;
            }
            Clock::default()
        });
        clock.time += dt;
        clock.pending += dt;
        Ok(())
    }

    /// Time advanced so far by [`Model::advance`] \[s] (0 for a steady model).
    pub fn time(&self) -> Real {
        self.clock.map_or(0.0, |c| c.time)
    }
}

/// The error for a rotor whose flap equations need the inertia it was not given (for `what`:
/// time or body rates).
fn needs_inertia(rotor: &Rotor, what: &str) -> Error {
    Error::input(format!(
        "rotor \"{}\": its flap equations with {what} need the blades' inertia; a gimbal takes it from \"flapping\": {{\"flap_inertia\": Iβ [kg·m²]}} or {{\"lock_number\": γ}}",
        rotor.name
    ))
}
