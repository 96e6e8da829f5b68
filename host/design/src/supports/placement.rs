//! The placement loop of [`place_supports`]: planes, then strings, then cables,
//! each candidate support run through the re-optimization and kept only when it
//! beats the reference configuration by the option's fraction. With
//! [`Aim::Statics`] the statics of the target ([`super::aim`]) proposes each
//! round's first candidate — the region, attachment or loop where the load no
//! tension can carry points the way that support pushes or pulls — and the
//! deviation's own candidate follows when that one is not kept; the same rule
//! keeps or drops both.

use super::aim::StaticsAim;
use super::options::Aim;
use super::{cables, planes, strings};
use super::{
    Attempt, Cast, ChainEnd, Kind, Outcome, Placement, Reoptimize, SupportError, SupportOptions,
};
use formwork_mesh::{Bvh, Topology};

/// Whether the newest support of `kind` in `model` (the last of its list)
/// exerts no force at `x`: a slack string or cable, a plate no vertex presses.
fn idle(kind: Kind, model: &formwork_physics::Model, x: &[nalgebra::Point3<f64>]) -> bool {
    match kind {
        Kind::String => model.strings.last().is_some_and(|s| s.tension(x) == 0.0),
        Kind::Cable => model.cables.last().is_some_and(|c| c.tension(x) == 0.0),
        Kind::Plane => model.planes.last().is_some_and(|p| {
            x.iter()
                .enumerate()
                .filter(|(v, _)| p.touches(*v))
                .all(|(_, xv)| p.vertex(&xv.coords).0 == 0.0)
        }),
    }
}

/// Whether `after` is worth keeping over `before`.
fn improves(before: &Outcome, after: &Outcome, min_improvement: f64) -> bool {
    after.equilibrium.converged
        && (!before.equilibrium.converged
            || after.deviation.sum_sq_m2 <= (1.0 - min_improvement) * before.deviation.sum_sq_m2)
}

struct Placer<'a> {
    cast: &'a Cast,
    reopt: &'a mut dyn Reoptimize,
    current: Outcome,
    /// `current` re-optimized once more without a new support, once computed.
    continued: Option<Outcome>,
    attempts: Vec<Attempt>,
    chain_runs: usize,
    /// Where `current` stands on the unsupported chain (the unsupported
    /// configuration re-optimized again and again without a new support): its
    /// number of runs after the first, while no support has been kept.
    bare_runs: Option<usize>,
    /// That chain's converged runs after the first, in order, as far as the
    /// references computed them.
    bare_chain: Vec<Outcome>,
    /// What the run after the last of `bare_chain` is known to give.
    bare_chain_end: ChainEnd,
    /// `current` is its own re-optimization ([`Outcome::same_as`]): its
    /// reference needs no run.
    fixed: bool,
    /// The statics of the target, with [`Aim::Statics`] and when it solved.
    aim: Option<StaticsAim>,
}

impl Placer<'_> {
    /// What an attempt from `current` must beat: `current` itself when the
    /// re-optimization only solves, else `current` re-optimized once more
    /// without the support, so that a support is credited with what it does and
    /// not with the iterations its re-optimization adds.
    fn reference(&mut self) -> Result<Outcome, SupportError> {
        if !self.reopt.moves_design() {
            return Ok(self.current.clone());
        }
        if let Some(c) = &self.continued {
            return Ok(c.clone());
        }
        if self.fixed {
            return Ok(self.current.clone());
        }
        let previous = self.current.equilibrium.positions.clone();
        let c = self
            .cast
            .run(self.current.model.clone(), &previous, self.reopt)?;
        self.fixed = c.equilibrium.converged && c.same_as(&self.current);
        if self.bare_runs == Some(self.bare_chain.len()) && self.bare_chain_end == ChainEnd::Open {
            if self.fixed {
                self.bare_chain_end = ChainEnd::Fixed;
            } else if c.equilibrium.converged {
                self.bare_chain.push(c.clone());
            } else {
                self.bare_chain_end = ChainEnd::Diverged;
            }
        }
        self.continued = Some(c.clone());
        Ok(c)
    }

    /// Runs `model` (`current` with one more support); keeps it as current when
    /// it improves on [`Placer::reference`] by `min_improvement`. A rejected
    /// support still leaves the reference as current when that is better.
    fn attempt(
        &mut self,
        kind: Kind,
        at_vertex: usize,
        aimed_by: Aim,
        model: formwork_physics::Model,
        min_improvement: f64,
    ) -> Result<bool, SupportError> {
        let reference = self.reference()?;
        let previous = self.current.equilibrium.positions.clone();
        if idle(kind, &model, &previous) && idle(kind, &model, &reference.equilibrium.positions) {
            // A support that pulls or pushes neither where its run starts nor
            // where the run without it ends is taken to stay idle between
            // them: no force and no gradient for its own variables, so its run
            // would end where the reference does and cannot beat it.
            self.attempts.push(Attempt {
                kind,
                at_vertex,
                aimed_by,
                kept: false,
                idle: true,
                converged: reference.equilibrium.converged,
                rms_before_m: reference.deviation.rms_m,
                rms_after_m: reference.deviation.rms_m,
            });
            tracing::info!(
                ?kind,
                at_vertex,
                ?aimed_by,
                "support idle: not run, not kept"
            );
            if self.reopt.moves_design() && improves(&self.current, &reference, 0.0) {
                self.advance(reference, true);
            }
            return Ok(false);
        }
        let after = self.cast.run(model, &previous, self.reopt)?;
        let kept = improves(&reference, &after, min_improvement);
        self.attempts.push(Attempt {
            kind,
            at_vertex,
            aimed_by,
            kept,
            idle: false,
            converged: after.equilibrium.converged,
            rms_before_m: reference.deviation.rms_m,
            rms_after_m: after.deviation.rms_m,
        });
        tracing::info!(
            ?kind,
            at_vertex,
            ?aimed_by,
            kept,
            rms_mm = after.deviation.rms_m * 1e3,
            "support tried"
        );
        if kept {
            self.advance(after, false);
        } else if self.reopt.moves_design() && improves(&self.current, &reference, 0.0) {
            self.advance(reference, true);
        }
        Ok(kept)
    }

    /// Makes `to` the current configuration; `bare` when it is the current one
    /// re-optimized without a new support.
    fn advance(&mut self, to: Outcome, bare: bool) {
        self.current = to;
        self.continued = None;
        self.fixed &= bare;
        self.chain_runs += 1;
        self.bare_runs = self.bare_runs.filter(|_| bare).map(|k| k + 1);
    }

    /// One plate at a time, worst region first, each kept when it lowers M_d by
    /// `plane_min_improvement`; the candidates are re-ranked on the new shape.
    /// With the statics, the untried region (of at least τ_A) with the largest
    /// bulging load it serves comes first while one reaches the share.
    fn planes(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let topo = Topology::new(&self.cast.target)?;
        let regions = planes::planar_regions(&self.cast.target, &topo, opts);
        let min_area = opts.plane_min_area * self.cast.target.area();
        let mut tried: Vec<usize> = Vec::new();
        while self.current.model.planes.len() < opts.max_planes {
            let open = || (0..regions.len()).filter(|i| !tried.contains(i));
            let aimed = self.aim.as_ref().and_then(|aim| {
                open()
                    .filter(|&i| regions[i].area_m2 >= min_area)
                    .map(|i| (i, aim.bulging_over(&regions[i].vertices)))
                    .filter(|&(_, score)| aim.aims(score, opts.statics_min_share))
                    .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
                    .map(|(i, _)| i)
            });
            let (index, aimed_by) = match aimed {
                Some(i) => (i, Aim::Statics),
                None => {
                    let found = planes::plane_candidates(
                        self.cast,
                        open().map(|i| regions[i].clone()).collect(),
                        &self.current.residuals,
                        opts,
                    );
                    let Some(best) = found.into_iter().next() else {
                        break;
                    };
                    let i = regions.iter().position(|r| *r == best.region);
                    (i.unwrap_or(usize::MAX), Aim::Deviation)
                }
            };
            tried.push(index);
            let Some(region) = regions.get(index) else {
                break;
            };
            let mut model = self.current.model.clone();
            model.add_plane(planes::plane_support(region, opts.plane_stiffness_n_per_m))?;
            self.attempt(
                Kind::Plane,
                region.vertices[0],
                aimed_by,
                model,
                opts.plane_min_improvement,
            )?;
        }
        Ok(())
    }

    /// Strings one at a time while each is kept: per round the statics' attachment
    /// (the most falling load within the spacing), then, when that one is not kept
    /// or there is none, the one of the largest heuristic error.
    fn strings(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let bvh = Bvh::new(&self.cast.target);
        let radius = opts.string_min_spacing * self.cast.diagonal();
        let mut taken: Vec<usize> = self
            .current
            .model
            .strings
            .iter()
            .map(|s| s.attachment[0].0)
            .collect();
        'round: while self.current.model.strings.len() < opts.max_strings {
            let errors = strings::heuristic_errors(self.cast, &self.current.equilibrium.positions);
            let candidates = strings::string_candidates(self.cast, &bvh, &taken, opts);
            let aimed = self.aim.as_ref().and_then(|aim| {
                aim.best_string(
                    self.cast,
                    &candidates,
                    &taken,
                    radius,
                    opts.statics_min_share,
                )
            });
            let by_deviation =
                strings::best_attachment(&errors, &candidates).filter(|&v| Some(v) != aimed);
            let tries = [
                aimed.map(|v| (v, Aim::Statics)),
                by_deviation.map(|v| (v, Aim::Deviation)),
            ];
            for (v, aimed_by) in tries.into_iter().flatten() {
                let mut model = self.current.model.clone();
                model.add_string(strings::string_at(self.cast, v, &opts.string_cord))?;
                taken.push(v);
                if self.attempt(
                    Kind::String,
                    v,
                    aimed_by,
                    model,
                    opts.string_min_improvement,
                )? {
                    continue 'round;
                }
            }
            break;
        }
        self.drop_slack_strings()
    }

    /// Later strings can lift an earlier one's attachment until its cord goes
    /// slack; a slack string does nothing at full fill, so it is removed.
    fn drop_slack_strings(&mut self) -> Result<(), SupportError> {
        let x = &self.current.equilibrium.positions;
        let taut: Vec<_> = self
            .current
            .model
            .strings
            .iter()
            .filter(|s| s.tension(x) > 0.0)
            .cloned()
            .collect();
        if taut.len() == self.current.model.strings.len() {
            return Ok(());
        }
        let mut model = self.current.model.clone();
        model.strings = taut;
        let previous = self.current.equilibrium.positions.clone();
        let after = self.cast.run(model, &previous, self.reopt)?;
        if after.equilibrium.converged {
            self.advance(after, false);
        }
        Ok(())
    }

    /// Cables along the necks: with the statics, the loops whose bulging load
    /// reaches the share first (most first), then the rest by stretch.
    fn cables(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let candidates = cables::neck_candidates(&self.cast.target, opts);
        let ranked = cables::ranked_cables(
            self.cast,
            &candidates,
            &self.current.equilibrium.positions,
            opts,
        );
        let mut order: Vec<(Aim, cables::LoopCandidate)> = Vec::new();
        if let Some(aim) = &self.aim {
            let mut aimed: Vec<(f64, &cables::LoopCandidate)> = candidates
                .iter()
                .filter(|c| c.vertices.iter().any(|&v| !self.cast.model.fixed[v]))
                .map(|c| (aim.bulging_over(&c.vertices), c))
                .filter(|(score, _)| aim.aims(*score, opts.statics_min_share))
                .collect();
            aimed.sort_by(|a, b| b.0.total_cmp(&a.0));
            order.extend(aimed.into_iter().map(|(_, c)| (Aim::Statics, c.clone())));
        }
        for (_, c) in ranked {
            if !order.iter().any(|(_, o)| o.vertices == c.vertices) {
                order.push((Aim::Deviation, c));
            }
        }
        for (aimed_by, c) in order.into_iter().take(opts.max_cables + 2) {
            if self.current.model.cables.len() >= opts.max_cables {
                break;
            }
            let mut model = self.current.model.clone();
            model.add_cable(cables::cable_of(&c, &opts.cable_cord))?;
            self.attempt(
                Kind::Cable,
                c.vertices[0],
                aimed_by,
                model,
                opts.cable_min_improvement,
            )?;
        }
        Ok(())
    }
}

/// Places supports on `cast` (planes, then strings, then cables), re-optimizing
/// with `reopt` after each, and returns the unsupported and supported designs.
pub fn place_supports(
    cast: &Cast,
    opts: &SupportOptions,
    reopt: &mut dyn Reoptimize,
) -> Result<Placement, SupportError> {
    if let Some((name, value)) = opts.invalid() {
        return Err(SupportError::Option { name, value });
    }
    let unsupported = cast.run(cast.model.clone(), &cast.start, reopt)?;
    let mut p = Placer {
        cast,
        reopt,
        current: unsupported.clone(),
        continued: None,
        attempts: Vec::new(),
        chain_runs: 0,
        bare_runs: Some(0),
        bare_chain: Vec::new(),
        bare_chain_end: ChainEnd::Open,
        fixed: false,
        aim: (opts.aim == Aim::Statics && (opts.planes || opts.strings || opts.cables))
            .then(|| StaticsAim::of(cast))
            .flatten(),
    };
    if opts.planes && opts.max_planes > 0 {
        p.planes(opts)?;
    }
    if opts.strings {
        p.strings(opts)?;
    }
    if opts.cables && opts.max_cables > 0 {
        p.cables(opts)?;
    }
    Ok(Placement {
        unsupported,
        supported: p.current,
        attempts: p.attempts,
        chain_runs: p.chain_runs,
        unsupported_chain: p.bare_chain,
        unsupported_chain_end: p.bare_chain_end,
    })
}
