//! The rig plan of a filled, hung design: built from a real forward solve,
//! round-tripped through the rig code's types, refused when tampered with.

use formwork::export::fill::volume_below;
use formwork::export::plan::{build_plan, PlanParams, PlanSource};
use formwork::mesh::primitives::icosphere;
use formwork::panels::{make_panels, PanelParams};
use formwork::physics::{
    top_vertices, Hydrostatic, Load, Material, Model, StringSupport, STANDARD_GRAVITY,
};
use formwork::rig::plan::{PlanError, RigPlan, FILL_FRACTIONS};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{Point3, Vector2, Vector3};

#[test]
fn hung_sphere_plan_has_tensions_at_ten_fill_levels_and_round_trips() {
    let mesh = icosphere(0.08, 2);
    let (design, _) = make_panels(&mesh, &PanelParams::default()).unwrap();
    let x0: Vec<Point3<f64>> = design
        .mesh
        .positions
        .iter()
        .map(|p| Point3::from(*p))
        .collect();
    let rest: Vec<[Vector2<f64>; 3]> = design
        .rest_triangles()
        .into_iter()
        .map(|t| t.map(|c| Vector2::new(c[0], c[1])))
        .collect();
    let up = Vector3::z();
    let held = top_vertices(&x0, &up, 0.01);
    let mut model = Model::new(
        &x0,
        design.mesh.faces.clone(),
        rest,
        &Material::cotton(),
        &held,
    )
    .unwrap();
    let top = x0.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    model
        .set_load(Load::Hydrostatic(Hydrostatic {
            density: 1600.0,
            gravity: STANDARD_GRAVITY,
            up,
            fill_level: top,
        }))
        .unwrap();
    // A string pulling the side out towards an anchor beyond it, taut at rest.
    let side = (0..x0.len())
        .max_by(|&a, &b| x0[a].x.total_cmp(&x0[b].x))
        .unwrap();
    let anchor = Vector3::new(0.25, 0.0, x0[side].z);
    let rest_len = 0.97 * (anchor - x0[side].coords).norm();
    model
        .add_string(StringSupport {
            anchor,
            attachment: vec![(side, 1.0)],
            rest_length_m: rest_len,
            ea_n: 2000.0,
        })
        .unwrap();
    let newton = NewtonParams::default();
    let mut solver = Solver::new(&model).unwrap();
    let full = solver.solve(&model, &x0, &newton).unwrap();
    assert!(
        full.converged && full.residual_rel <= 1e-8,
        "residual {}",
        full.residual_rel
    );

    let plan = build_plan(
        &PlanSource {
            name: "sphere",
            source_units: "m",
            design: &design,
            model: &model,
            full: &full.positions,
        },
        &mut solver,
        &newton,
        &PlanParams::default(),
    )
    .unwrap();
    let s = &plan.strings[0];
    eprintln!("tension by fill: {:?} N", s.tension_by_fill_n);
    assert!((s.tension_by_fill_n[9] - s.tension_full_n).abs() < 1e-12);
    assert!(
        s.tension_full_n > 0.0,
        "the string carries load at full fill"
    );
    assert!(s
        .tension_by_fill_n
        .iter()
        .all(|t| t.is_finite() && *t >= 0.0));
    assert!(
        s.tension_by_fill_n[0] < s.tension_full_n,
        "a nearly empty bag pulls less than a full one: {:?}",
        s.tension_by_fill_n
    );
    assert_eq!(FILL_FRACTIONS.len(), s.tension_by_fill_n.len());
    let v = volume_below(&full.positions, &model.faces, &up, top);
    assert!(
        (plan.fill.volume_m3 - v).abs() < 1e-15 && (plan.fill.mass_kg - 1600.0 * v).abs() < 1e-9
    );
    assert!(
        plan.fill.level_m.abs() < 0.011,
        "fill level at the suspension height: {}",
        plan.fill.level_m
    );
    assert!(plan.frame.base_z_m < -0.16);
    assert_eq!(plan.suspension.points_m.len(), held.len());
    let a = &s.attachment;
    assert!(design.panels[a.panel].sewn_vertices.contains(&side));

    let text = plan.to_json();
    let back = RigPlan::from_json(&text).unwrap();
    assert_eq!(back, plan.clone().seal());
    let tampered = text.replacen("\"unloaded_length_m\": ", "\"unloaded_length_m\": 1", 1);
    assert!(matches!(
        RigPlan::from_json(&tampered),
        Err(PlanError::Checksum { .. })
    ));
    let future = text.replacen("\"schema_version\": 1", "\"schema_version\": 2", 1);
    assert!(matches!(
        RigPlan::from_json(&future),
        Err(PlanError::UnknownVersion { found: 2, .. })
    ));
}
