//! Plans and rigs for the rig module's unit tests.

use super::plan::*;

/// A plan with `n` strings on a ring of radius 0.4 m at anchor height 0.5 m and one
/// plane; string i is `S{i+1}`, its unloaded length 0.6 + 0.05·i m, its full tension
/// 20 + 5·i N growing quadratically with the fill.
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
                    panel: i % 3,
                    panel_point_m: [0.1, 0.05 * i as f64],
                    point_m: [0.5 * x, 0.5 * y, -0.2],
                },
                unloaded_length_m: 0.6 + 0.05 * i as f64,
                tension_full_n: full,
                tension_by_fill_n: FILL_FRACTIONS.map(|f| full * f * f),
            }
        })
        .collect();
    RigPlan {
        schema_version: PLAN_SCHEMA_VERSION,
        checksum: String::new(),
        model: ModelInfo {
            name: "ring".into(),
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
        },
        strings,
        planes: vec![PlaneSupport {
            id: "P1".into(),
            origin_m: [0.0, 0.0, -0.5],
            normal: [0.0, 0.0, 1.0],
            u_axis: [1.0, 0.0, 0.0],
            extent_m: vec![[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]],
            height_above_base_m: 0.5,
            load_full_n: 60.0,
        }],
        cables: vec![],
    }
    .seal()
}
