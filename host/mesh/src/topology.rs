//! Connectivity of a triangle mesh: half-edge twins, vertex fans, boundary loops,
//! components and genus. Works on open meshes as well as closed ones.
//!
//! Half-edge `h = 3f + i` runs from `faces[f][i]` to `faces[f][(i+1) % 3]`; its twin is
//! the half-edge of the neighbouring face running the other way.

use super::error::{MeshError, IN_MEMORY};
use super::TriMesh;

const NONE: u32 = u32::MAX;

/// Adjacency of an oriented 2-manifold triangle mesh (with or without boundary).
#[derive(Clone, Debug)]
pub struct Topology {
    twin: Vec<u32>,
    fan_start: Vec<usize>,
    fan_faces: Vec<usize>,
    ring_start: Vec<usize>,
    ring: Vec<usize>,
    loops: Vec<Vec<usize>>,
    face_component: Vec<usize>,
    components: usize,
    referenced_vertices: usize,
    edges: usize,
}

impl Topology {
    /// Build the adjacency of `mesh`.
    ///
    /// Fails on a face index out of range, a face repeating a vertex, an edge shared
    /// by more than two faces, two faces traversing an edge in the same direction
    /// (inconsistent orientation), or a vertex where several fans meet. The error
    /// names the mesh as `<mesh>`; use [`MeshError::in_file`] to name the file.
    pub fn new(mesh: &TriMesh) -> Result<Self, MeshError> {
        let nv = mesh.positions.len();
        let nf = mesh.faces.len();
        let file = || IN_MEMORY.to_string();
        for (f, face) in mesh.faces.iter().enumerate() {
            for &v in face {
                if v >= nv {
                    return Err(MeshError::BadIndex {
                        file: file(),
                        face: f,
                        index: v as i64,
                        vertices: nv,
                    });
                }
            }
            if face[0] == face[1] || face[1] == face[2] || face[2] == face[0] {
                return Err(MeshError::Parse {
                    file: file(),
                    at: format!("face {f}"),
                    message: format!("repeats a vertex: {face:?}"),
                });
            }
        }
        if nf >= (NONE as usize) / 3 {
            return Err(MeshError::TooLarge {
                file: file(),
                what: "faces",
                count: nf as u64,
                limit: (NONE / 3) as u64,
            });
        }
        let twin = match_twins(mesh)?;
        let edges = 3 * nf - twin.iter().filter(|&&t| t != NONE).count() / 2;

        // Vertex → incident half-edges (outgoing), CSR.
        let mut count = vec![0usize; nv + 1];
        for face in &mesh.faces {
            for &v in face {
                count[v + 1] += 1;
            }
        }
        for v in 0..nv {
            count[v + 1] += count[v];
        }
        let mut out = vec![0u32; 3 * nf];
        let mut fill = count.clone();
        for (f, face) in mesh.faces.iter().enumerate() {
            for (i, &v) in face.iter().enumerate() {
                out[fill[v]] = (3 * f + i) as u32;
                fill[v] += 1;
            }
        }

        let mut fan_faces = Vec::with_capacity(3 * nf);
        let mut ring = Vec::with_capacity(3 * nf + nv);
        let mut fan_start = Vec::with_capacity(nv + 1);
        let mut ring_start = Vec::with_capacity(nv + 1);
        let mut boundary_out = vec![NONE; nv];
        let mut referenced_vertices = 0;
        for v in 0..nv {
            fan_start.push(fan_faces.len());
            ring_start.push(ring.len());
            let hs = &out[count[v]..count[v + 1]];
            if hs.is_empty() {
                continue;
            }
            referenced_vertices += 1;
            // Start at the outgoing boundary half-edge if there is one: the fan is then a
            // chain from it, turning counter-clockwise.
            let start = hs.iter().copied().find(|&h| twin[h as usize] == NONE);
            if let Some(h) = start {
                boundary_out[v] = h;
            }
            let mut h = start.unwrap_or(hs[0]) as usize;
            let first = h;
            loop {
                let f = h / 3;
                fan_faces.push(f);
                ring.push(mesh.faces[f][(h % 3 + 1) % 3]);
                let prev = 3 * f + (h % 3 + 2) % 3;
                let t = twin[prev];
                if t == NONE {
                    ring.push(mesh.faces[f][(h % 3 + 2) % 3]);
                    break;
                }
                h = t as usize;
                if h == first {
                    break;
                }
            }
            let visited = fan_faces.len() - fan_start[v];
            if visited != hs.len() {
                let fans = count_fans(&twin, hs);
                return Err(MeshError::NonManifoldVertex {
                    file: file(),
                    vertex: v,
                    fans,
                });
            }
        }
        fan_start.push(fan_faces.len());
        ring_start.push(ring.len());

        let loops = boundary_loops(mesh, &boundary_out);
        let (face_component, components) = face_components(&twin, nf);
        Ok(Self {
            twin,
            fan_start,
            fan_faces,
            ring_start,
            ring,
            loops,
            face_component,
            components,
            referenced_vertices,
            edges,
        })
    }

    /// The face across the edge (`faces[f][i]`, `faces[f][(i+1) % 3]`), if any.
    pub fn face_neighbor(&self, f: usize, i: usize) -> Option<usize> {
        let t = self.twin[3 * f + i];
        (t != NONE).then_some(t as usize / 3)
    }

    /// The twin of half-edge `h = 3f + i`, if the edge is interior.
    pub fn twin(&self, h: usize) -> Option<usize> {
        let t = self.twin[h];
        (t != NONE).then_some(t as usize)
    }

    /// Faces around vertex `v`, counter-clockwise seen from outside (starting at the
    /// boundary for a boundary vertex).
    pub fn vertex_faces(&self, v: usize) -> &[usize] {
        &self.fan_faces[self.fan_start[v]..self.fan_start[v + 1]]
    }

    /// Vertices adjacent to `v`, counter-clockwise seen from outside; for a boundary
    /// vertex the first and last are its two boundary neighbours.
    pub fn vertex_neighbors(&self, v: usize) -> &[usize] {
        &self.ring[self.ring_start[v]..self.ring_start[v + 1]]
    }

    /// True when `v` lies on a boundary loop.
    pub fn is_boundary_vertex(&self, v: usize) -> bool {
        let r = self.vertex_neighbors(v);
        r.len() > self.vertex_faces(v).len()
    }

    /// Boundary loops as vertex cycles, each following the boundary half-edges (so
    /// the surface lies to the left, seen from outside). Longest loop first.
    pub fn boundary_loops(&self) -> &[Vec<usize>] {
        &self.loops
    }

    /// Number of edge-connected components of faces.
    pub fn components(&self) -> usize {
        self.components
    }

    /// Component label of every face (0-based, labels in order of first face).
    pub fn face_components(&self) -> &[usize] {
        &self.face_component
    }

    /// Number of unique edges.
    pub fn edge_count(&self) -> usize {
        self.edges
    }

    /// Euler characteristic χ = V − E + F over the vertices that faces use.
    pub fn euler_characteristic(&self) -> i64 {
        self.referenced_vertices as i64 - self.edges as i64 + (self.twin.len() / 3) as i64
    }

    /// Total genus over components: from χ = Σ_c (2 − 2g_c − b_c),
    /// g = (2·components − χ − boundary loops) / 2.
    pub fn genus(&self) -> usize {
        let g = 2 * self.components as i64 - self.euler_characteristic() - self.loops.len() as i64;
        (g.max(0) / 2) as usize
    }

    /// True when no edge lies on a boundary.
    pub fn is_closed(&self) -> bool {
        self.loops.is_empty()
    }
}

/// Pair every half-edge with the opposite half-edge of the neighbouring face.
fn match_twins(mesh: &TriMesh) -> Result<Vec<u32>, MeshError> {
    let nf = mesh.faces.len();
    let mut keyed: Vec<(usize, usize, u32)> = Vec::with_capacity(3 * nf);
    for (f, face) in mesh.faces.iter().enumerate() {
        for i in 0..3 {
            let (a, b) = (face[i], face[(i + 1) % 3]);
            keyed.push((a.min(b), a.max(b), (3 * f + i) as u32));
        }
    }
    keyed.sort_unstable();
    let mut twin = vec![NONE; 3 * nf];
    let from = |h: u32| mesh.faces[h as usize / 3][h as usize % 3];
    let mut i = 0;
    while i < keyed.len() {
        let mut j = i + 1;
        while j < keyed.len() && keyed[j].0 == keyed[i].0 && keyed[j].1 == keyed[i].1 {
            j += 1;
        }
        let (a, b) = (keyed[i].0, keyed[i].1);
        match j - i {
            1 => {}
            2 => {
                let (h, g) = (keyed[i].2, keyed[i + 1].2);
                if from(h) == from(g) {
                    return Err(MeshError::Orientation {
                        file: IN_MEMORY.to_string(),
                        face: h as usize / 3,
                        other: g as usize / 3,
                        a,
                        b,
                    });
                }
                twin[h as usize] = g;
                twin[g as usize] = h;
            }
            n => {
                return Err(MeshError::NonManifoldEdge {
                    file: IN_MEMORY.to_string(),
                    a,
                    b,
                    faces: n,
                })
            }
        }
        i = j;
    }
    Ok(twin)
}

/// Number of separate fans among the outgoing half-edges `hs` of one vertex.
fn count_fans(twin: &[u32], hs: &[u32]) -> usize {
    let mut seen = vec![false; hs.len()];
    let pos = |h: u32| hs.iter().position(|&x| x == h);
    let mut fans = 0;
    for k in 0..hs.len() {
        if seen[k] {
            continue;
        }
        fans += 1;
        // Walk both ways around the vertex from this half-edge.
        let mut stack = vec![hs[k]];
        while let Some(h) = stack.pop() {
            let Some(p) = pos(h) else { continue };
            if seen[p] {
                continue;
            }
            seen[p] = true;
            let h = h as usize;
            let prev = 3 * (h / 3) + (h % 3 + 2) % 3;
            if twin[prev] != NONE {
                stack.push(twin[prev]);
            }
            if twin[h] != NONE {
                let t = twin[h] as usize;
                stack.push((3 * (t / 3) + (t % 3 + 1) % 3) as u32);
            }
        }
    }
    fans
}

/// Follow the boundary half-edges into vertex cycles.
fn boundary_loops(mesh: &TriMesh, boundary_out: &[u32]) -> Vec<Vec<usize>> {
    let mut done = vec![false; boundary_out.len()];
    let mut loops = Vec::new();
    for v0 in 0..boundary_out.len() {
        if boundary_out[v0] == NONE || done[v0] {
            continue;
        }
        let mut lp = Vec::new();
        let mut v = v0;
        while !done[v] && boundary_out[v] != NONE {
            done[v] = true;
            lp.push(v);
            let h = boundary_out[v] as usize;
            v = mesh.faces[h / 3][(h % 3 + 1) % 3];
        }
        loops.push(lp);
    }
    loops.sort_by_key(|l| std::cmp::Reverse(l.len()));
    loops
}

/// Label faces by edge-connected component (union–find over twins).
fn face_components(twin: &[u32], nf: usize) -> (Vec<usize>, usize) {
    let mut parent: Vec<usize> = (0..nf).collect();
    fn root(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for (h, &t) in twin.iter().enumerate() {
        if t != NONE {
            let (a, b) = (root(&mut parent, h / 3), root(&mut parent, t as usize / 3));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut label = vec![usize::MAX; nf];
    let mut next = 0;
    let out = (0..nf)
        .map(|f| {
            let r = root(&mut parent, f);
            if label[r] == usize::MAX {
                label[r] = next;
                next += 1;
            }
            label[r]
        })
        .collect();
    (out, next)
}

#[cfg(test)]
mod tests;
