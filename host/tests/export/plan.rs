//! The rig plan of a filled, hung design: built from a real forward solve,
//! round-tripped through the rig code's types, refused when tampered with.

use formwork::export::fill::volume_below;
use formwork::export::plan::{build_plan, fill_levels, PlanParams, PlanSource};
use formwork::mesh::primitives::icosphere;
use formwork::panels::{make_panels, PanelParams};
use formwork::physics::{
    top_vertices, Assembler, Hydrostatic, Load, Material, MembraneModel, Model, StringSupport,
    STANDARD_GRAVITY,
};
use formwork::rig::plan::{PlanError, RigPlan, FILL_FRACTIONS};
use formwork::solve::{residual_rel, NewtonParams, RelaxParams, Solver};
use nalgebra::{Point3, Vector2, Vector3};

/// The full-fill equilibrium of `model` from `x0` (residual asserted) and its plan.
fn solve_and_plan(
    name: &str,
    design: &formwork::model::Design,
    model: &Model,
    x0: &[Point3<f64>],
) -> (formwork::solve::Equilibrium, RigPlan) {
    let newton = NewtonParams::default();
    let mut solver = Solver::new(model).unwrap();
    let full = solver.solve(model, x0, &newton).unwrap();
    assert!(
        full.converged && full.residual_rel <= 1e-8,
        "residual {}",
        full.residual_rel
    );
    let plan = build_plan(
        &PlanSource {
            name,
            source_units: "m",
            design,
            model,
            full: &full.positions,
        },
        &mut solver,
        &newton,
        &PlanParams::default(),
    )
    .unwrap();
    (full, plan)
}

/// A sphere of radius 0.08 m hung by its top, filled to the top, with a string
/// pulling its side out towards an anchor beyond it (taut at rest), under
/// `membrane`; its design and the target positions.
fn hung_sphere_with_a_string(
    membrane: MembraneModel,
) -> (formwork::model::Design, Model, Vec<Point3<f64>>) {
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
    model.set_membrane_model(membrane);
    (design, model, x0)
}

#[test]
fn hung_sphere_plan_has_tensions_at_ten_fill_levels_and_round_trips() {
    let (design, model, x0) = hung_sphere_with_a_string(MembraneModel::StVK);
    let up = Vector3::z();
    let held = top_vertices(&x0, &up, 0.01);
    let top = x0.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let side = model.strings[0].attachment[0].0;
    let (full, plan) = solve_and_plan("sphere", &design, &model, &x0);
    let s = &plan.strings[0];
    eprintln!("tension by fill: {:?} N", s.tension_by_fill_n);
    // Every level of this taut sphere is computed.
    let t: Vec<f64> = s
        .tension_by_fill_n
        .iter()
        .map(|t| t.expect("every fill level computed"))
        .collect();
    assert!((t[9] - s.tension_full_n).abs() < 1e-12);
    assert!(
        s.tension_full_n > 0.0,
        "the string carries load at full fill"
    );
    assert!(t.iter().all(|t| t.is_finite() && *t >= 0.0));
    assert!(
        t[0] < s.tension_full_n,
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
    let future = text.replacen("\"schema_version\": 3", "\"schema_version\": 4", 1);
    assert_ne!(future, text, "the edit must hit");
    assert!(matches!(
        RigPlan::from_json(&future),
        Err(PlanError::UnknownVersion { found: 4, .. })
    ));
}

/// A design with a plane under it: the bag rests on a plate in a region of its
/// bottom; plan.json gives the plate's pose in the rig frame, an extent that covers
/// every vertex resting on it, its height above the frame base and its load.
#[test]
fn plane_support_of_a_design_is_posed_in_the_rig_frame() {
    use formwork::design::optimize::{OptimizeOptions, Problem};
    use formwork::rig::plan::PlaneSupport as PlanePlan;
    use nalgebra::Unit;

    let (mut design, _) = make_panels(&icosphere(0.08, 2), &PanelParams::default()).unwrap();
    let bottom = design
        .mesh
        .positions
        .iter()
        .map(|p| p[2])
        .fold(f64::INFINITY, f64::min);
    let plate_z = bottom + 0.002;
    // The plate's region: the vertices of the lower fifth, sorted as physics wants.
    let contact: Vec<usize> = (0..design.mesh.positions.len())
        .filter(|&v| design.mesh.positions[v][2] < bottom + 0.032)
        .collect();
    design.supports.planes.push(formwork::model::PlaneSupport {
        point: [0.0, 0.0, plate_z],
        normal: [0.0, 0.0, 1.0],
        stiffness: 2e4,
        contact: contact.clone(),
    });
    let options = OptimizeOptions::default();
    let problem = Problem::new(&design, options.physical.clone(), options.weights);
    let up = Unit::new_normalize(Vector3::z());
    let params = problem.params_of(&design, up);
    let model = problem.model(&params, &problem.suspended(&up)).unwrap();
    let x0 = design.mesh.to_trimesh().positions;
    let (full, plan) = solve_and_plan("sphere on a plate", &design, &model, &x0);
    assert_eq!(plan.planes.len(), 1);
    let PlanePlan {
        id,
        origin_m,
        normal,
        u_axis,
        extent_m,
        height_above_base_m,
        load_full_n,
    } = &plan.planes[0];
    assert_eq!(id, "L1");
    // d = z: the rig frame is the design frame shifted to the suspension centre.
    let o = plan.frame.origin_design_m;
    assert!((normal[2] - 1.0).abs() < 1e-12 && normal[0].abs() < 1e-12);
    assert!(u_axis[2].abs() < 1e-12 && (u_axis[0].hypot(u_axis[1]) - 1.0).abs() < 1e-12);
    assert!((origin_m[2] - (plate_z - o[2])).abs() < 1e-12);
    assert!((height_above_base_m - (origin_m[2] - plan.frame.base_z_m)).abs() < 1e-12);
    assert!(*height_above_base_m > 0.0, "the plate stands on the base");
    let lowest = full
        .positions
        .iter()
        .map(|p| p.z - o[2])
        .fold(f64::INFINITY, f64::min);
    assert!(plan.frame.base_z_m <= lowest - 0.1 + 1e-12);
    // Every vertex of the region within the contact distance lies inside the extent.
    let v_axis = [-u_axis[1], u_axis[0]];
    let (lo, hi) = extent_m.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), c| {
            (
                [lo[0].min(c[0]), lo[1].min(c[1])],
                [hi[0].max(c[0]), hi[1].max(c[1])],
            )
        },
    );
    assert_eq!(extent_m.len(), 4);
    let mut resting = 0;
    let mut pushed = 0.0;
    for &v in &contact {
        let p = full.positions[v];
        let gap = p.z - plate_z;
        pushed += 2e4 * (-gap).max(0.0);
        if gap <= PlanParams::default().contact_distance_m {
            resting += 1;
            let q = [p.x - o[0] - origin_m[0], p.y - o[1] - origin_m[1]];
            let (u, w) = (
                q[0] * u_axis[0] + q[1] * u_axis[1],
                q[0] * v_axis[0] + q[1] * v_axis[1],
            );
            assert!(
                u > lo[0] && u < hi[0] && w > lo[1] && w < hi[1],
                "vertex {v}"
            );
        }
    }
    assert!(
        resting >= 3,
        "the bag rests on the plate: {resting} vertices"
    );
    // Its load is the penalty forces of the region; set 2 mm above the unloaded
    // bottom, the plate carries part of the plaster's weight (set higher it lifts the
    // bag against the suspension and can carry more than the weight).
    assert!((load_full_n - pushed).abs() < 1e-9 * pushed);
    let weight = plan.fill.mass_kg * formwork::physics::STANDARD_GRAVITY;
    eprintln!(
        "plate: {resting} vertices resting, load {load_full_n:.2} N of {weight:.2} N plaster weight, height {:.1} mm above the base",
        height_above_base_m * 1e3
    );
    assert!(*load_full_n > 0.0 && *load_full_n < weight);
    let back = RigPlan::from_json(&plan.to_json()).unwrap();
    assert_eq!(back.planes, plan.clone().seal().planes);
}

/// Every partial fill level of the tension table is an equilibrium of its own
/// fill to the level tolerance, checked by an assembly of its own, and holds
/// its share of the full volume: on the tension-field sphere, whose string pulls
/// at the equator, so below half full it holds dry fabric above the liquid (the
/// levels where Newton hands over to the relaxation).
#[test]
fn every_partial_fill_level_is_an_equilibrium_holding_its_share() {
    let (_, model, x0) = hung_sphere_with_a_string(MembraneModel::TensionField);
    let Load::Hydrostatic(hy) = model.load else {
        unreachable!("the sphere is filled")
    };
    let newton = NewtonParams::default();
    let mut solver = Solver::new(&model).unwrap();
    let full = solver
        .solve_or_relax(&model, &x0, &newton, &RelaxParams::default())
        .unwrap();
    assert!(
        full.converged && full.residual_rel <= newton.tolerance,
        "full fill: residual {:.2e}",
        full.residual_rel
    );
    let params = PlanParams::default();
    let levels = fill_levels(&model, &full.positions, &mut solver, &newton, &params).unwrap();
    assert_eq!(levels.len(), FILL_FRACTIONS.len() - 1);
    let v_full = volume_below(&full.positions, &model.faces, &hy.up, hy.fill_level);
    let mut assembler = Assembler::new(&model);
    for (level, &f) in levels.iter().zip(&FILL_FRACTIONS) {
        let level = level
            .as_ref()
            .unwrap_or_else(|| panic!("{:.0} % fill not computed", 100.0 * f));
        assert_eq!(level.fraction, f);
        let mut partial = model.clone();
        partial.load = Load::Hydrostatic(Hydrostatic {
            fill_level: level.level_m,
            ..hy
        });
        let ev = assembler.evaluate(&partial, &level.positions, 1.0, None);
        let r = residual_rel(&assembler, &ev);
        eprintln!(
            "{:.0} %: residual {r:.2e} (reported {:.2e}), volume {:.4} of full, tension {:.3} N",
            100.0 * f,
            level.residual_rel,
            level.volume_m3 / v_full,
            model.strings[0].tension(&level.positions)
        );
        assert!(
            r <= params.level_tolerance && (r - level.residual_rel).abs() <= 1e-9 * r.max(1e-12),
            "{:.0} %: residual {r:.2e}, reported {:.2e}",
            100.0 * f,
            level.residual_rel
        );
        let held = volume_below(&level.positions, &model.faces, &hy.up, level.level_m);
        assert!((held - level.volume_m3).abs() <= 1e-12 * v_full);
        assert!(
            (held - f * v_full).abs() <= params.volume_tolerance * v_full,
            "{:.0} %: holds {:.4} of the full volume",
            100.0 * f,
            held / v_full
        );
    }
}
