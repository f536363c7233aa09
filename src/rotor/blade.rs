//! Blade geometry: chord, twist and airfoil along the span, linear between stations; root
//! (hub cut-out) and tip radius; pitch and the flapping angles (`docs/theory/frames.md` eqs. 5–6).

use crate::util::math::Real;

/// One tabulated blade station.
#[derive(Clone, Debug, PartialEq)]
pub struct Station {
    /// Radius of the station over the tip radius [-].
    pub r_over_r: Real,
    /// Chord \[m].
    pub chord: Real,
    /// Twist \[rad], added to the blade pitch.
    pub twist: Real,
    /// Index of the station's airfoil in the rotor's airfoil list.
    pub airfoil: usize,
}

/// The blade section at one radius: chord, twist and the (blended) airfoils.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    /// Chord \[m].
    pub chord: Real,
    /// Twist \[rad].
    pub twist: Real,
    /// Inner and outer airfoil indices and the weight of the outer one, in [0, 1].
    pub airfoils: (usize, usize, Real),
}

/// A blade: stations ordered by radius, covering the root-to-tip span.
#[derive(Clone, Debug, PartialEq)]
pub struct Blade {
    stations: Vec<Station>,
    /// Tip radius R \[m].
    pub tip_radius: Real,
    /// Root (hub cut-out) radius \[m]; no load inside it.
    pub root_radius: Real,
}

impl Blade {
    /// A blade from stations with strictly increasing r/R that cover [root/R, 1] (checked by
    /// the configuration).
    pub fn new(stations: Vec<Station>, root_radius: Real, tip_radius: Real) -> Self {
        Blade {
            stations,
            tip_radius,
            root_radius,
        }
    }

    /// The stations, root to tip.
    pub fn stations(&self) -> &[Station] {
        &self.stations
    }

    /// True if `r` \[m] lies on the loaded span root ≤ r ≤ tip.
    #[inline]
    pub fn carries_load(&self, r: Real) -> bool {
        r >= self.root_radius && r <= self.tip_radius
    }

    /// The section at radius `r` \[m], linear in r between the neighbouring stations.
    pub fn section(&self, r: Real) -> Section {
        let x = r / self.tip_radius;
        let s = &self.stations;
        if s.is_empty() {
            // A prescribed-loading disk has no blade sections.
            return Section {
                chord: 0.0,
                twist: 0.0,
                airfoils: (0, 0, 0.0),
            };
        }
        let last = s.len() - 1;
        let i = s[..last]
            .iter()
            .rposition(|st| st.r_over_r <= x)
            .unwrap_or(0)
            .min(last.saturating_sub(1));
        if last == 0 {
            return Section {
                chord: s[0].chord,
                twist: s[0].twist,
                airfoils: (s[0].airfoil, s[0].airfoil, 0.0),
            };
        }
        let (a, b) = (&s[i], &s[i + 1]);
        let w = ((x - a.r_over_r) / (b.r_over_r - a.r_over_r)).clamp(0.0, 1.0);
        Section {
            chord: a.chord + w * (b.chord - a.chord),
            twist: a.twist + w * (b.twist - a.twist),
            airfoils: if a.airfoil == b.airfoil {
                (a.airfoil, a.airfoil, 0.0)
            } else {
                (a.airfoil, b.airfoil, w)
            },
        }
    }
}

/// Blade pitch θ(r, ψ) = θ0 + θtw(r) − θtw_ref + θ1c cos ψ + θ1s sin ψ \[rad].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pitch {
    /// Collective θ0 \[rad].
    pub collective: Real,
    /// Cosine cyclic θ1c \[rad].
    pub cyclic_cos: Real,
    /// Sine cyclic θ1s \[rad].
    pub cyclic_sin: Real,
}

impl Pitch {
    /// The pitch \[rad] of a section with twist `twist` (already relative to the collective's
    /// reference station) at azimuth (cos ψ, sin ψ).
    #[inline]
    pub fn at(&self, twist: Real, cos_psi: Real, sin_psi: Real) -> Real {
        self.collective + twist + self.cyclic_cos * cos_psi + self.cyclic_sin * sin_psi
    }
}

/// Flapping β(ψ) = β0 + β1c cos ψ + β1s sin ψ \[rad] (prescribed or computed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flapping {
    /// Coning β0 \[rad].
    pub coning: Real,
    /// Longitudinal flapping β1c \[rad].
    pub cos: Real,
    /// Lateral flapping β1s \[rad].
    pub sin: Real,
}

impl Flapping {
    /// β \[rad] at azimuth (cos ψ, sin ψ).
    #[inline]
    pub fn at(&self, cos_psi: Real, sin_psi: Real) -> Real {
        self.coning + self.cos * cos_psi + self.sin * sin_psi
    }

    /// dβ/dψ = −β1c sin ψ + β1s cos ψ at azimuth (cos ψ, sin ψ); the flap rate is Ω times it.
    #[inline]
    pub fn slope(&self, cos_psi: Real, sin_psi: Real) -> Real {
        self.sin * cos_psi - self.cos * sin_psi
    }

    /// True if every flapping angle is zero.
    pub fn is_zero(&self) -> bool {
        self.coning == 0.0 && self.cos == 0.0 && self.sin == 0.0
    }

    /// The angles as an array [β0, β1c, β1s].
    pub fn to_array(&self) -> [Real; 3] {
        [self.coning, self.cos, self.sin]
    }

    /// The angles from an array [β0, β1c, β1s].
    pub fn from_array(a: [Real; 3]) -> Self {
        Flapping {
            coning: a[0],
            cos: a[1],
            sin: a[2],
        }
    }
}

impl std::ops::Add for Flapping {
    type Output = Flapping;

    /// The angles added harmonic by harmonic.
    fn add(self, other: Flapping) -> Flapping {
        Flapping {
            coning: self.coning + other.coning,
            cos: self.cos + other.cos,
            sin: self.sin + other.sin,
        }
    }
}

impl std::ops::Sub for Flapping {
    type Output = Flapping;

    /// The angles less `other`'s, harmonic by harmonic.
    fn sub(self, other: Flapping) -> Flapping {
        Flapping {
            coning: self.coning - other.coning,
            cos: self.cos - other.cos,
            sin: self.sin - other.sin,
        }
    }
}
