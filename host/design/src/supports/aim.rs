//! Supports aimed by the statics of the target ([`formwork_physics::statics`]): where
//! no tension-only stress field on the target balances the load, and along which
//! direction, ranks the candidates beside the deviation of the shape.
//!
//! The statics gives per vertex the force rᵢ (N) that a tension-only membrane on the
//! target leaves unbalanced; a support must supply −rᵢ there. Each kind of support
//! supplies one sense only:
//!
//! - a string from the frame pulls its attachment up along d, so it serves the
//!   falling load uᵢ = max(0, −rᵢ·d) (the upper part of a round shape falling in);
//! - a plate holds the fabric's side of a flat region from outside, pushing along
//!   the inward normal −nᵢ, so it serves the bulging load oᵢ = max(0, rᵢ·nᵢ);
//! - a cable loop pulls its loop inward across a neck, so it also serves oᵢ.
//!
//! A string at vertex j holds the membrane around it, up to the attachments'
//! spacing R = `string_min_spacing`·D; its score is the falling load it serves,
//! weighted by a linear fall-off from the cord,
//!
//!   sⱼ = Σ_{|x̂ᵢ − x̂ⱼ| < R} uᵢ · (1 − |x̂ᵢ − x̂ⱼ|/R)   (N),
//!
//! over the vertices no attachment already taken lies within R of (those are
//! served). A plate's score is Σ oᵢ over its region, a cable's Σ oᵢ over its loop.
//! A candidate is aimed at only when its score reaches `statics_min_share` of the
//! total load Σ|fᵢ| on the free vertices: below that the statics sees nothing for
//! it to carry, and the deviation's own ranking decides.

use super::cast::Cast;
use formwork_physics::statics::{solve_statics, Statics, StaticsParams};
use formwork_physics::Load;

/// The statics of a cast's target at its hanging direction, held set and load,
/// reduced to what each kind of support can serve.
#[derive(Clone, Debug)]
pub struct StaticsAim {
    /// Per vertex the falling load uᵢ = max(0, −rᵢ·d), N.
    pub falling: Vec<f64>,
    /// Per vertex the bulging load oᵢ = max(0, rᵢ·nᵢ), N.
    pub bulging: Vec<f64>,
    /// Σ|fᵢ| over the free vertices, N.
    pub total_load_n: f64,
}

impl StaticsAim {
    /// The statics of `cast`'s target (its frame holds the model's fixed vertices,
    /// its load is the model's hydrostatic fill); None when the model carries no
    /// hydrostatic load or the conic program cannot be solved (the reason is
    /// logged: placement then ranks by the deviation alone).
    pub fn of(cast: &Cast) -> Option<Self> {
        let Load::Hydrostatic(load) = cast.model.load else {
            return None;
        };
        let held: Vec<usize> = (0..cast.model.fixed.len())
            .filter(|&v| cast.model.fixed[v])
            .collect();
        let d = cast.up.into_inner();
        let rim = held
            .iter()
            .map(|&v| cast.target.positions[v].coords.dot(&d))
            .fold(f64::NEG_INFINITY, f64::max);
        let head = (load.fill_level - rim).max(0.0);
        match solve_statics(&cast.target, &held, &load, head, &StaticsParams::default()) {
            Ok(s) => Some(Self::from_statics(cast, &s)),
            Err(e) => {
                tracing::warn!("supports aimed by the deviation only: {e}");
                None
            }
        }
    }

    /// The falling and bulging loads of `statics` on `cast`'s target.
    pub fn from_statics(cast: &Cast, statics: &Statics) -> Self {
        let d = cast.up.into_inner();
        let normals = cast.target.vertex_normals();
        let falling = statics.residual.iter().map(|r| (-r.dot(&d)).max(0.0));
        let bulging = (statics.residual.iter().zip(&normals)).map(|(r, n)| r.dot(n).max(0.0));
        let total_load_n = (statics.load.iter().zip(&statics.held))
            .filter(|(_, h)| !**h)
            .map(|(f, _)| f.norm())
            .sum();
        Self {
            falling: falling.collect(),
            bulging: bulging.collect(),
            total_load_n,
        }
    }

    /// The string score sⱼ of every vertex in `candidates` (module doc), with the
    /// vertices within `radius_m` of an attachment in `taken` served.
    pub fn string_scores(
        &self,
        cast: &Cast,
        candidates: &[usize],
        taken: &[usize],
        radius_m: f64,
    ) -> Vec<f64> {
        let x = &cast.target.positions;
        let served = |i: usize| taken.iter().any(|&t| (x[i] - x[t]).norm() < radius_m);
        let open: Vec<usize> = (0..x.len())
            .filter(|&i| self.falling[i] > 0.0 && !served(i))
            .collect();
        candidates
            .iter()
            .map(|&j| {
                open.iter()
                    .map(|&i| {
                        let r = (x[i] - x[j]).norm();
                        if r < radius_m {
                            self.falling[i] * (1.0 - r / radius_m)
                        } else {
                            0.0
                        }
                    })
                    .sum()
            })
            .collect()
    }

    /// The candidate string attachment with the largest score, if it reaches
    /// `min_share` of the total load.
    pub fn best_string(
        &self,
        cast: &Cast,
        candidates: &[usize],
        taken: &[usize],
        radius_m: f64,
        min_share: f64,
    ) -> Option<usize> {
        let scores = self.string_scores(cast, candidates, taken, radius_m);
        (candidates.iter().zip(scores))
            .filter(|(_, s)| *s > 0.0 && *s >= min_share * self.total_load_n)
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(a.0)))
            .map(|(&j, _)| j)
    }

    /// The bulging load Σ oᵢ over `vertices` (a plate's region or a cable's loop), N.
    pub fn bulging_over(&self, vertices: &[usize]) -> f64 {
        vertices.iter().map(|&v| self.bulging[v]).sum()
    }

    /// Whether a bulging load `score` (N) is worth aiming a plate or cable at.
    pub fn aims(&self, score: f64, min_share: f64) -> bool {
        score > 0.0 && score >= min_share * self.total_load_n
    }
}
