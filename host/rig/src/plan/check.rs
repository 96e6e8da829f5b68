//! The content checks of a plan: finite numbers, unit directions, oriented polygons,
//! positive lengths, non-negative loads, unique ids — each problem named by its JSON
//! path.

use std::collections::BTreeSet;

use super::{Attachment, PlanIssue, RigPlan};

impl RigPlan {
    /// Every problem with the content: non-finite numbers, non-unit directions,
    /// degenerate polygons, non-positive lengths, negative tensions, duplicate ids.
    pub fn check(&self) -> Vec<PlanIssue> {
        let mut c = Checker::default();
        c.unit("frame.d", self.frame.d);
        c.unit("frame.x_axis", self.frame.x_axis);
        c.orthogonal("frame.x_axis", self.frame.x_axis, self.frame.d);
        c.finite3("frame.origin_design_m", self.frame.origin_design_m);
        c.finite("frame.base_z_m", self.frame.base_z_m);
        if self.frame.base_z_m >= 0.0 {
            c.issue("frame.base_z_m", "must be below the suspension (negative)");
        }
        for (i, p) in self.suspension.points_m.iter().enumerate() {
            c.finite3(&format!("suspension.points_m[{i}]"), *p);
        }
        c.polygon("suspension.polygon_m", &self.suspension.polygon_m);
        c.finite("fill.level_m", self.fill.level_m);
        c.non_negative("fill.volume_m3", self.fill.volume_m3);
        c.positive("fill.density_kg_m3", self.fill.density_kg_m3);
        c.non_negative("fill.mass_kg", self.fill.mass_kg);
        c.positive("fill.pour_rate_m3_s", self.fill.pour_rate_m3_s);
        c.non_negative("fill.fill_head_m", self.fill.fill_head_m);
        let mut ids = BTreeSet::new();
        for (i, s) in self.strings.iter().enumerate() {
            let at = format!("strings[{i}]");
            c.id(&at, &s.id, &mut ids);
            c.finite3(&format!("{at}.anchor_m"), s.anchor_m);
            c.attachment(&format!("{at}.attachment"), &s.attachment);
            c.positive(&format!("{at}.unloaded_length_m"), s.unloaded_length_m);
            c.non_negative(&format!("{at}.tension_full_n"), s.tension_full_n);
            for (k, t) in s.tension_by_fill_n.iter().enumerate() {
                let field = format!("{at}.tension_by_fill_n[{k}]");
                match t {
                    Some(t) => c.non_negative(&field, *t),
                    // Full fill is the design's own equilibrium: always known.
                    None if k + 1 == s.tension_by_fill_n.len() => {
                        c.issue(&field, "the full-fill tension must be given");
                    }
                    None => {}
                }
            }
        }
        for (i, p) in self.planes.iter().enumerate() {
            let at = format!("planes[{i}]");
            c.id(&at, &p.id, &mut ids);
            c.finite3(&format!("{at}.origin_m"), p.origin_m);
            c.unit(&format!("{at}.normal"), p.normal);
            c.unit(&format!("{at}.u_axis"), p.u_axis);
            c.orthogonal(&format!("{at}.u_axis"), p.u_axis, p.normal);
            c.polygon(&format!("{at}.extent_m"), &p.extent_m);
            c.positive(&format!("{at}.height_above_base_m"), p.height_above_base_m);
            c.non_negative(&format!("{at}.load_full_n"), p.load_full_n);
        }
        for (i, k) in self.cables.iter().enumerate() {
            let at = format!("cables[{i}]");
            c.id(&at, &k.id, &mut ids);
            if k.loop_points.len() < 3 {
                c.issue(
                    &format!("{at}.loop_points"),
                    "a loop needs at least 3 points",
                );
            }
            for (j, a) in k.loop_points.iter().enumerate() {
                c.attachment(&format!("{at}.loop_points[{j}]"), a);
            }
            c.positive(&format!("{at}.rest_length_m"), k.rest_length_m);
            c.non_negative(&format!("{at}.tension_full_n"), k.tension_full_n);
        }
        c.issues
    }
}

/// Collects [`PlanIssue`]s.
#[derive(Default)]
struct Checker {
    issues: Vec<PlanIssue>,
}

impl Checker {
    fn issue(&mut self, field: &str, problem: &str) {
        self.issues.push(PlanIssue {
            field: field.to_string(),
            problem: problem.to_string(),
        });
    }

    fn finite(&mut self, field: &str, v: f64) -> bool {
        if v.is_finite() {
            true
        } else {
            self.issue(field, &format!("{v} is not a finite number"));
            false
        }
    }

    fn finite3(&mut self, field: &str, v: [f64; 3]) -> bool {
        v.iter().all(|x| x.is_finite()) || {
            self.issue(field, &format!("{v:?} has a non-finite component"));
            false
        }
    }

    fn positive(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v <= 0.0 {
            self.issue(field, &format!("{v} must be positive"));
        }
    }

    fn non_negative(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v < 0.0 {
            self.issue(field, &format!("{v} must not be negative"));
        }
    }

    fn unit(&mut self, field: &str, v: [f64; 3]) {
        if self.finite3(field, v) {
            let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (n - 1.0).abs() > 1e-6 {
                self.issue(field, &format!("must be a unit vector (length {n})"));
            }
        }
    }

    fn orthogonal(&mut self, field: &str, a: [f64; 3], b: [f64; 3]) {
        let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        if dot.abs() > 1e-6 {
            self.issue(field, &format!("must be orthogonal (dot product {dot})"));
        }
    }

    fn polygon(&mut self, field: &str, pts: &[[f64; 2]]) {
        if pts.len() < 3 {
            self.issue(field, "a polygon needs at least 3 corners");
            return;
        }
        if pts.iter().flatten().any(|x| !x.is_finite()) {
            self.issue(field, "has a non-finite coordinate");
            return;
        }
        let twice_area: f64 = (0..pts.len())
            .map(|i| {
                let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum();
        if twice_area <= 0.0 {
            self.issue(
                field,
                "must be counter-clockwise with positive area (seen from above / along the normal)",
            );
        }
    }

    fn attachment(&mut self, field: &str, a: &Attachment) {
        if a.panel_point_m.iter().any(|x| !x.is_finite()) {
            self.issue(
                &format!("{field}.panel_point_m"),
                "has a non-finite coordinate",
            );
        }
        self.finite3(&format!("{field}.point_m"), a.point_m);
    }

    fn id(&mut self, at: &str, id: &str, seen: &mut BTreeSet<String>) {
        if id.trim().is_empty() {
            self.issue(&format!("{at}.id"), "must not be empty");
        } else if !seen.insert(id.to_string()) {
            self.issue(&format!("{at}.id"), &format!("duplicate id {id:?}"));
        }
    }
}
