//! The plans the rig's tests share — the host's unit and CLI tests, the HIL tests and
//! the benches of `formwork-tests` — so that every test speaks of the same ring
//! (built with the `fixtures` feature, or in the host's own unit tests).

use super::plan::*;

/// The pour duration [`ring_plan`] assumes, s: its `fill.pour_rate_m3_s` pours the
/// volume in this time.
pub const RING_POUR_S: f64 = 1.0;

/// A plan with `n` strings on a ring of radius 0.4 m, anchors 0.5 m above the
/// suspension; string i is `S{i+1}` with unloaded length 0.3 + 0.04·i m and full
/// tension 20 + 5·i N, rising quadratically with the fill; a pour of [`RING_POUR_S`]. No planes or cables (add
/// them with [`with_plane`] and [`with_cable`]). Sealed.
pub fn ring_plan(n: usize) -> RigPlan {
    let strings = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let (x, y) = (0.4 * a.cos(), 0.4 * a.sin());
            let full = 20.0 + 5.0 * i as f64;
            StringSupport {
                id: format!("S{}", i + 1),
                anchor_m: [x, y, 0.5],
                attachment: Attachment {
                    panel: i % 2,
                    panel_point_m: [0.1, 0.02 * i as f64],
                    point_m: [0.5 * x, 0.5 * y, -0.2],
                },
                unloaded_length_m: 0.3 + 0.04 * i as f64,
                tension_full_n: full,
                tension_by_fill_n: FILL_FRACTIONS.map(|f| Some(full * f * f)),
            }
        })
        .collect();
    RigPlan {
        schema_version: PLAN_SCHEMA_VERSION,
        checksum: String::new(),
        model: ModelInfo {
            name: format!("ring{n}"),
            source_units: "m".into(),
        },
        units: PlanUnits::Si,
        frame: RigFrame {
            d: [0.0, 0.0, 1.0],
            x_axis: [1.0, 0.0, 0.0],
            origin_design_m: [0.0, 0.0, 0.0],
            base_z_m: -1.0,
        },
        suspension: Suspension {
            points_m: vec![[0.2, 0.0, 0.0], [0.0, 0.2, 0.0], [-0.2, 0.0, 0.0]],
            polygon_m: vec![[0.2, 0.0], [0.0, 0.2], [-0.2, 0.0]],
        },
        fill: Fill {
            level_m: 0.0,
            volume_m3: 0.02,
            density_kg_m3: 1500.0,
            mass_kg: 30.0,
            pour_rate_m3_s: 0.02 / RING_POUR_S,
            fill_head_m: 0.0,
        },
        strings,
        planes: vec![],
        cables: vec![],
    }
    .seal()
}

/// The expected tensions of [`peaked_plan`]'s string at 10 %, 20 %, … 100 % fill, N:
/// rising to 15.2 N at 70 % and falling to 11.6 N at full fill, the tension it also
/// has at 44 %.
pub const PEAKED_TENSIONS_N: [f64; 10] = [1.8, 4.0, 6.6, 10.8, 12.6, 14.4, 15.2, 14.6, 13.2, 11.6];

/// [`ring_plan`]`(1)` whose one string's table is [`PEAKED_TENSIONS_N`]: a
/// non-monotone table, from which one reading cannot tell 44 % from full. Sealed.
pub fn peaked_plan() -> RigPlan {
    let mut plan = ring_plan(1);
    plan.model.name = "peaked".into();
    let s = &mut plan.strings[0];
    s.tension_by_fill_n = PEAKED_TENSIONS_N.map(Some);
    s.tension_full_n = PEAKED_TENSIONS_N[9];
    plan.seal()
}

/// `plan` assuming a pour of `seconds` s (`fill.pour_rate_m3_s` = volume / seconds).
/// Resealed.
pub fn with_pour_seconds(mut plan: RigPlan, seconds: f64) -> RigPlan {
    plan.fill.pour_rate_m3_s = plan.fill.volume_m3 / seconds;
    plan.seal()
}

/// `plan` with plane `P1` added under the ring's centre: a 0.2 m square 0.4 m above
/// the base (z = −0.6 m), carrying 50 N at full fill. Resealed.
pub fn with_plane(mut plan: RigPlan) -> RigPlan {
    plan.planes.push(PlaneSupport {
        id: "P1".into(),
        origin_m: [0.0, 0.0, -0.6],
        normal: [0.0, 0.0, 1.0],
        u_axis: [1.0, 0.0, 0.0],
        extent_m: vec![[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]],
        height_above_base_m: 0.4,
        load_full_n: 50.0,
    });
    plan.seal()
}

/// `plan` with cable `C1` added: a 0.3 m loop through three points on panels 1 and 0,
/// 3 N at full fill. Resealed.
pub fn with_cable(mut plan: RigPlan) -> RigPlan {
    let point = |panel, u: f64, z: f64| Attachment {
        panel,
        panel_point_m: [u, 0.1],
        point_m: [u, 0.05, z],
    };
    plan.cables.push(CableSupport {
        id: "C1".into(),
        loop_points: vec![
            point(1, 0.0, -0.2),
            point(1, 0.1, -0.2),
            point(0, 0.05, -0.25),
        ],
        rest_length_m: 0.3,
        tension_full_n: 3.0,
    });
    plan.seal()
}
