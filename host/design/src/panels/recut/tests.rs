use super::*;
use formwork_mesh::{primitives, Bvh};

/// Labels of `mesh`'s faces by the side of the plane n·x = c their centroid is on:
/// a boundary along mesh edges, a staircase where the plane crosses them
/// diagonally.
fn halves(mesh: &TriMesh, n: Vector3<f64>, c: f64) -> Vec<usize> {
    (0..mesh.faces.len())
        .map(|f| {
            let p = mesh.corners(f);
            let centroid = (p[0].coords + p[1].coords + p[2].coords) / 3.0;
            usize::from(centroid.dot(&n) > c)
        })
        .collect()
}

/// The vertices of `mesh` on an edge between two labels.
fn boundary_vertices(mesh: &TriMesh, labels: &[usize]) -> Vec<usize> {
    let topo = Topology::new(mesh).unwrap();
    let mut out = Vec::new();
    for f in 0..mesh.faces.len() {
        for i in 0..3 {
            if let Some(g) = topo.face_neighbor(f, i) {
                if labels[g] != labels[f] {
                    out.push(mesh.faces[f][i]);
                    out.push(mesh.faces[f][(i + 1) % 3]);
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// Checks that `cut` is the surface of `mesh`: every vertex on it, every piece
/// inside its parent triangle and facing the same way, the pieces of every
/// triangle adding up to its area, a conforming 2-manifold.
fn assert_same_surface(mesh: &TriMesh, cut: &Recut) {
    let bvh = Bvh::new(mesh);
    for (v, p) in cut.mesh.positions.iter().enumerate() {
        let d = bvh.closest_point(mesh, p).unwrap().distance;
        assert!(d < 1e-12, "vertex {v} is {d} m off the surface");
        if v < mesh.positions.len() {
            assert_eq!(*p, mesh.positions[v]);
        }
    }
    let mut area = vec![0.0; mesh.faces.len()];
    for (f, &g) in cut.parent.iter().enumerate() {
        let a = cut.mesh.face_area(f);
        assert!(a > 0.0, "face {f} is degenerate");
        assert!(cut.mesh.face_normal(f).dot(&mesh.face_normal(g)) > 1.0 - 1e-9);
        area[g] += a;
    }
    for (g, a) in area.iter().enumerate() {
        let rel = (a - mesh.face_area(g)).abs() / mesh.face_area(g);
        assert!(
            rel < 1e-9,
            "face {g}: pieces {a}, triangle {}",
            mesh.face_area(g)
        );
    }
    let topo = Topology::new(&cut.mesh).unwrap();
    assert_eq!(topo.genus(), Topology::new(mesh).unwrap().genus());
    assert_eq!(
        topo.boundary_loops().len(),
        Topology::new(mesh).unwrap().boundary_loops().len()
    );
}

/// [`recut`] with the defaults and nothing held, checked to be the same surface
/// with all `count` regions.
fn checked_recut(mesh: &TriMesh, topo: &Topology, labels: &[usize], count: usize) -> Recut {
    let cut = recut(
        mesh,
        topo,
        labels,
        count,
        &RecutParams::default(),
        &Held::default(),
    )
    .unwrap();
    assert_same_surface(mesh, &cut);
    assert_eq!(cut.count, count);
    cut
}

#[test]
fn a_staircase_on_a_flat_grid_becomes_a_straight_cut_on_the_same_surface() {
    // A 0.2 m square of 20×20 cells cut by the line 0.35·x − y = −0.02 (a
    // staircase of 10 mm steps along the grid).
    let mesh = primitives::grid_square(0.2, 20);
    let topo = Topology::new(&mesh).unwrap();
    let n = Vector3::new(0.35, -1.0, 0.0).normalize();
    let c = n.dot(&Vector3::new(0.0, 0.02, 0.0));
    let labels = halves(&mesh, n, c);
    let cut = checked_recut(&mesh, &topo, &labels, 2);
    // Distance of the boundary from its least-squares line, away from the
    // grid's border (where the smoothing has neighbours on one side only).
    let off = |m: &TriMesh, labels: &[usize]| {
        let pts: Vec<(f64, f64)> = boundary_vertices(m, labels)
            .into_iter()
            .map(|v| m.positions[v])
            .filter(|p| p.x.abs() < 0.07)
            .map(|p| (p.x, p.y))
            .collect();
        let k = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), p| (a + p.0 / k, b + p.1 / k));
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let slope = sxy / sxx;
        pts.iter()
            .map(|p| (p.1 - my - slope * (p.0 - mx)).abs() / slope.hypot(1.0))
            .fold(0.0, f64::max)
    };
    let before = off(&mesh, &labels);
    let after = off(&cut.mesh, &cut.labels);
    assert!(before > 3e-3, "{before}");
    assert!(after < 5e-4, "{before} -> {after}");
}

#[test]
fn a_staircase_on_a_sphere_is_cut_on_the_same_surface_into_disks() {
    let mesh = primitives::icosphere(0.1, 3);
    let topo = Topology::new(&mesh).unwrap();
    // Three regions: two half-spaces and a cap, with a junction of three.
    let a = halves(&mesh, Vector3::new(1.0, 0.3, 0.2).normalize(), 0.01);
    let b = halves(&mesh, Vector3::new(-0.2, 1.0, 0.4).normalize(), 0.02);
    let labels: Vec<usize> = a
        .iter()
        .zip(&b)
        .map(|(&x, &y)| if y == 1 { 2 } else { x })
        .collect();
    let cut = checked_recut(&mesh, &topo, &labels, 3);
    // A linear function carried onto the cut mesh is the function there.
    let x: Vec<f64> = mesh.positions.iter().map(|p| p.x).collect();
    for (p, v) in cut
        .mesh
        .positions
        .iter()
        .zip(carry_values(&mesh, &cut.mesh, &x))
    {
        assert!((p.x - v).abs() < 1e-12, "{} {v}", p.x);
    }
    let cut_topo = Topology::new(&cut.mesh).unwrap();
    for t in super::super::disk::region_topologies(&cut.mesh, &cut_topo, &cut.labels, 3) {
        assert!(t.is_disk(), "{t:?}");
    }
}

#[test]
fn the_panel_stage_with_recut_seams_keeps_the_surface_and_the_hard_rules() {
    use crate::panels::fair::fairness_error;
    use crate::panels::{make_panels, vsa::Target, PanelParams};
    let mesh = primitives::icosphere(0.1, 3);
    let mut params = PanelParams::default();
    params.vsa.target = Target::Count(6);
    params.smooth.recut = Some(RecutParams::default());
    let (design, report) = make_panels(&mesh, &params).unwrap();
    let sewn = design.mesh.to_trimesh();
    assert!((sewn.area() - mesh.area()).abs() < 1e-12 * mesh.area());
    assert_eq!(sewn.positions[..mesh.positions.len()], mesh.positions[..]);
    let bvh = Bvh::new(&mesh);
    for p in &sewn.positions {
        assert!(bvh.closest_point(&mesh, p).unwrap().distance < 1e-12);
    }
    for p in &report.panels {
        assert!(p.is_disk && p.flipped_triangles == 0, "{p:?}");
    }
    // 12 mm edges; the worst vertex is the second from a junction.
    let fairness = fairness_error(&design);
    assert!(fairness < 1.5e-3, "{fairness}");
}
