//! The texts of plan's checks on the optimizer's result: the report rows and
//! warnings of the robustness check and its walk-back, of the pour check, and of a
//! start that ended closer to the target than the chosen one.

use crate::design::optimize::figures::Deviation;
use crate::design::optimize::robust::WalkBack;
use crate::design::optimize::search::RunSummary;

/// A warning when a start other than the chosen one (the first, best by the
/// objective) ended with a smaller largest deviation: the objective also weighs
/// suspension stability, seams and spans, so the user should know the closer
/// match exists and what it costs.
pub fn closer_start_warning(runs: &[RunSummary]) -> Option<String> {
    let chosen = runs.first()?.deviation?;
    let (run, d) = runs[1..]
        .iter()
        .filter_map(|r| r.deviation.map(|d| (r, d)))
        .min_by(|a, b| a.1.max_rel_diag.total_cmp(&b.1.max_rel_diag))?;
    (d.max_rel_diag < chosen.max_rel_diag).then(|| {
        let [x, y, z] = run.start;
        let why = if run.robust == Some(false) && runs[0].robust == Some(true) {
            format!(
                "but its design lies near a snap-through and the chosen one does not (objective {:.4e} against {:.4e})",
                run.objective, runs[0].objective
            )
        } else {
            format!(
                "but with a higher objective ({:.4e} against {:.4e}): the objective also weighs suspension stability, seams and spans",
                run.objective, runs[0].objective
            )
        };
        format!(
            "the start from d₀ ({x:+.2}, {y:+.2}, {z:+.2}) ended closer to the target (max {:.2} %, mean {:.2} %) than the chosen design (max {:.2} %, mean {:.2} %), {why}",
            100.0 * d.max_rel_diag,
            100.0 * d.mean_rel_diag,
            100.0 * chosen.max_rel_diag,
            100.0 * chosen.mean_rel_diag,
        )
    })
}

/// A case whose capped solve did not settle, as a clause: its move is unknown.
fn unsettled(c: &crate::design::robustness::Case) -> String {
    format!(
        "{} does not settle within {} (it snaps; its move was not solved)",
        c.description,
        crate::design::robustness::newton_iterations(
            c.iteration_cap.unwrap_or(c.newton_iterations)
        )
    )
}

/// The first flagged case of `r` as a clause: what moves the fabric how far
/// against the linear prediction.
fn flagged_move(r: &crate::design::robustness::Robustness) -> String {
    r.cases
        .iter()
        .find_map(|c| {
            if c.unsettled {
                return Some(unsettled(c));
            }
            let m = c.response.as_ref().filter(|_| c.near_fold)?;
            let linear = c
                .linear_move_m
                .map_or("no linear prediction".to_string(), |l| {
                    format!("{:.2} mm predicted", l * 1e3)
                });
            Some(format!(
                "{} moves it {:.2} mm against {linear}{}",
                c.description,
                m.max_move_m * 1e3,
                if m.stable {
                    ""
                } else {
                    ", to an unstable equilibrium"
                }
            ))
        })
        .unwrap_or_else(|| "a perturbed load leaves its branch".into())
}

/// The optimizer's robustness check as one report row (None when it did not run).
pub fn walk_back_line(w: &WalkBack) -> Option<String> {
    if let Some(e) = &w.error {
        return Some(format!("not checked: {e}"));
    }
    let robust = w.robust()?;
    let checked = match w.checked {
        1 => "1 design checked".to_string(),
        n => format!("{n} designs checked"),
    };
    let seams = if w.seams_fallback {
        " with the seams as optimized, not equalized,"
    } else {
        ""
    };
    Some(match (&w.dropped, robust) {
        (Some(d), true) => format!(
            "passes{seams} after {} dropped ({checked}; the dropped design: max {:.2} mm, mean {:.2} mm, {})",
            match w.walked_back {
                1 => "the last iteration was".to_string(),
                n => format!("the last {n} iterations were"),
            },
            d.deviation.max_m * 1e3,
            d.deviation.mean_m * 1e3,
            flagged_move(&d.robustness)
        ),
        (_, true) => format!("passes{} ({checked})", seams.trim_end_matches(',')),
        (_, false) => format!(
            "near a snap-through, no earlier iterate passes ({checked}): {}",
            w.robustness.as_ref().map_or(String::new(), flagged_move)
        ),
    })
}

/// The warning due when the optimizer had to walk back, or found no iterate
/// that passes its robustness check.
pub fn walk_back_warning(w: &WalkBack, optimized: &Deviation) -> Option<String> {
    if let Some(e) = &w.error {
        return Some(format!(
            "the robustness check of the optimized design could not run ({e}): whether it lies near a snap-through is unknown"
        ));
    }
    match (&w.dropped, w.robust()?) {
        (Some(d), true) => Some(format!(
            "{}: {} near a snap-through ({}); the design returned is the newest earlier iterate that passes the robustness check (max {:.2} % instead of {:.2} %, mean {:.2} % instead of {:.2} % of the diagonal)",
            match w.walked_back {
                1 => "the last iteration was dropped".to_string(),
                n => format!("the last {n} iterations were dropped"),
            },
            if w.walked_back == 1 { "it lies" } else { "they lie" },
            flagged_move(&d.robustness),
            100.0 * optimized.max_rel_diag,
            100.0 * d.deviation.max_rel_diag,
            100.0 * optimized.mean_rel_diag,
            100.0 * d.deviation.mean_rel_diag
        )),
        (_, true) => None,
        (_, false) => Some(format!(
            "the optimized design lies near a snap-through ({}) and {}: it is returned as optimized; a cast may not match the prediction",
            w.robustness.as_ref().map_or(String::new(), flagged_move),
            match w.checked.saturating_sub(1) {
                0 => "no earlier iterate was checked".to_string(),
                1 => "the one earlier iterate checked does not pass either".to_string(),
                n => format!("none of the {n} earlier iterates checked passes"),
            }
        )),
    }
}

/// The warning due when the walk-back's fallback leaves the seams as
/// optimized ([`WalkBack::seams_fallback`]); `mismatch_m` is the largest seam
/// mismatch written, m.
pub fn seams_fallback_warning(w: &WalkBack, mismatch_m: f64) -> String {
    let cause = w
        .equalized_check
        .as_ref()
        .map_or("its check could not run".to_string(), flagged_move);
    format!(
        "the seams are written as optimized, not equalized: their sides differ by up to {:.2} mm, to be eased in when sewing; with equal seams no iterate checked passes the robustness check ({} designs checked; the one written, equalized: {cause})",
        mismatch_m * 1e3,
        w.checked
    )
}

/// The pour check in one line: where the poured shape ends against the
/// prediction, and how it misses the target.
pub fn pour_line(p: &crate::design::pour::Pour) -> String {
    match &p.poured {
        Some(e) => format!(
            "{} levels: ends {:.2} mm from the prediction at vertex {} ({:.0} % of the height), mean {:.2} mm; deviation max {:.2} %, mean {:.3} %{}",
            p.levels.len(),
            e.max_departure_m * 1e3,
            e.vertex,
            100.0 * e.height_fraction,
            e.mean_departure_m * 1e3,
            100.0 * e.deviation.max_rel_diag,
            100.0 * e.deviation.mean_rel_diag,
            if p.departs { ": another equilibrium" } else { "" }
        ),
        None => format!("level {} did not converge", p.levels.len()),
    }
}

/// One row per robustness case: the move, its linear prediction and where.
pub fn robustness_lines(r: &crate::design::robustness::Robustness) -> Vec<(String, String)> {
    r.cases
        .iter()
        .map(|c| {
            let value = match &c.response {
                Some(m) => format!(
                    "moves {:.2} mm (linear {}) at vertex {}, {:.0} % of the height{}",
                    m.max_move_m * 1e3,
                    c.linear_move_m
                        .map_or("n/a".to_string(), |l| format!("{:.2} mm", l * 1e3)),
                    m.vertex,
                    100.0 * m.height_fraction,
                    if c.near_fold {
                        ": near a snap-through"
                    } else {
                        ""
                    }
                ),
                None if c.unsettled => format!("{}: near a snap-through", unsettled(c)),
                None => format!(
                    "not solved: {}",
                    c.error.as_deref().unwrap_or("no equilibrium")
                ),
            };
            (format!("robustness {}", c.load), value)
        })
        .collect()
}

#[cfg(test)]
mod tests;
