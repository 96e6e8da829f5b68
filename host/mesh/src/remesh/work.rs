//! The editable triangle mesh the remesher works on, and its local operators: edge
//! split, edge collapse and edge flip, each keeping the surface an oriented
//! 2-manifold (the checks are the link condition and a no-fold test).
//!
//! Faces are slots that may die; a directed-edge map gives the face on each side of
//! an edge, and every vertex keeps the list of its live faces.

mod collapse;

use nalgebra::{Point3, Vector3};
use std::collections::{HashMap, HashSet};

/// How a vertex is constrained by the sharp features of the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// On a smooth part of the surface: moves tangentially.
    Free,
    /// On a feature line (a sharp edge or the boundary): moves along it.
    Line,
    /// Where feature lines meet, end or kink: never moves, never removed.
    Corner,
}

/// The mesh under construction. Vertex and face indices are u32 slots.
pub struct Work {
    pub pos: Vec<Point3<f64>>,
    pub kind: Vec<Kind>,
    pub faces: Vec<[u32; 3]>,
    pub alive: Vec<bool>,
    pub vf: Vec<Vec<u32>>,
    dir: HashMap<(u32, u32), u32>,
    feat: HashSet<(u32, u32)>,
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// The face with its corners rotated so that it starts at `v`.
fn rotate_to(face: [u32; 3], v: u32) -> [u32; 3] {
    if face[0] == v {
        face
    } else if face[1] == v {
        [face[1], face[2], face[0]]
    } else {
        [face[2], face[0], face[1]]
    }
}

impl Work {
    /// Start from positions, faces (an oriented manifold), vertex kinds and feature
    /// edges.
    pub fn new(
        pos: Vec<Point3<f64>>,
        faces: &[[usize; 3]],
        kind: Vec<Kind>,
        feature_edges: impl IntoIterator<Item = (usize, usize)>,
    ) -> Self {
        let mut w = Self {
            vf: vec![Vec::new(); pos.len()],
            pos,
            kind,
            faces: Vec::with_capacity(faces.len() * 2),
            alive: Vec::with_capacity(faces.len() * 2),
            dir: HashMap::with_capacity(faces.len() * 6),
            feat: feature_edges
                .into_iter()
                .map(|(a, b)| key(a as u32, b as u32))
                .collect(),
        };
        for f in faces {
            w.add_face([f[0] as u32, f[1] as u32, f[2] as u32]);
        }
        w
    }

    fn add_face(&mut self, t: [u32; 3]) -> u32 {
        let f = self.faces.len() as u32;
        self.faces.push(t);
        self.alive.push(true);
        self.link(f);
        f
    }

    fn link(&mut self, f: u32) {
        let t = self.faces[f as usize];
        for i in 0..3 {
            self.dir.insert((t[i], t[(i + 1) % 3]), f);
            self.vf[t[i] as usize].push(f);
        }
    }

    fn unlink(&mut self, f: u32) {
        let t = self.faces[f as usize];
        for i in 0..3 {
            let e = (t[i], t[(i + 1) % 3]);
            if self.dir.get(&e) == Some(&f) {
                self.dir.remove(&e);
            }
            let list = &mut self.vf[t[i] as usize];
            if let Some(k) = list.iter().position(|&g| g == f) {
                list.swap_remove(k);
            }
        }
    }

    fn set_face(&mut self, f: u32, t: [u32; 3]) {
        self.unlink(f);
        self.faces[f as usize] = t;
        self.link(f);
    }

    fn kill_face(&mut self, f: u32) {
        self.unlink(f);
        self.alive[f as usize] = false;
    }

    fn add_vertex(&mut self, p: Point3<f64>, kind: Kind) -> u32 {
        self.pos.push(p);
        self.kind.push(kind);
        self.vf.push(Vec::new());
        (self.pos.len() - 1) as u32
    }

    /// The face holding the directed edge a → b.
    pub fn face_of(&self, a: u32, b: u32) -> Option<u32> {
        self.dir.get(&(a, b)).copied()
    }

    /// True when a and b are joined by an edge.
    pub fn has_edge(&self, a: u32, b: u32) -> bool {
        self.dir.contains_key(&(a, b)) || self.dir.contains_key(&(b, a))
    }

    /// True when the edge a–b has a face on one side only.
    pub fn is_boundary_edge(&self, a: u32, b: u32) -> bool {
        self.dir.contains_key(&(a, b)) != self.dir.contains_key(&(b, a))
    }

    /// True when a–b is a feature edge.
    pub fn is_feature(&self, a: u32, b: u32) -> bool {
        self.feat.contains(&key(a, b))
    }

    /// The vertex opposite the directed edge a → b in its face.
    fn opposite(&self, a: u32, b: u32) -> Option<u32> {
        let f = self.face_of(a, b)?;
        Some(rotate_to(self.faces[f as usize], a)[2])
    }

    /// Distinct neighbours of v.
    pub fn neighbors(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = Vec::with_capacity(8);
        for &f in &self.vf[v as usize] {
            let t = rotate_to(self.faces[f as usize], v);
            for x in [t[1], t[2]] {
                if !n.contains(&x) {
                    n.push(x);
                }
            }
        }
        n
    }

    /// True when v lies on a boundary edge.
    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        self.vf[v as usize].iter().any(|&f| {
            let t = rotate_to(self.faces[f as usize], v);
            !self.dir.contains_key(&(t[1], v))
        })
    }

    /// Every live edge once, as (lo, hi), in a deterministic order.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut e: Vec<(u32, u32)> = self
            .faces
            .iter()
            .zip(&self.alive)
            .filter(|(_, &a)| a)
            .flat_map(|(t, _)| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .filter(|&(a, b)| a < b || !self.dir.contains_key(&(b, a)))
            .map(|(a, b)| key(a, b))
            .collect();
        e.sort_unstable();
        e
    }

    /// Length of the edge a–b, m.
    pub fn len(&self, a: u32, b: u32) -> f64 {
        (self.pos[a as usize] - self.pos[b as usize]).norm()
    }

    /// Twice the vector area of live face f, m².
    pub fn face_cross(&self, f: u32) -> Vector3<f64> {
        self.normal(self.faces[f as usize])
    }

    fn normal(&self, t: [u32; 3]) -> Vector3<f64> {
        let [a, b, c] = t.map(|v| self.pos[v as usize]);
        (b - a).cross(&(c - a))
    }

    /// Split edge a–b at point `p`; returns the new vertex. Feature edges stay
    /// features (both halves), and the new vertex is then a feature-line vertex.
    pub fn split(&mut self, a: u32, b: u32, p: Point3<f64>) -> u32 {
        let feature = self.is_feature(a, b);
        let m = self.add_vertex(p, if feature { Kind::Line } else { Kind::Free });
        for (x, y) in [(a, b), (b, a)] {
            if let Some(f) = self.face_of(x, y) {
                let [_, _, c] = rotate_to(self.faces[f as usize], x);
                self.set_face(f, [x, m, c]);
                self.add_face([m, y, c]);
            }
        }
        if feature {
            self.feat.remove(&key(a, b));
            self.feat.insert(key(a, m));
            self.feat.insert(key(m, b));
        }
        m
    }

    /// The two vertices opposite the interior edge a–b, (c in the face a→b, d in b→a).
    pub fn flip_candidates(&self, a: u32, b: u32) -> Option<(u32, u32)> {
        Some((self.opposite(a, b)?, self.opposite(b, a)?))
    }

    /// Can the interior non-feature edge a–b become c–d without a fold?
    /// `max_turn` is the least cosine allowed between the new faces' normals and the
    /// old ones.
    pub fn can_flip(&self, a: u32, b: u32, min_cos: f64) -> Option<(u32, u32)> {
        if self.is_feature(a, b) {
            return None;
        }
        let (c, d) = self.flip_candidates(a, b)?;
        if c == d || self.has_edge(c, d) {
            return None;
        }
        if self.neighbors(a).len() <= 3 || self.neighbors(b).len() <= 3 {
            return None;
        }
        let n1 = self.normal([a, b, c]);
        let n2 = self.normal([b, a, d]);
        let m1 = self.normal([a, d, c]);
        let m2 = self.normal([b, c, d]);
        let ok = |m: &Vector3<f64>, n: &Vector3<f64>| m.dot(n) >= min_cos * m.norm() * n.norm();
        let nonzero = m1.norm() > 1e-12 * n1.norm().max(n2.norm())
            && m2.norm() > 1e-12 * n1.norm().max(n2.norm());
        (nonzero && ok(&m1, &n1) && ok(&m1, &n2) && ok(&m2, &n1) && ok(&m2, &n2)).then_some((c, d))
    }

    /// Replace edge a–b by c–d (check [`Work::can_flip`] first).
    pub fn flip(&mut self, a: u32, b: u32, c: u32, d: u32) {
        let (Some(f1), Some(f2)) = (self.face_of(a, b), self.face_of(b, a)) else {
            return;
        };
        self.set_face(f1, [a, d, c]);
        self.set_face(f2, [b, c, d]);
    }

    /// The live mesh, compacted: positions, faces, kinds.
    pub fn compact(&self) -> (Vec<Point3<f64>>, Vec<[usize; 3]>, Vec<Kind>) {
        let mut map = vec![usize::MAX; self.pos.len()];
        let mut pos = Vec::new();
        let mut kinds = Vec::new();
        for (v, faces) in self.vf.iter().enumerate() {
            if !faces.is_empty() {
                map[v] = pos.len();
                pos.push(self.pos[v]);
                kinds.push(self.kind[v]);
            }
        }
        let faces = self
            .faces
            .iter()
            .zip(&self.alive)
            .filter(|(_, &a)| a)
            .map(|(t, _)| t.map(|v| map[v as usize]))
            .collect();
        (pos, faces, kinds)
    }

    /// Feature neighbours of v (the vertices joined to it by feature edges).
    pub fn feature_neighbors(&self, v: u32) -> Vec<u32> {
        self.neighbors(v)
            .into_iter()
            .filter(|&x| self.is_feature(v, x))
            .collect()
    }

    /// Live vertex count.
    pub fn vertex_count(&self) -> usize {
        self.vf.iter().filter(|f| !f.is_empty()).count()
    }

    /// Internal consistency of the maps against the face list (for tests).
    #[cfg(test)]
    pub fn check(&self) -> Result<(), String> {
        let mut n = 0;
        for (f, t) in self.faces.iter().enumerate() {
            if !self.alive[f] {
                continue;
            }
            for i in 0..3 {
                n += 1;
                if self.dir.get(&(t[i], t[(i + 1) % 3])) != Some(&(f as u32)) {
                    return Err(format!("face {f} {t:?}: edge {i} not mapped"));
                }
                if !self.vf[t[i] as usize].contains(&(f as u32)) {
                    return Err(format!("face {f} missing from vertex {}", t[i]));
                }
            }
        }
        if n != self.dir.len() {
            return Err(format!(
                "{} directed edges mapped, {n} in faces",
                self.dir.len()
            ));
        }
        Ok(())
    }
}
