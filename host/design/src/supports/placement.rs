//! The placement loop of [`place_supports`]: planes, then strings, then cables,
//! each candidate support run through the re-optimization and kept only when it
//! beats the reference configuration by the option's fraction.

use super::{cables, planes, strings};
use super::{Attempt, Cast, Kind, Outcome, Placement, Reoptimize, SupportError, SupportOptions};
use formwork_mesh::{Bvh, Topology};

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
        let previous = self.current.equilibrium.positions.clone();
        let c = self
            .cast
            .run(self.current.model.clone(), &previous, self.reopt)?;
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
        model: formwork_physics::Model,
        min_improvement: f64,
    ) -> Result<bool, SupportError> {
        let reference = self.reference()?;
        let previous = self.current.equilibrium.positions.clone();
        let after = self.cast.run(model, &previous, self.reopt)?;
        let kept = improves(&reference, &after, min_improvement);
        self.attempts.push(Attempt {
            kind,
            at_vertex,
            kept,
            converged: after.equilibrium.converged,
            rms_before_m: reference.deviation.rms_m,
            rms_after_m: after.deviation.rms_m,
        });
        tracing::info!(
            ?kind,
            at_vertex,
            kept,
            rms_mm = after.deviation.rms_m * 1e3,
            "support tried"
        );
        if kept {
            self.advance(after);
        } else if self.reopt.moves_design() && improves(&self.current, &reference, 0.0) {
            self.advance(reference);
        }
        Ok(kept)
    }

    fn advance(&mut self, to: Outcome) {
        self.current = to;
        self.continued = None;
        self.chain_runs += 1;
    }

    /// One plate at a time, worst region first, each kept when it lowers M_d by
    /// `plane_min_improvement`; the candidates are re-ranked on the new shape.
    fn planes(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let topo = Topology::new(&self.cast.target)?;
        let regions = planes::planar_regions(&self.cast.target, &topo, opts);
        let mut tried: Vec<usize> = Vec::new();
        while self.current.model.planes.len() < opts.max_planes {
            let open = regions
                .iter()
                .enumerate()
                .filter(|(i, _)| !tried.contains(i))
                .map(|(_, r)| r.clone())
                .collect();
            let found = planes::plane_candidates(self.cast, open, &self.current.residuals, opts);
            let Some(best) = found.into_iter().next() else {
                break;
            };
            let index = regions
                .iter()
                .position(|r| *r == best.region)
                .unwrap_or(usize::MAX);
            tried.push(index);
            let mut model = self.current.model.clone();
            model.add_plane(planes::plane_support(
                &best.region,
                opts.plane_stiffness_n_per_m,
            ))?;
            self.attempt(
                Kind::Plane,
                best.region.vertices[0],
                model,
                opts.plane_min_improvement,
            )?;
        }
        Ok(())
    }

    fn strings(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let bvh = Bvh::new(&self.cast.target);
        let mut taken: Vec<usize> = self
            .current
            .model
            .strings
            .iter()
            .map(|s| s.attachment[0].0)
            .collect();
        while self.current.model.strings.len() < opts.max_strings {
            let errors = strings::heuristic_errors(self.cast, &self.current.equilibrium.positions);
            let candidates = strings::string_candidates(self.cast, &bvh, &taken, opts);
            let Some(v) = strings::best_attachment(&errors, &candidates) else {
                break;
            };
            let mut model = self.current.model.clone();
            model.add_string(strings::string_at(self.cast, v, &opts.string_cord))?;
            taken.push(v);
            if !self.attempt(Kind::String, v, model, opts.string_min_improvement)? {
                break;
            }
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
            self.advance(after);
        }
        Ok(())
    }

    fn cables(&mut self, opts: &SupportOptions) -> Result<(), SupportError> {
        let candidates = cables::neck_candidates(&self.cast.target, opts);
        let ranked = cables::ranked_cables(
            self.cast,
            &candidates,
            &self.current.equilibrium.positions,
            opts,
        );
        for (_, c) in ranked.into_iter().take(opts.max_cables + 2) {
            if self.current.model.cables.len() >= opts.max_cables {
                break;
            }
            let mut model = self.current.model.clone();
            model.add_cable(cables::cable_of(&c, &opts.cable_cord))?;
            self.attempt(
                Kind::Cable,
                c.vertices[0],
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
    })
}
