//! The vertex sets a model is commonly held by: the mesh boundary, and the
//! paper's suspension set (the vertices near the top along the hanging direction).

use nalgebra::{Point3, Vector3};

/// Vertices on the mesh boundary (on an edge used by exactly one face).
pub fn boundary_vertices(n_vertices: usize, faces: &[[usize; 3]]) -> Vec<usize> {
    let mut edges: Vec<(usize, usize)> = faces
        .iter()
        .flat_map(|f| (0..3).map(move |i| (f[i].min(f[(i + 1) % 3]), f[i].max(f[(i + 1) % 3]))))
        .collect();
    edges.sort_unstable();
    let mut on = vec![false; n_vertices];
    let mut i = 0;
    while i < edges.len() {
        let mut j = i;
        while j < edges.len() && edges[j] == edges[i] {
            j += 1;
        }
        if j - i == 1 {
            on[edges[i].0] = true;
            on[edges[i].1] = true;
        }
        i = j;
    }
    (0..n_vertices).filter(|&v| on[v]).collect()
}

/// The paper's suspension set: vertices within `eps` (m) of the topmost one along `up`.
pub fn top_vertices(x: &[Point3<f64>], up: &Vector3<f64>, eps: f64) -> Vec<usize> {
    let top = x
        .iter()
        .map(|p| p.coords.dot(up))
        .fold(f64::NEG_INFINITY, f64::max);
    (0..x.len())
        .filter(|&v| x[v].coords.dot(up) >= top - eps)
        .collect()
}
