//! The checks of a parsed configuration: every value against its range and the keys against
//! each other, all problems collected with their paths.

use super::problems::{JsonPath, Problems};
use super::schema::{
    Actuator, BladeConfig, Config, DiskMode, DriveConfig, DriveTorque, Extrapolation, FlapModel,
    GeneratorConfig, LoadingKind, PitchControlConfig, RotorConfig, TrimConfig, TrimControl,
    TrimMode,
};
use super::Usage;

/// Widest spreading kernel, in disk-cell sizes.
const MAX_SPREAD_CELLS: f64 = 8.0;

/// Most elements per blade of an actuator line.
const MAX_LINE_POINTS: usize = 1000;

impl Config {
    /// Records every problem of a parsed configuration.
    pub(super) fn check(&self, p: &mut Problems, usage: Usage) {
        let root = JsonPath::default();
        let fluid = root.key("fluid");
        p.positive(&fluid.key("density"), self.fluid.density);
        p.positive(&fluid.key("viscosity"), self.fluid.viscosity);
        p.positive(&fluid.key("speed_of_sound"), self.fluid.speed_of_sound);
        for (k, g) in self.fluid.gravity.iter().flatten().enumerate() {
            p.finite(&fluid.key("gravity").index(k), *g);
        }
        if self.threads == Some(0) {
            p.add(
                &root.key("threads"),
                "must be ≥ 1 (or left out for the default)",
            );
        }
        if self.rotors.is_empty() {
            p.add(&root.key("rotors"), "must hold at least one rotor");
        }
        let rotors = root.key("rotors");
        for (i, rotor) in self.rotors.iter().enumerate() {
            rotor.check(&rotors.index(i), p, usage);
            if let Some(j) = self.rotors[..i].iter().position(|r| r.name == rotor.name) {
                p.add(
                    &rotors.index(i).key("name"),
                    format!(
                        "\"{}\" is also the name of rotors[{j}]; names must differ",
                        rotor.name
                    ),
                );
            }
        }
    }
}

impl RotorConfig {
    fn check(&self, at: &JsonPath, p: &mut Problems, usage: Usage) {
        self.check_placement(at, p);
        self.check_size(at, p, usage);
        match self.loading {
            LoadingKind::Bet => match &self.blade {
                Some(blade) => self.check_blade(blade, at, p),
                None => p.add(
                    &at.key("blade"),
                    "is required for \"bet\" loading (or set \"loading\": \"prescribed\")",
                ),
            },
            LoadingKind::Prescribed => self.check_prescribed(at, p),
        }
        self.check_pitch(at, p);
        self.check_flapping(at, p);
        let spread = self.coupling.spread_cells;
        if !(spread.is_finite() && (0.0..=MAX_SPREAD_CELLS).contains(&spread)) {
            p.add(
                &at.key("coupling").key("spread_cells"),
                format!("must lie in [0, {MAX_SPREAD_CELLS}] (disk-cell sizes), got {spread}"),
            );
        }
        self.check_trim(at, p);
        self.check_tip_loss(at, p);
        if let Some(drive) = &self.drive {
            drive.check(&self.trim, &at.key("drive"), p);
        }
        self.check_line(at, p);
    }

    /// An actuator line's settings, and what a line rotor cannot have (yet).
    fn check_line(&self, at: &JsonPath, p: &mut Problems) {
        let here = at.key("line");
        if self.actuator != Actuator::Line {
            if self.line.is_some() {
                p.add(&here, "is used only with \"actuator\": \"line\"");
            }
            return;
        }
        let line = self.line.clone().unwrap_or_default();
        if !(1..=MAX_LINE_POINTS).contains(&line.points) {
            p.add(
                &here.key("points"),
                format!(
                    "must lie in [1, {MAX_LINE_POINTS}] (elements per blade), got {}",
                    line.points
                ),
            );
        }
        if let Some(epsilon) = line.epsilon {
            p.positive(&here.key("epsilon"), epsilon);
        }
        let f = line.correction_relaxation;
        if !(f > 0.0 && f <= 1.0) {
            p.add(
                &here.key("correction_relaxation"),
                format!("must lie in (0, 1], got {f}"),
            );
        }
        let actuator = at.key("actuator");
        if self.loading != LoadingKind::Bet {
            p.add(
                &actuator,
                "\"line\" needs blade elements (\"loading\": \"bet\"); a prescribed loading has no blades to place",
            );
        }
        if self.cells.is_some() {
            p.add(
                &at.key("cells"),
                "lists disk cells; an actuator line finds the cells around its elements itself",
            );
        }
        if self.mode == DiskMode::Floating {
            p.add(
                &at.key("mode"),
                "\"floating\" places a disk; an actuator line reads only the cells' centres and volumes (leave mode out)",
            );
        }
    }

    /// Name, centre and orientation.
    fn check_placement(&self, at: &JsonPath, p: &mut Problems) {
        if self.name.trim().is_empty() {
            p.add(&at.key("name"), "must not be empty");
        }
        for (k, &v) in self.centre.iter().enumerate() {
            p.finite(&at.key("centre").index(k), v);
        }
        if let Some(normal) = self.normal {
            if self.pitch_deg.is_some() || self.bank_deg.is_some() {
                p.add(
                    &at.key("normal"),
                    "give either normal or pitch_deg/bank_deg, not both",
                );
            }
            let norm = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                p.add(
                    &at.key("normal"),
                    format!("must be a non-zero finite vector, got {normal:?}"),
                );
            }
        }
        for (key, value) in [("pitch_deg", self.pitch_deg), ("bank_deg", self.bank_deg)] {
            if let Some(v) = value {
                p.finite(&at.key(key), v);
            }
        }
    }

    /// Radii, slab, blades, speed.
    fn check_size(&self, at: &JsonPath, p: &mut Problems, usage: Usage) {
        p.positive(&at.key("tip_radius"), self.tip_radius);
        if !(self.root_radius.is_finite()
            && self.root_radius >= 0.0
            && self.root_radius < self.tip_radius)
        {
            p.add(
                &at.key("root_radius"),
                format!(
                    "must satisfy 0 ≤ root_radius < tip_radius ({}), got {}",
                    self.tip_radius, self.root_radius
                ),
            );
        }
        match (self.mode, self.thickness) {
            (DiskMode::Embedded, None) if !usage.named_cells && self.actuator != Actuator::Line => {
                p.add(
                    &at.key("thickness"),
                    "is required for an embedded disk (the slab thickness [m])",
                )
            }
            (_, Some(t)) => p.positive(&at.key("thickness"), t),
            (_, None) => {}
        }
        if self.mode == DiskMode::Floating && self.cells.is_some() {
            p.add(
                &at.key("cells"),
                "lists cells of an embedded disk; a floating disk finds its cells from the cell geometry",
            );
        }
        if self.blades == 0 {
            p.add(&at.key("blades"), "must be ≥ 1, got 0");
        }
        p.positive(&at.key("rpm"), self.rpm);
        if let Some(v) = self.advance_speed {
            p.finite(&at.key("advance_speed"), v);
        }
        let curve = self
            .prescribed
            .as_ref()
            .is_some_and(|p| p.propeller_curve.is_some());
        if self.advance_speed.is_some() && !(self.propeller || self.turbine || curve) {
            p.add(
                &at.key("advance_speed"),
                "is used only with \"propeller\": true, \"turbine\": true or a propeller_curve",
            );
        }
    }

    fn check_pitch(&self, at: &JsonPath, p: &mut Problems) {
        let pitch = at.key("pitch");
        p.finite(&pitch.key("collective_deg"), self.pitch.collective_deg);
        p.finite(&pitch.key("cyclic_cos_deg"), self.pitch.cyclic_cos_deg);
        p.finite(&pitch.key("cyclic_sin_deg"), self.pitch.cyclic_sin_deg);
        if let Some(x) = self.pitch.collective_reference_r_over_r {
            if !(x.is_finite() && x > 0.0 && x <= 1.0) {
                p.add(
                    &pitch.key("collective_reference_r_over_R"),
                    format!("must lie in (0, 1], got {x}"),
                );
            }
        }
    }

    fn check_trim(&self, at: &JsonPath, p: &mut Problems) {
        self.trim.check(self.flapping.model, &at.key("trim"), p);
    }

    fn check_tip_loss(&self, at: &JsonPath, p: &mut Problems) {
        let tip = at.key("tip_loss");
        if !(self.tip_loss.limit > 0.0 && self.tip_loss.limit < 1.0) {
            p.add(
                &tip.key("limit"),
                format!("must lie in (0, 1), got {}", self.tip_loss.limit),
            );
        }
        if !(self.tip_loss.tuning.is_finite() && self.tip_loss.tuning >= 1.0) {
            p.add(
                &tip.key("tuning"),
                format!(
                    "must be ≥ 1 (1 is classical Prandtl), got {}",
                    self.tip_loss.tuning
                ),
            );
        }
    }

    fn check_prescribed(&self, at: &JsonPath, p: &mut Problems) {
        let here = at.key("prescribed");
        let Some(table) = &self.prescribed else {
            p.add(&here, "is required for \"prescribed\" loading: {\"uniform_ct\": CT} or {\"r_over_R\": [...], \"dct_dr\": [...], \"dcq_dr\": [...]}");
            return;
        };
        let curves = [table.propeller_curve.is_some(), table.ct_curve.is_some()];
        let given = [table.uniform_ct.is_some(), !table.r_over_r.is_empty()]
            .iter()
            .chain(&curves)
            .filter(|g| **g)
            .count();
        if given > 1 {
            p.add(
                &here,
                "give one of uniform_ct, a radial table (r_over_R, dct_dr, dcq_dr), propeller_curve or ct_curve",
            );
        }
        if let Some(c) = &table.propeller_curve {
            let at = here.key("propeller_curve");
            check_curve(
                &at,
                ("advance_ratio", &c.advance_ratio),
                [("kt", &c.kt), ("kq", &c.kq)],
                p,
            );
            return;
        }
        if let Some(c) = &table.ct_curve {
            let at = here.key("ct_curve");
            check_curve(&at, ("speed", &c.speed), [("ct", &c.ct), ("cp", &c.cp)], p);
            return;
        }
        match table.uniform_ct {
            Some(ct) => {
                p.finite(&here.key("uniform_ct"), ct);
                if !table.r_over_r.is_empty() {
                    p.add(
                        &here.key("r_over_R"),
                        "give either uniform_ct or a radial table, not both",
                    );
                }
            }
            None => {
                let n = table.r_over_r.len();
                if n < 2 {
                    p.add(
                        &here.key("r_over_R"),
                        format!("needs at least 2 stations, got {n}"),
                    );
                }
                if table.dct_dr.len() != n {
                    p.add(
                        &here.key("dct_dr"),
                        format!("has {} values for {n} stations", table.dct_dr.len()),
                    );
                }
                if !table.dcq_dr.is_empty() && table.dcq_dr.len() != n {
                    p.add(
                        &here.key("dcq_dr"),
                        format!("has {} values for {n} stations", table.dcq_dr.len()),
                    );
                }
                for (k, &x) in table.r_over_r.iter().enumerate() {
                    if !(x.is_finite() && (0.0..=1.0).contains(&x))
                        || (k > 0 && x <= table.r_over_r[k - 1])
                    {
                        p.add(
                            &here.key("r_over_R").index(k),
                            format!("must increase strictly within [0, 1], got {x}"),
                        );
                    }
                }
                for (key, values) in [("dct_dr", &table.dct_dr), ("dcq_dr", &table.dcq_dr)] {
                    for (k, &v) in values.iter().enumerate() {
                        p.finite(&here.key(key).index(k), v);
                    }
                }
            }
        }
    }

    fn check_blade(&self, blade: &BladeConfig, at: &JsonPath, p: &mut Problems) {
        let stations = at.key("blade").key("stations");
        let list = &blade.stations;
        if list.len() < 2 {
            p.add(
                &stations,
                format!(
                    "needs at least 2 stations (root to tip), got {}",
                    list.len()
                ),
            );
        }
        for (k, s) in list.iter().enumerate() {
            let here = stations.index(k);
            p.positive(&here.key("chord"), s.chord);
            p.finite(&here.key("twist_deg"), s.twist_deg);
            if !(s.r_over_r.is_finite() && (0.0..=1.0).contains(&s.r_over_r)) {
                p.add(
                    &here.key("r_over_R"),
                    format!("must lie in [0, 1], got {}", s.r_over_r),
                );
            }
            if k > 0 && s.r_over_r <= list[k - 1].r_over_r {
                p.add(
                    &here.key("r_over_R"),
                    format!(
                        "must be greater than the previous station's {}, got {}",
                        list[k - 1].r_over_r,
                        s.r_over_r
                    ),
                );
            }
            if !self.airfoils.contains_key(&s.airfoil) {
                let known: Vec<&str> = self.airfoils.keys().map(String::as_str).collect();
                p.add(
                    &here.key("airfoil"),
                    format!(
                        "\"{}\" is not a key of airfoils (known: {})",
                        s.airfoil,
                        known.join(", ")
                    ),
                );
            }
        }
        if let (Some(first), Some(last), Extrapolation::None) =
            (list.first(), list.last(), blade.extrapolate)
        {
            let root = self.root_radius / self.tip_radius;
            if first.r_over_r > root + 1e-9 {
                p.add(
                    &stations.index(0).key("r_over_R"),
                    format!(
                        "the stations must start at or inside the root (r/R = {root}), got {} (or set blade.extrapolate to \"constant\")",
                        first.r_over_r
                    ),
                );
            }
            if last.r_over_r < 1.0 - 1e-9 {
                p.add(
                    &stations.index(list.len() - 1).key("r_over_R"),
                    format!(
                        "the stations must reach the tip (r/R = 1), got {} (or set blade.extrapolate to \"constant\" to carry the last station to the tip)",
                        last.r_over_r
                    ),
                );
            }
        }
    }

    fn check_flapping(&self, at: &JsonPath, p: &mut Problems) {
        let here = at.key("flapping");
        let f = &self.flapping;
        for (key, v) in [
            ("coning_deg", f.coning_deg),
            ("cos_deg", f.cos_deg),
            ("sin_deg", f.sin_deg),
            ("precone_deg", f.precone_deg),
        ] {
            p.finite(&here.key(key), v);
        }
        if !(f.hinge_offset.is_finite() && (0.0..0.3).contains(&f.hinge_offset)) {
            p.add(
                &here.key("hinge_offset"),
                format!(
                    "must lie in [0, 0.3) (a fraction of the tip radius), got {}",
                    f.hinge_offset
                ),
            );
        }
        if !(f.spring.is_finite() && f.spring >= 0.0) {
            p.add(
                &here.key("spring"),
                format!("must be ≥ 0 [N·m/rad], got {}", f.spring),
            );
        }
        if !(f.delta3_deg.is_finite() && f.delta3_deg.abs() < 75.0) {
            p.add(
                &here.key("delta3_deg"),
                format!("must satisfy |δ3| < 75°, got {}", f.delta3_deg),
            );
        }
        let inertia_keys = [
            ("flap_inertia", f.flap_inertia),
            ("flap_moment", f.flap_moment),
            ("lock_number", f.lock_number),
            ("blade_mass", f.blade_mass),
            ("stop_spring", f.stop_spring),
        ];
        for (key, value) in inertia_keys {
            if let Some(v) = value {
                p.positive(&here.key(key), v);
            }
        }
        if let Some(stop) = f.stop_deg {
            if !(stop.is_finite() && stop > 0.0 && stop < 30.0) {
                p.add(
                    &here.key("stop_deg"),
                    format!("must lie in (0, 30) degrees, got {stop}"),
                );
            }
        }
        self.check_flap_model(&here, p);
        if self.loading == LoadingKind::Prescribed && f.model != FlapModel::Prescribed {
            p.add(
                &here.key("model"),
                "computed flapping needs blade elements (\"loading\": \"bet\")",
            );
        }
    }

    /// The keys each flapping model needs, and those it does not use.
    fn check_flap_model(&self, here: &JsonPath, p: &mut Problems) {
        let f = &self.flapping;
        let inertia_keys = [
            ("flap_inertia", f.flap_inertia),
            ("flap_moment", f.flap_moment),
            ("lock_number", f.lock_number),
        ];
        match f.model {
            FlapModel::Prescribed => {
                for (key, value) in inertia_keys {
                    if value.is_some() {
                        p.add(&here.key(key), "is used only with \"model\": \"hinged\"");
                    }
                }
                let stops = [
                    ("stop_deg", f.stop_deg),
                    ("stop_spring", f.stop_spring),
                    ("blade_mass", f.blade_mass),
                ];
                for (key, value) in stops {
                    if value.is_some() {
                        p.add(
                            &here.key(key),
                            "is used only with a computed flapping model (\"hinged\" or \"gimbal\")",
                        );
                    }
                }
                for (key, value) in [("spring", f.spring), ("precone_deg", f.precone_deg)] {
                    if value != 0.0 {
                        p.add(
                            &here.key(key),
                            "is used only with a computed flapping model (\"hinged\" or \"gimbal\")",
                        );
                    }
                }
            }
            FlapModel::Hinged => match (f.flap_inertia, f.flap_moment, f.lock_number) {
                (Some(_), Some(_), None) | (None, None, Some(_)) => {}
                (_, _, Some(_)) => p.add(
                    &here.key("lock_number"),
                    "give either lock_number or flap_inertia with flap_moment, not both",
                ),
                (None, None, None) => p.add(
                    here,
                    "a hinged blade needs its inertia: \"flap_inertia\" [kg·m²] with \"flap_moment\" [kg·m], or \"lock_number\"",
                ),
                (inertia, _, None) => p.add(
                    &here.key(if inertia.is_some() { "flap_moment" } else { "flap_inertia" }),
                    "is required with the other of flap_inertia and flap_moment",
                ),
            },
            FlapModel::Gimbal => {
                if f.hinge_offset != 0.0 {
                    p.add(
                        &here.key("hinge_offset"),
                        format!("must be 0 for a gimbal (the hub tilts about its centre), got {}", f.hinge_offset),
                    );
                }
                // The tilt's inertia cancels in the steady balance; time and body rates need it.
                if f.flap_moment.is_some() {
                    p.add(
                        &here.key("flap_moment"),
                        "is not used by a gimbal (it tilts about its centre); leave it out",
                    );
                }
                if f.flap_inertia.is_some() && f.lock_number.is_some() {
                    p.add(
                        &here.key("lock_number"),
                        "give either lock_number or flap_inertia, not both",
                    );
                }
                if f.coning_deg != 0.0 {
                    p.add(
                        &here.key("coning_deg"),
                        "a gimbal has no individual coning: set its fixed coning with precone_deg",
                    );
                }
            }
        }
    }
}

impl TrimConfig {
    /// Records the problems of a trim section at `trim` for a rotor of flapping model `flap`
    /// (also the checks of a run-time update of it).
    pub(crate) fn check(&self, flap: FlapModel, trim: &JsonPath, p: &mut Problems) {
        let t = self;
        if t.update_frequency == 0 {
            p.add(&trim.key("update_frequency"), "must be ≥ 1, got 0");
        }
        if !(t.relaxation > 0.0 && t.relaxation <= 1.0) {
            p.add(
                &trim.key("relaxation"),
                format!("must lie in (0, 1], got {}", t.relaxation),
            );
        }
        p.positive(&trim.key("perturbation_deg"), t.perturbation_deg);
        p.positive(&trim.key("max_step_deg"), t.max_step_deg);
        p.positive(&trim.key("cyclic_limit_deg"), t.cyclic_limit_deg);
        p.positive(&trim.key("tolerance"), t.tolerance);
        let [lo, hi] = t.collective_limits_deg;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            p.add(
                &trim.key("collective_limits_deg"),
                format!("must be [low, high] with low < high, got [{lo}, {hi}]"),
            );
        }
        if let Some([lo, hi]) = t.rpm_limits {
            if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
                p.add(
                    &trim.key("rpm_limits"),
                    format!("must be [low, high] rev/min with 0 < low < high, got [{lo}, {hi}]"),
                );
            }
        }
        self.check_controls(&trim.key("controls"), p);
        let target = trim.key("target");
        let optional = [
            ("ct", t.target.ct),
            ("thrust", t.target.thrust),
            ("torque", t.target.torque),
            ("power", t.target.power),
            ("cmx", t.target.cmx),
            ("cmy", t.target.cmy),
            ("beta_1c_deg", t.target.beta_1c_deg),
            ("beta_1s_deg", t.target.beta_1s_deg),
        ];
        for (key, v) in optional {
            if let Some(v) = v {
                p.finite(&target.key(key), v);
            }
        }
        let first: Vec<&str> = optional[..4]
            .iter()
            .filter(|(_, v)| v.is_some())
            .map(|(k, _)| *k)
            .collect();
        if first.len() > 1 {
            p.add(
                &target,
                format!(
                    "gives {} as the first target: give one of ct, thrust, torque or power",
                    first.join(" and ")
                ),
            );
        }
        let speed = t.controls.contains(&TrimControl::Rpm);
        if speed && t.mode != TrimMode::None && first.iter().all(|k| *k == "ct") {
            p.add(
                &target.key("ct"),
                "an rpm trim needs a dimensional first target: CT = T/(ρπR²(ΩR)²) hardly depends on the rotor speed, so give \"thrust\" [N], \"torque\" [N·m] or \"power\" [W] instead",
            );
        }
        let to_flapping = t.target.beta_1c_deg.is_some() || t.target.beta_1s_deg.is_some();
        if to_flapping && (t.target.cmx.is_some() || t.target.cmy.is_some()) {
            p.add(
                &target,
                "give either cmx/cmy or beta_1c_deg/beta_1s_deg as the second and third targets, not both",
            );
        }
        if to_flapping && flap == FlapModel::Prescribed {
            p.add(
                &target.key(if t.target.beta_1c_deg.is_some() { "beta_1c_deg" } else { "beta_1s_deg" }),
                "trims to flapping, which needs a computed flapping model (\"flapping\": {\"model\": \"hinged\"} or \"gimbal\")",
            );
        }
    }

    /// The controls must be one of the sets a trim can move, and hold the cyclic for "full".
    fn check_controls(&self, at: &JsonPath, p: &mut Problems) {
        let mut set = self.controls.clone();
        set.sort();
        set.dedup();
        use TrimControl::{Collective, Cyclic, Rpm};
        let allowed: [&[TrimControl]; 4] =
            [&[Collective, Cyclic], &[Collective], &[Cyclic, Rpm], &[Rpm]];
        if set.len() != self.controls.len() || !allowed.contains(&set.as_slice()) {
            p.add(
                at,
                format!(
                    "must be [\"collective\", \"cyclic\"], [\"collective\"], [\"rpm\"] or [\"rpm\", \"cyclic\"], got {:?}",
                    self.controls
                ),
            );
        } else if self.mode == TrimMode::Full && !set.contains(&Cyclic) {
            p.add(
                at,
                "a \"full\" trim moves the cyclic too: add \"cyclic\" to the controls, or trim \"thrust\" only",
            );
        }
    }
}

/// A performance curve at `at`: its abscissa (≥ 2 finite values, strictly increasing) and two
/// columns of as many finite values.
fn check_curve(
    at: &JsonPath,
    (name, x): (&str, &[f64]),
    columns: [(&str, &Vec<f64>); 2],
    p: &mut Problems,
) {
    if x.len() < 2 {
        p.add(
            &at.key(name),
            format!("needs at least 2 points, got {}", x.len()),
        );
    }
    for (k, v) in x.iter().enumerate() {
        if !v.is_finite() || (k > 0 && *v <= x[k - 1]) {
            p.add(
                &at.key(name).index(k),
                format!("must be finite and increase strictly, got {v}"),
            );
        }
    }
    for (key, values) in columns {
        if values.len() != x.len() {
            p.add(
                &at.key(key),
                format!("has {} values for {} points", values.len(), x.len()),
            );
        }
        for (k, v) in values.iter().enumerate() {
            p.finite(&at.key(key).index(k), *v);
        }
    }
}

impl DriveConfig {
    /// Records the problems of a rotor's drive at `at` (`trim` the rotor's trim: a trim that
    /// sets the speed, or the pitch beside a pitch controller, conflicts with it).
    fn check(&self, trim: &TrimConfig, at: &JsonPath, p: &mut Problems) {
        p.positive(&at.key("inertia"), self.inertia);
        p.finite(&at.key("shaft_torque"), self.shaft_torque);
        if self.torque != DriveTorque::Constant && self.shaft_torque != 0.0 {
            p.add(
                &at.key("shaft_torque"),
                "is used only with \"torque\": \"constant\"",
            );
        }
        match (&self.generator, self.torque) {
            (Some(g), DriveTorque::Generator) => g.check(&at.key("generator"), p),
            (None, DriveTorque::Generator) => p.add(
                &at.key("generator"),
                "is required for \"torque\": \"generator\" (its torque law: cut_in_rpm, region2_rpm, optimal_gain, rated_rpm, rated_power)",
            ),
            (Some(_), _) => p.add(
                &at.key("generator"),
                "is used only with \"torque\": \"generator\"",
            ),
            (None, _) => {}
        }
        if let Some(control) = &self.pitch_control {
            let here = at.key("pitch_control");
            if self.torque != DriveTorque::Generator {
                p.add(&here, "is used only with \"torque\": \"generator\"");
            }
            control.check(&here, p);
            if trim.mode != TrimMode::None {
                p.add(
                    &here,
                    "and a trim both move the collective; switch the trim off (\"trim\": {\"mode\": \"none\"}) or drop the pitch controller",
                );
            }
        }
        if trim.mode != TrimMode::None && trim.controls.contains(&TrimControl::Rpm) {
            p.add(
                at,
                "and an rpm trim both set the rotor speed; in time the drive does: trim the collective instead, or drop the drive",
            );
        }
    }
}

impl GeneratorConfig {
    fn check(&self, at: &JsonPath, p: &mut Problems) {
        if !(self.gearbox_ratio.is_finite() && self.gearbox_ratio >= 1.0) {
            p.add(
                &at.key("gearbox_ratio"),
                format!("must be a finite number ≥ 1, got {}", self.gearbox_ratio),
            );
        }
        p.non_negative(&at.key("cut_in_rpm"), self.cut_in_rpm);
        let increasing = [
            (
                "region2_rpm",
                self.region2_rpm,
                self.cut_in_rpm,
                "cut_in_rpm",
            ),
            ("rated_rpm", self.rated_rpm, self.region2_rpm, "region2_rpm"),
        ];
        for (key, value, below, name) in increasing {
            if !(value.is_finite() && value > below) {
                p.add(
                    &at.key(key),
                    format!("must be finite and above {name} ({below}), got {value}"),
                );
            }
        }
        p.non_negative(&at.key("optimal_gain"), self.optimal_gain);
        p.positive(&at.key("rated_power"), self.rated_power);
        p.positive(&at.key("slip_percent"), self.slip_percent);
        p.finite(&at.key("region3_pitch_deg"), self.region3_pitch_deg);
        for (key, value) in [
            ("max_torque", self.max_torque),
            ("max_torque_rate", self.max_torque_rate),
            ("filter_hz", self.filter_hz),
        ] {
            if let Some(v) = value {
                p.positive(&at.key(key), v);
            }
        }
        let rpm = std::f64::consts::TAU / 60.0;
        let rated_torque = self.rated_power / (self.rated_rpm * rpm);
        let optimal_at_rated = self.optimal_gain * self.rated_rpm * self.rated_rpm;
        if optimal_at_rated > rated_torque {
            p.add(
                &at.key("optimal_gain"),
                format!(
                    "gives {optimal_at_rated:.6e} N·m at rated speed, above the rated torque rated_power/rated speed = {rated_torque:.6e} N·m: lower the gain or raise rated_power"
                ),
            );
        }
        if let Some(max) = self.max_torque.filter(|m| *m < rated_torque) {
            p.add(
                &at.key("max_torque"),
                format!("{max} N·m is below the rated torque {rated_torque:.6e} N·m"),
            );
        }
    }
}

impl PitchControlConfig {
    fn check(&self, at: &JsonPath, p: &mut Problems) {
        p.positive(&at.key("reference_rpm"), self.reference_rpm);
        p.non_negative(&at.key("kp"), self.kp);
        p.positive(&at.key("ki"), self.ki);
        if let Some(v) = self.gain_doubling_deg {
            p.positive(&at.key("gain_doubling_deg"), v);
        }
        if let Some(v) = self.max_rate_deg_per_s {
            p.positive(&at.key("max_rate_deg_per_s"), v);
        }
        let [low, high] = self.limits_deg;
        if !(low.is_finite() && high.is_finite() && low < high) {
            p.add(
                &at.key("limits_deg"),
                format!("must be finite with low < high, got [{low}, {high}]"),
            );
        }
    }
}
