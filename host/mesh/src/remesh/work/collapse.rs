//! Edge collapse on the working mesh: when a vertex may merge into a neighbour (the
//! link condition, valences, features, edge length and the no-fold test), and the
//! merge itself.

use super::{key, Kind, Work};

impl Work {
    /// Can vertex a be merged into b (a disappears, b keeps its position) without
    /// breaking the manifold, folding a face, or making an edge longer than `max_len`?
    pub fn can_collapse(&self, a: u32, b: u32, max_len: f64) -> bool {
        if !self.has_edge(a, b) || self.kind[a as usize] == Kind::Corner {
            return false;
        }
        if self.kind[a as usize] == Kind::Line && !self.is_feature(a, b) {
            return false;
        }
        // Link condition: the common neighbours are exactly the vertices opposite a–b.
        let na = self.neighbors(a);
        let nb = self.neighbors(b);
        let opp: Vec<u32> = [self.opposite(a, b), self.opposite(b, a)]
            .into_iter()
            .flatten()
            .collect();
        let common = na.iter().filter(|x| nb.contains(x)).count();
        if common != opp.len() {
            return false;
        }
        // Keep the opposite vertices at valence ≥ 3 (and boundary ones ≥ 2).
        for &o in &opp {
            let min = if self.is_boundary_vertex(o) { 3 } else { 4 };
            if self.neighbors(o).len() < min {
                return false;
            }
        }
        // A boundary vertex may only slide along the boundary: an interior edge
        // between two boundary vertices would pinch the surface.
        if opp.len() == 2 && self.is_boundary_vertex(a) && self.is_boundary_vertex(b) {
            return false;
        }
        if self.vf[b as usize].len() + self.vf[a as usize].len() <= 4 {
            return false;
        }
        let pb = self.pos[b as usize];
        for &x in &na {
            if x != b && (self.pos[x as usize] - pb).norm() > max_len {
                return false;
            }
        }
        for &f in &self.vf[a as usize] {
            let t = self.faces[f as usize];
            if t.contains(&b) {
                continue;
            }
            let before = self.normal(t);
            let after = self.normal(t.map(|v| if v == a { b } else { v }));
            let (lb, la) = (before.norm(), after.norm());
            if la <= 1e-12 * lb.max(f64::MIN_POSITIVE) || before.dot(&after) < 0.5 * lb * la {
                return false;
            }
        }
        true
    }

    fn neighbors_before_collapse(&self, a: u32, b: u32) -> Vec<u32> {
        let mut n = self.neighbors(a);
        if !n.contains(&b) {
            n.push(b);
        }
        n
    }

    /// Merge a into b (check [`Work::can_collapse`] first).
    pub fn collapse(&mut self, a: u32, b: u32) {
        let ring = self.neighbors_before_collapse(a, b);
        // Remove the faces on a–b first, so re-linking the others cannot be undone
        // by their unlinking.
        let (gone, kept): (Vec<u32>, Vec<u32>) = self.vf[a as usize]
            .iter()
            .partition(|&&f| self.faces[f as usize].contains(&b));
        for f in gone {
            self.kill_face(f);
        }
        for f in kept {
            let t = self.faces[f as usize];
            self.set_face(f, t.map(|v| if v == a { b } else { v }));
        }
        for x in ring {
            if self.feat.remove(&key(a, x)) && x != b {
                self.feat.insert(key(x, b));
            }
        }
        self.vf[a as usize].clear();
    }
}
