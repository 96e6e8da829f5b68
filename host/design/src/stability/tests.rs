//! Hanging stability on boxes and a sphere, its invariance to units and position, and
//! bad meshes or parameters rejected.

use super::*;
use formwork_mesh::primitives;

/// The closed box [0,a]×[0,b]×[0,c], outward.
fn block(a: f64, b: f64, c: f64) -> TriMesh {
    let mut m = primitives::cuboid(Vector3::new(a, b, c));
    m.translate(&Vector3::new(a, b, c).scale(0.5));
    m
}

fn where_(mesh: &TriMesh, keep: impl Fn(&Point3<f64>) -> bool) -> Vec<usize> {
    (0..mesh.positions.len())
        .filter(|&i| keep(&mesh.positions[i]))
        .collect()
}

#[test]
fn box_hung_from_its_top_face_is_fully_stable() {
    let mesh = block(0.4, 0.2, 0.3);
    let model = StabilityModel::new(&mesh, 0.02).unwrap();
    let s = model.evaluate(&Vector3::z_axis());
    assert_eq!(
        model.suspension_set(&Vector3::z_axis()),
        where_(&mesh, |p| p.z == 0.3)
    );
    assert!((s.phi - 1.0).abs() < 1e-12, "Φ = {}", s.phi);
    assert!((s.polygon_area - 0.08).abs() < 1e-12);
    let expect = (2.0f64 * 0.6).powi(2) / (4.0 * PI * 0.08);
    assert!((s.compactness - expect).abs() < 1e-12);
}

#[test]
fn box_hung_from_one_edge_is_unstable() {
    // Tilted 3° about y: the edge x = a, z = c leads the other top edge by
    // sin 3° = 0.052, more than ε = 2 % of the diagonal = 0.035.
    let mesh = block(1.0, 1.0, 1.0);
    let (s3, c3) = 3f64.to_radians().sin_cos();
    let d = Unit::new_normalize(Vector3::new(s3, 0.0, c3));
    let model = StabilityModel::new(&mesh, 0.02).unwrap();
    assert_eq!(
        model.suspension_set(&d),
        where_(&mesh, |p| p.x == 1.0 && p.z == 1.0)
    );
    let s = model.evaluate(&d);
    // Along the tilt axis t = (cos 3°, 0, −sin 3°) the edge sits at cos 3° − sin 3°,
    // the centre of mass at half that, the silhouette's far side at −sin 3°.
    let half = 0.5 * (c3 - s3);
    assert!((s.phi + half / (half + s3)).abs() < 1e-12, "Φ = {}", s.phi);
    assert!(s.weakest.x < -0.9, "weakest direction {}", s.weakest);
    assert_eq!(s.compactness, 1.0);
}

#[test]
fn sphere_is_equally_stable_every_way_up() {
    // A cap of height ε on a sphere of radius R has radius √(2Rε − ε²); the
    // silhouette is the great circle, so Φ ≈ √(2ε/R) (less the facets' error).
    let mesh = primitives::icosphere(1.0, 4);
    let model = StabilityModel::new(&mesh, 0.02).unwrap();
    let eps = model.epsilon() / 1.0;
    let expect = (2.0 * eps - eps * eps).sqrt();
    for d in FibonacciSphere::new(40).directions() {
        let s = model.evaluate(&Unit::new_unchecked(*d));
        assert!(
            (s.phi - expect).abs() < 0.25 * expect,
            "Φ({d}) = {} vs {expect}",
            s.phi
        );
        assert!(s.compactness < 1.6, "cap compactness {}", s.compactness);
    }
}

#[test]
fn silhouette_filter_changes_nothing() {
    let mut mesh = primitives::icosphere(0.3, 3);
    for (i, p) in mesh.positions.iter_mut().enumerate() {
        let w = 1.0 + 0.3 * ((i * 37 % 11) as f64 / 11.0);
        p.coords.component_mul_assign(&Vector3::new(w, 0.6, 1.0));
    }
    let model = StabilityModel::new(&mesh, 0.03).unwrap();
    assert!(model.hull_vertices.len() < mesh.positions.len());
    let mut full = model.clone();
    full.hull_vertices = (0..mesh.positions.len()).collect();
    for d in FibonacciSphere::new(200).directions() {
        let d = Unit::new_unchecked(*d);
        assert_eq!(model.evaluate(&d), full.evaluate(&d));
    }
}

#[test]
fn stability_does_not_depend_on_units_or_position() {
    let mesh = block(0.3, 0.5, 0.2);
    let mut moved = mesh.clone();
    moved.scale(1000.0);
    moved.translate(&Vector3::new(5.0, -2.0, 40.0));
    let d = Unit::new_normalize(Vector3::new(0.3, -0.1, 0.9));
    let a = StabilityModel::new(&mesh, 0.05).unwrap().evaluate(&d);
    let b = StabilityModel::new(&moved, 0.05).unwrap().evaluate(&d);
    assert!((a.phi - b.phi).abs() < 1e-9);
    assert_eq!(a.suspended, b.suspended);
}

#[test]
fn rejects_bad_meshes_and_parameters() {
    let empty = TriMesh::default();
    assert!(matches!(
        StabilityModel::new(&empty, 0.02),
        Err(StabilityError::Empty { .. })
    ));
    let mut nan = block(1.0, 1.0, 1.0);
    nan.positions[3].y = f64::NAN;
    assert!(matches!(
        StabilityModel::new(&nan, 0.02),
        Err(StabilityError::NonFinite(3))
    ));
    let mut inverted = block(1.0, 1.0, 1.0);
    inverted.flip();
    assert!(matches!(
        StabilityModel::new(&inverted, 0.02),
        Err(StabilityError::NoVolume { .. })
    ));
    let good = block(1.0, 1.0, 1.0);
    assert!(matches!(
        StabilityModel::new(&good, 0.0),
        Err(StabilityError::Parameter { .. })
    ));
}
