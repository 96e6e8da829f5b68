//! Every threshold and count of support placement in one struct, and the cord
//! the strings and cables are made of.
//!
//! Lengths are relative to the target's bounding-box diagonal D and areas to its
//! surface area A, so the same defaults mean the same thing for a 0.3 m and a 3 m
//! model (the convention of `design::objective`).

/// A cord (string or cable), described by what a workshop can measure.
#[derive(Clone, Debug, PartialEq)]
pub struct Cord {
    /// Nominal diameter, m.
    pub diameter_m: f64,
    /// Effective axial modulus of the braided cord (fibre modulus times the
    /// braid's efficiency), Pa.
    pub modulus_pa: f64,
}

impl Cord {
    /// The rig's cord (`rig.toml` spools carry 1.5 mm): a braided polyester
    /// line, whose effective modulus measured on the whole braid is ≈ 5 GPa
    /// (polyester fibre ≈ 10–14 GPa, braid efficiency ≈ 0.4).
    pub fn polyester_1_5mm() -> Self {
        Self {
            diameter_m: 1.5e-3,
            modulus_pa: 5e9,
        }
    }

    /// Axial stiffness EA, N (the spring of a length ℓ is EA/ℓ, N/m).
    pub fn ea_n(&self) -> f64 {
        self.modulus_pa * std::f64::consts::PI * 0.25 * self.diameter_m * self.diameter_m
    }
}

/// Tunables of [`super::place_supports`], paper §7 in its order (planes, strings,
/// cables).
#[derive(Clone, Debug, PartialEq)]
pub struct SupportOptions {
    /// Place plane supports (default true).
    pub planes: bool,
    /// Place strings (default true).
    pub strings: bool,
    /// Place cables (default true).
    pub cables: bool,

    /// Normalized L²,¹ error bound of the conservative VSA that finds planar
    /// regions of the target (dimensionless; the panel stage uses 0.05), default 0.01.
    pub plane_vsa_error: f64,
    /// Largest distance of a region's vertices from its fitted plane, in units of
    /// D (default 0.004: 2 mm on a 0.5 m model).
    pub plane_flatness: f64,
    /// τ_A: smallest region area, as a fraction of the target area (default 0.04).
    pub plane_min_area: f64,
    /// τ_e: the region's summed squared deviation Σ|x̄ − x̂_c|² must reach
    /// N·(τ_e·D)² over its N vertices, i.e. its RMS deviation τ_e·D (default
    /// 0.006: 3 mm on a 0.5 m model).
    pub plane_min_deviation: f64,
    /// Penalty stiffness of a plane per vertex, N/m (default 1e5, the paper's κ₃).
    pub plane_stiffness_n_per_m: f64,
    /// At most this many planes (default 4).
    pub max_planes: usize,
    /// A plate is kept only if it lowers M_d by at least this fraction of its
    /// value before the plate (default 0.05).
    pub plane_min_improvement: f64,

    /// At most this many strings (default 4).
    pub max_strings: usize,
    /// A string is kept only if it lowers M_d by at least this fraction of its
    /// value before the string (default 0.02).
    pub string_min_improvement: f64,
    /// Shortest string, in units of D (default 0.05): an attachment closer to the
    /// frame makes a cord too stiff to set and is not a candidate.
    pub string_min_length: f64,
    /// Smallest distance between two attachments, in units of D (default 0.1).
    pub string_min_spacing: f64,
    /// The cord of the strings.
    pub string_cord: Cord,

    /// At most this many cables (default 2).
    pub max_cables: usize,
    /// Level sets per height direction for the loop candidates (default 48).
    pub cable_levels: usize,
    /// A neck's loop must be shorter than the longest loop on each side of it
    /// along its Reeb-graph arc by at least this fraction (default 0.05).
    pub cable_neck_depth: f64,
    /// Smallest mean positive stretch Σ(|ē| − |ê|)⁺ / L of a candidate loop on
    /// the unsupported shape, dimensionless (default 1e-4).
    pub cable_min_stretch: f64,
    /// A cable is kept only if it lowers M_d by at least this fraction (default 0.005).
    pub cable_min_improvement: f64,
    /// The cord of the cables.
    pub cable_cord: Cord,

    /// Accepted optimizer iterations of the re-optimization after each support
    /// (default 4).
    pub reoptimize_iterations: usize,
    /// What ranks the candidate supports (default [`Aim::Deviation`]).
    pub aim: Aim,
    /// A candidate is aimed at by the statics only when the unbalanced load it
    /// would serve reaches this share of the total load (dimensionless, default
    /// 0.01; [`super::aim`]).
    pub statics_min_share: f64,

    /// Forward solves of the re-optimization after each support, trials included
    /// (default 12).
    pub reoptimize_forward_solves: usize,
}

/// What ranks the candidate supports of [`super::place_supports`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Aim {
    /// The deviation of the shape alone (the paper's heuristics).
    Deviation,
    /// The statics of the target first ([`super::aim`]): each round tries the
    /// candidate where the unbalanced load says, then the deviation's own.
    Statics,
}

impl Aim {
    /// Its name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Aim::Deviation => "deviation",
            Aim::Statics => "statics",
        }
    }
}

impl std::fmt::Display for Aim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Aim {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        [Aim::Deviation, Aim::Statics]
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| format!("unknown support aim {s:?} (deviation or statics)"))
    }
}

impl Default for SupportOptions {
    fn default() -> Self {
        Self {
            planes: true,
            strings: true,
            cables: true,
            plane_vsa_error: 0.01,
            plane_flatness: 0.004,
            plane_min_area: 0.04,
            plane_min_deviation: 0.006,
            plane_stiffness_n_per_m: 1e5,
            max_planes: 4,
            plane_min_improvement: 0.05,
            max_strings: 4,
            string_min_improvement: 0.02,
            string_min_length: 0.05,
            string_min_spacing: 0.1,
            string_cord: Cord::polyester_1_5mm(),
            max_cables: 2,
            cable_levels: 48,
            cable_neck_depth: 0.05,
            cable_min_stretch: 1e-4,
            cable_min_improvement: 0.005,
            cable_cord: Cord::polyester_1_5mm(),
            reoptimize_iterations: 4,
            reoptimize_forward_solves: 12,
            aim: Aim::Deviation,
            statics_min_share: 0.01,
        }
    }
}

impl SupportOptions {
    /// No supports at all (`--no-supports`).
    pub fn none() -> Self {
        Self {
            planes: false,
            strings: false,
            cables: false,
            ..Self::default()
        }
    }

    /// The first option out of range, as (name, value).
    pub fn invalid(&self) -> Option<(&'static str, f64)> {
        let positive = [
            ("plane_vsa_error", self.plane_vsa_error),
            ("plane_flatness", self.plane_flatness),
            ("plane_stiffness_n_per_m", self.plane_stiffness_n_per_m),
            ("string_min_length", self.string_min_length),
            ("string_cord.diameter_m", self.string_cord.diameter_m),
            ("string_cord.modulus_pa", self.string_cord.modulus_pa),
            ("cable_cord.diameter_m", self.cable_cord.diameter_m),
            ("cable_cord.modulus_pa", self.cable_cord.modulus_pa),
        ];
        let non_negative = [
            ("plane_min_area", self.plane_min_area),
            ("plane_min_deviation", self.plane_min_deviation),
            ("plane_min_improvement", self.plane_min_improvement),
            ("string_min_improvement", self.string_min_improvement),
            ("string_min_spacing", self.string_min_spacing),
            ("cable_neck_depth", self.cable_neck_depth),
            ("cable_min_stretch", self.cable_min_stretch),
            ("cable_min_improvement", self.cable_min_improvement),
            ("statics_min_share", self.statics_min_share),
        ];
        positive
            .into_iter()
            .find(|(_, v)| !(v.is_finite() && *v > 0.0))
            .or_else(|| {
                non_negative
                    .into_iter()
                    .find(|(_, v)| !(v.is_finite() && *v >= 0.0))
            })
            .or_else(|| {
                (self.cable_levels < 3).then_some(("cable_levels", self.cable_levels as f64))
            })
            .or_else(|| {
                (self.reoptimize_forward_solves == 0).then_some(("reoptimize_forward_solves", 0.0))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rig_cord_stiffness_is_that_of_a_1_5mm_polyester_braid() {
        let ea = Cord::polyester_1_5mm().ea_n();
        assert!((ea - 8835.7).abs() < 1.0, "EA = {ea} N");
    }

    #[test]
    fn defaults_are_valid_and_a_bad_value_is_named() {
        assert_eq!(SupportOptions::default().invalid(), None);
        let o = SupportOptions {
            plane_min_area: f64::NAN,
            ..SupportOptions::default()
        };
        assert_eq!(o.invalid().map(|x| x.0), Some("plane_min_area"));
    }
}
