//! Limited-memory BFGS directions (Nocedal & Wright, Alg. 7.4): the two-loop
//! recursion over the last `m` accepted (s, y) pairs with the initial inverse
//! Hessian γP, P a fixed symmetric positive-definite preconditioner (the identity,
//! or a Sobolev smoother) and γ = sᵀy / yᵀPy of the newest pair.

use std::collections::VecDeque;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The curvature memory.
#[derive(Clone, Debug)]
pub struct Memory {
    pairs: VecDeque<(Vec<f64>, Vec<f64>, f64)>,
    capacity: usize,
}

impl Memory {
    /// An empty memory of `capacity` pairs.
    pub fn new(capacity: usize) -> Self {
        Self {
            pairs: VecDeque::new(),
            capacity: capacity.max(1),
        }
    }

    /// Whether no pair is stored (the direction is then −g).
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Forgets every pair.
    pub fn clear(&mut self) {
        self.pairs.clear();
    }

    /// Stores s = z₊ − z, y = g₊ − g when the curvature sᵀy is safely positive
    /// (otherwise the pair would break positive definiteness and is skipped).
    /// Returns whether it was stored.
    pub fn push(&mut self, s: Vec<f64>, y: Vec<f64>) -> bool {
        let sy = dot(&s, &y);
        let floor = 1e-12 * dot(&s, &s).sqrt() * dot(&y, &y).sqrt();
        if sy.is_nan() || sy <= floor {
            return false;
        }
        if self.pairs.len() == self.capacity {
            self.pairs.pop_front();
        }
        self.pairs.push_back((s, y, 1.0 / sy));
        true
    }

    /// The quasi-Newton direction −H·g with H₀ = γI.
    pub fn direction(&self, g: &[f64]) -> Vec<f64> {
        self.preconditioned_direction(g, &mut |_| {})
    }

    /// The quasi-Newton direction −H·g with H₀ = γP, `precondition` applying P
    /// in place (P symmetric positive definite).
    pub fn preconditioned_direction(
        &self,
        g: &[f64],
        precondition: &mut dyn FnMut(&mut [f64]),
    ) -> Vec<f64> {
        let mut q = g.to_vec();
        let mut alpha = Vec::with_capacity(self.pairs.len());
        for (s, y, rho) in self.pairs.iter().rev() {
            let a = rho * dot(s, &q);
            q.iter_mut().zip(y).for_each(|(qi, yi)| *qi -= a * yi);
            alpha.push(a);
        }
        precondition(&mut q);
        if let Some((s, y, _)) = self.pairs.back() {
            let mut py = y.clone();
            precondition(&mut py);
            let gamma = dot(s, y) / dot(y, &py);
            q.iter_mut().for_each(|v| *v *= gamma);
        }
        for ((s, y, rho), a) in self.pairs.iter().zip(alpha.iter().rev()) {
            let b = rho * dot(y, &q);
            q.iter_mut().zip(s).for_each(|(qi, si)| *qi += (a - b) * si);
        }
        q.iter_mut().for_each(|v| *v = -*v);
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_newton_step_of_a_quadratic() {
        // f = ½ zᵀ A z with A = diag(1, 10): after two independent pairs the
        // direction at z is −A⁻¹ g = −z.
        let a = [1.0, 10.0];
        let grad = |z: &[f64]| vec![a[0] * z[0], a[1] * z[1]];
        let mut m = Memory::new(5);
        let z0 = [1.0, 1.0];
        for s in [[0.3, 0.0], [0.0, 0.2]] {
            let z1 = [z0[0] + s[0], z0[1] + s[1]];
            let y: Vec<f64> = grad(&z1)
                .iter()
                .zip(grad(&z0))
                .map(|(u, v)| u - v)
                .collect();
            assert!(m.push(s.to_vec(), y));
        }
        let z = [0.4, -0.7];
        let d = m.direction(&grad(&z));
        assert!(
            (d[0] + z[0]).abs() < 1e-12 && (d[1] + z[1]).abs() < 1e-12,
            "{d:?}"
        );
        assert!(!m.push(vec![1.0, 0.0], vec![-1.0, 0.0]));
    }
}
