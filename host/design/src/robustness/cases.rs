//! The cases of the robustness check ([`super`]): the perturbed loads, what each
//! response records (m, SI throughout) and the warnings a flagged or failed case
//! gives.

use serde::Serialize;

use super::RobustnessOptions;
use formwork_physics::Hydrostatic;

/// The response to one perturbed load.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Case {
    /// The change, e.g. `density+2%` or `level-1%` (of the height).
    pub load: String,
    /// The same as a caster would say it, e.g. "2 % denser plaster".
    pub description: String,
    /// The perturbed density, kg/m³.
    pub density_kg_m3: f64,
    /// The perturbed fill level along up, m.
    pub fill_level_m: f64,
    /// Whether the perturbed solve reached its tolerance.
    pub converged: bool,
    /// Its relative force residual (NaN when it could not run).
    pub residual_rel: f64,
    /// Its Newton iterations.
    pub newton_iterations: usize,
    /// Largest vertex move of the linear prediction, m (None: H not positive
    /// definite, or its solve missed the tolerance).
    pub linear_move_m: Option<f64>,
    /// The solved response (absent when the solve failed).
    #[serde(flatten)]
    pub response: Option<Response>,
    /// Whether the response marks a nearby fold (module doc), or the capped
    /// solve did not settle.
    pub near_fold: bool,
    /// The Newton iterations the solve was allowed, at full load only (None:
    /// the full solve; [`super::RobustnessOptions::iteration_cap`]).
    pub iteration_cap: Option<usize>,
    /// Whether the capped solve did not settle within its cap: counted as a
    /// snap (`near_fold`), its move unknown (no response).
    pub unsettled: bool,
    /// Why the solve failed, if it did (a capped solve that does not settle is
    /// `unsettled`, not failed).
    pub error: Option<String>,
}

/// Where and how far a perturbed equilibrium moved from the design's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Response {
    /// Largest vertex move, m.
    pub max_move_m: f64,
    /// The same over the bounding-box diagonal of the design's equilibrium.
    pub max_move_rel_diag: f64,
    /// Largest distance between the solved and the predicted positions, m
    /// (None without a linear prediction).
    pub nonlinear_move_m: Option<f64>,
    /// The vertex that moves most.
    pub vertex: usize,
    /// Its position in the design's equilibrium, m.
    pub position_m: [f64; 3],
    /// Its height along up, 0 at the bottom and 1 at the top of the equilibrium.
    pub height_fraction: f64,
    /// Whether the perturbed equilibrium is strictly stable (its exact Hessian
    /// positive definite).
    pub stable: bool,
}

/// The responses of one design.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robustness {
    /// One per perturbation tried.
    pub cases: Vec<Case>,
    /// Whether any case is flagged.
    pub near_fold: bool,
}

/// A perturbation: its name, its description and the perturbed fill.
pub(super) struct Perturbation {
    pub name: String,
    pub description: String,
    pub fill: Hydrostatic,
}

/// The perturbations of `options` for fill `hy` and height `height` (m).
pub(super) fn perturbations(
    hy: &Hydrostatic,
    height: f64,
    o: &RobustnessOptions,
) -> Vec<Perturbation> {
    let pct = |f: f64| (1e4 * f).round() / 1e2;
    let mut out = Vec::new();
    if o.density_rel > 0.0 {
        let p = pct(o.density_rel);
        for (sign, word, s) in [('+', "denser", 1.0), ('-', "lighter", -1.0)] {
            out.push(Perturbation {
                name: format!("density{sign}{p}%"),
                description: format!("{p} % {word} plaster"),
                fill: Hydrostatic {
                    density: hy.density * (1.0 + s * o.density_rel),
                    ..*hy
                },
            });
        }
    }
    if o.level_rel > 0.0 {
        let drop = o.level_rel * height;
        out.push(Perturbation {
            name: format!("level-{}%", pct(o.level_rel)),
            description: format!(
                "stopping the pour {:.1} mm ({} % of the height) short of the rim",
                drop * 1e3,
                pct(o.level_rel)
            ),
            fill: Hydrostatic {
                fill_level: hy.fill_level - drop,
                ..*hy
            },
        });
    }
    out
}

/// "1 Newton iteration", "25 Newton iterations".
pub fn newton_iterations(n: usize) -> String {
    format!("{n} Newton iteration{}", if n == 1 { "" } else { "s" })
}

impl Robustness {
    /// One warning per flagged or failed case, e.g. "the design is near a
    /// snap-through: 2 % denser plaster moves the fabric 17.5 mm at vertex 812
    /// (40 % of the height) …".
    pub fn warnings(&self) -> Vec<String> {
        let flagged = |c: &Case, r: &Response| {
            let linear = match c.linear_move_m {
                Some(l) => format!("the linear response predicts {:.1} mm", l * 1e3),
                None => "no linear prediction: the design's own equilibrium is not strictly stable (its Hessian is not positive definite)".into(),
            };
            format!(
                "the design is near a snap-through: {} moves the fabric {:.1} mm at vertex {} ({:.0} % of the height; {linear}){}; a cast may not match the prediction",
                c.description,
                r.max_move_m * 1e3,
                r.vertex,
                100.0 * r.height_fraction,
                if r.stable { "" } else { " to an equilibrium that is not stable" }
            )
        };
        let unsettled = |c: &Case| {
            format!(
                "the design is near a snap-through: under {} the fabric did not settle within {} from the design's equilibrium (a smooth response settles in a few), so it leaves its branch; how far it moves was not solved; a cast may not match the prediction",
                c.description,
                newton_iterations(c.iteration_cap.unwrap_or(c.newton_iterations))
            )
        };
        let failed = |c: &Case, e: &str| {
            format!(
                "the robustness check could not solve the design under {} ({e}): how a cast responds to a small load change is unknown",
                c.description
            )
        };
        self.cases
            .iter()
            .filter_map(|c| match (&c.response, &c.error) {
                _ if c.unsettled => Some(unsettled(c)),
                (Some(r), _) if c.near_fold => Some(flagged(c, r)),
                (_, Some(e)) => Some(failed(c, e)),
                _ => None,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flagged_case(linear_move_m: Option<f64>) -> Robustness {
        Robustness {
            cases: vec![Case {
                load: "density-2%".into(),
                description: "2 % lighter plaster".into(),
                density_kg_m3: 1764.0,
                fill_level_m: 0.25,
                converged: true,
                residual_rel: 1e-8,
                newton_iterations: 28,
                linear_move_m,
                response: Some(Response {
                    max_move_m: 6.3e-4,
                    max_move_rel_diag: 8e-4,
                    nonlinear_move_m: None,
                    vertex: 2023,
                    position_m: [0.0; 3],
                    height_fraction: 0.58,
                    stable: false,
                }),
                near_fold: true,
                iteration_cap: None,
                unsettled: false,
                error: None,
            }],
            near_fold: true,
        }
    }

    #[test]
    fn a_flag_without_a_linear_prediction_says_why_instead_of_nan() {
        let w = flagged_case(None).warnings();
        assert_eq!(w.len(), 1);
        assert!(!w[0].contains("NaN"), "{}", w[0]);
        assert!(
            w[0].contains("own equilibrium is not strictly stable"),
            "{}",
            w[0]
        );
        assert!(
            w[0].contains("0.6 mm at vertex 2023 (58 % of the height"),
            "{}",
            w[0]
        );
        let w = flagged_case(Some(2e-4)).warnings();
        assert!(
            w[0].contains("the linear response predicts 0.2 mm"),
            "{}",
            w[0]
        );
    }
}
