//! Strain-energy densities of the membrane: the orthotropic St. Venant–Kirchhoff
//! law ψ(ε) = ½ εᵀCε and its tension-field relaxation (Pipkin's relaxed energy),
//! which gives a fabric no stiffness in compression.
//!
//! Voigt forms throughout: Green strain ε = [E₁₁, E₂₂, 2E₁₂], second
//! Piola–Kirchhoff stress σ = [S₁₁, S₂₂, S₁₂], so σ·dε = S:dE. Densities are
//! per unit rest volume: ψ in J/m³, σ and the tangent ∂σ/∂ε in Pa.
//!
//! # Relaxation
//!
//! A membrane that would be compressed wrinkles instead: the deformed sheet is
//! shorter than its material along some direction n, the difference taken up
//! by wrinkles. The elastic strain is then E + a·n⊗n (a ≥ 0 the wrinkling
//! strain), and the relaxed density is the least energy over every wrinkling:
//!
//!   ψᵣ(E) = min over a ≥ 0 and unit n of ψ(E + a·n⊗n).
//!
//! Because ψ is a convex quadratic this has a dual form. The wrinkling strains
//! {a·n⊗n} generate the cone of positive semi-definite tensors, whose dual cone
//! is again the PSD stresses, so
//!
//!   ψᵣ(ε) = max over σ ⪰ 0 of [σ·ε − ½ σᵀKσ],   K = C⁻¹ (the compliance).
//!
//! Three regimes follow, each with a closed form:
//!
//! * taut — the unconstrained maximizer σ = Cε is PSD (both principal
//!   stresses ≥ 0): ψᵣ = ψ, σᵣ = Cε, tangent C;
//! * slack — E is negative semi-definite (no direction is stretched): σ·ε ≤ 0
//!   for every PSD σ, so ψᵣ = 0, σᵣ = 0, tangent 0;
//! * wrinkled — otherwise. The maximizer lies on the boundary of the cone, a
//!   uniaxial stress σ = s·t⊗t along a unit t = (cos θ, sin θ), Voigt
//!   σ = s·p(θ) with p = [cos²θ, sin²θ, cos θ sin θ]. Maximizing over s ≥ 0:
//!
//!   ψᵣ = max over θ of f(θ),   f(θ) = ½ u(θ)² / w(θ),
//!   u = pᵀε = t·E·t (the strain along t),
//!   w = pᵀKp = 1/E(θ) (the uniaxial compliance along t),
//!
//!   with s = u/w the tension. It is the energy of a strip in uniaxial stress
//!   along t whose lateral contraction is free. At the optimal θ the stress
//!   has n = t⊥ as a null vector, which is the primal optimality condition
//!   (S·n = 0) for the wrinkle direction.
//!
//! The angle is found by sampling f on a grid over [0, π) and refining the best
//! sample with a safeguarded Newton iteration on f′(θ) = 0 (a 1-D problem, where
//! MeshFEM's TensionFieldTheory solves a 2-D one on the wrinkling strain).
//!
//! # Derivatives (wrinkled)
//!
//! With F(ε, θ) = ½(pᵀε)²/w and θ*(ε) its maximizer (F_θ = 0):
//!
//! * σᵣ = ∂ψᵣ/∂ε = F_ε = (u/w)·p by the envelope theorem;
//! * ∂σᵣ/∂ε = F_εε − F_εθ F_εθᵀ / F_θθ, since dθ*/dε = −F_εθ/F_θθ, with
//!   F_εε = ppᵀ/w, F_εθ = (u′p + up′)/w − u w′ p/w²,
//!   F_θθ = (u′² + uu″)/w − 2uu′w′/w² − ½u²w″/w² + u²w′²/w³,
//!   u′ = p′ᵀε, u″ = p″ᵀε, w′ = 2p′ᵀKp, w″ = 2(p″ᵀKp + p′ᵀKp′),
//!   p′ = [−2cs, 2cs, c²−s²], p″ = [−2(c²−s²), 2(c²−s²), −4cs].
//!
//! ψᵣ is a supremum of affine functions of ε, hence convex: the tangent is
//! positive semi-definite in every regime (F_θθ < 0 at the maximum makes the
//! correction term PSD), and σᵣ ⪰ 0 makes the membrane's geometric stiffness
//! PSD too. The relaxed element Hessian therefore needs no projection: Newton
//! steps and the line search use one and the same energy. ψᵣ is C¹ across the
//! regime boundaries; its tangent jumps there.

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

/// Which constitutive law the membrane follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
pub enum MembraneModel {
    /// Orthotropic St. Venant–Kirchhoff, compression included (the Newton
    /// Hessian drops the compressive geometric stiffness). The default of
    /// scenes and of the library: its compression stiffness keeps unloaded
    /// (slack) regions — the part of a container above a partial fill — from
    /// being zero-stiffness mechanisms. Compressed, it folds at the mesh's
    /// scale into one of several equilibria, which is why `formwork plan`
    /// (always at full fill) defaults to [`MembraneModel::TensionField`].
    #[default]
    #[serde(rename = "stvk")]
    StVK,
    /// Its tension-field relaxation: no stiffness in compression (module doc).
    /// On naive panel sets, whose compressed share is 25–45 % of the area,
    /// Newton converges where StVK stalls (physics_naive_design.rs); where a
    /// region is slack it has no stiffness at all. The relaxed energy is
    /// convex in the strain and its stress is positive semi-definite, so the
    /// membrane energy is convex in the positions: plan's default, whose pour
    /// check ends on the predicted shape.
    #[serde(rename = "tension_field")]
    TensionField,
}

impl MembraneModel {
    /// The name used in scene files (`stvk`, `tension_field`).
    pub fn name(self) -> &'static str {
        match self {
            MembraneModel::StVK => "stvk",
            MembraneModel::TensionField => "tension_field",
        }
    }
}

/// Stress state of the relaxed membrane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regime {
    /// Both principal stresses ≥ 0.
    Taut,
    /// Uniaxial tension along the unit direction at `angle` (rad, from the
    /// panel x axis = warp), wrinkles across it.
    Wrinkled {
        /// Direction of the tension, rad.
        angle: f64,
    },
    /// No direction is stretched: no stress.
    Slack,
}

/// A strain-energy density evaluated at one strain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Density {
    /// ψ, J/m³.
    pub energy: f64,
    /// σ = ∂ψ/∂ε (Voigt [S₁₁, S₂₂, S₁₂]), Pa.
    pub stress: Vector3<f64>,
    /// ∂σ/∂ε, Pa.
    pub tangent: Matrix3<f64>,
    /// Which regime the strain is in (always `Taut` for [`Law::stvk`]).
    pub regime: Regime,
}

/// The orthotropic plane-stress law of one material: stiffness and compliance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Law {
    /// Which law: StVK or its relaxation.
    pub model: MembraneModel,
    /// Plane-stress stiffness C (Voigt), Pa.
    pub c: Matrix3<f64>,
    /// Compliance K = C⁻¹, 1/Pa.
    pub k: Matrix3<f64>,
}

/// The regime before the tension direction is known.
enum State {
    /// With the StVK stress Cε, Pa.
    Taut(Vector3<f64>),
    Wrinkled,
    Slack,
}

/// Angular samples over [0, π) for the first guess of the tension direction.
const SAMPLES: usize = 24;

/// A Newton step on the angle this small (rad) ends the search.
const NEWTON_STEP_DONE: f64 = 1e-10;

/// Values and angle derivatives of u = pᵀε and w = pᵀKp at one angle.
struct Angular {
    p: Vector3<f64>,
    dp: Vector3<f64>,
    u: f64,
    du: f64,
    w: f64,
    dw: f64,
    /// f′(θ).
    df: f64,
    /// f″(θ).
    ddf: f64,
}

impl Law {
    /// The law for stiffness `c` (symmetric positive definite, Pa).
    pub fn new(model: MembraneModel, c: Matrix3<f64>) -> Self {
        let k = c
            .try_inverse()
            .expect("a validated material has a positive definite stiffness");
        Self { model, c, k }
    }

    /// ψ, σ and ∂σ/∂ε at strain `eps` under this law.
    pub fn density(&self, eps: &Vector3<f64>) -> Density {
        self.density_at(eps, None)
    }

    /// [`Law::density`], with the tension angle of a wrinkled `eps` given when
    /// known: `angle` must be what [`Law::energy_and_angle`] returned for this
    /// very strain (the search is deterministic, so the result is the same).
    pub fn density_at(&self, eps: &Vector3<f64>, angle: Option<f64>) -> Density {
        match self.model {
            MembraneModel::StVK => self.stvk(eps),
            MembraneModel::TensionField => self.relaxed_at(eps, angle),
        }
    }

    /// ψ alone, J/m³ (the line search's energy).
    pub fn energy(&self, eps: &Vector3<f64>) -> f64 {
        self.energy_and_angle(eps).0
    }

    /// ψ (J/m³) and, in the wrinkled regime, the tension angle θ* it found
    /// (rad): [`Law::density_at`] takes it back at the same strain, so that a
    /// state evaluated for its energy first (a line search's trial) is not
    /// searched twice when it is assembled.
    pub fn energy_and_angle(&self, eps: &Vector3<f64>) -> (f64, Option<f64>) {
        match self.model {
            MembraneModel::StVK => (0.5 * eps.dot(&(self.c * eps)), None),
            MembraneModel::TensionField => match self.classify(eps) {
                State::Taut(sig) => (0.5 * eps.dot(&sig), None),
                State::Slack => (0.0, None),
                State::Wrinkled => {
                    let theta = self.tension_angle(eps);
                    let a = self.angular(eps, theta);
                    (0.5 * a.u * a.u / a.w, Some(theta))
                }
            },
        }
    }

    /// The tension-field regime of `eps` under either law (for StVK: where
    /// the relaxation would act, i.e. where it carries compression).
    pub fn regime(&self, eps: &Vector3<f64>) -> Regime {
        match self.classify(eps) {
            State::Taut(_) => Regime::Taut,
            State::Slack => Regime::Slack,
            State::Wrinkled => Regime::Wrinkled {
                angle: self.tension_angle(eps),
            },
        }
    }

    /// The unrelaxed St. Venant–Kirchhoff density ½ εᵀCε.
    pub fn stvk(&self, eps: &Vector3<f64>) -> Density {
        let stress = self.c * eps;
        Density {
            energy: 0.5 * eps.dot(&stress),
            stress,
            tangent: self.c,
            regime: Regime::Taut,
        }
    }

    /// The tension-field relaxed density (module doc).
    pub fn relaxed(&self, eps: &Vector3<f64>) -> Density {
        self.relaxed_at(eps, None)
    }

    /// [`Law::relaxed`] with the tension angle of a wrinkled `eps` if known
    /// (see [`Law::density_at`]).
    fn relaxed_at(&self, eps: &Vector3<f64>, angle: Option<f64>) -> Density {
        match self.classify(eps) {
            State::Taut(_) => self.stvk(eps),
            State::Slack => Density {
                energy: 0.0,
                stress: Vector3::zeros(),
                tangent: Matrix3::zeros(),
                regime: Regime::Slack,
            },
            State::Wrinkled => {
                let theta = angle.unwrap_or_else(|| self.tension_angle(eps));
                let a = self.angular(eps, theta);
                let s = a.u / a.w;
                let f_et = (a.p * a.du + a.dp * a.u) / a.w - a.p * (a.u * a.dw / (a.w * a.w));
                let mut tangent = a.p * a.p.transpose() / a.w;
                if a.ddf < 0.0 {
                    tangent -= f_et * f_et.transpose() / a.ddf;
                }
                Density {
                    energy: 0.5 * a.u * s,
                    stress: a.p * s,
                    tangent,
                    regime: Regime::Wrinkled { angle: theta },
                }
            }
        }
    }

    /// The regime of `eps`: taut when Cε ⪰ 0, slack when E ⪯ 0.
    fn classify(&self, eps: &Vector3<f64>) -> State {
        let sig = self.c * eps;
        if min_eigenvalue(sig.x, sig.y, sig.z) >= 0.0 {
            State::Taut(sig)
        } else if min_eigenvalue(-eps.x, -eps.y, -0.5 * eps.z) >= 0.0 {
            State::Slack
        } else {
            State::Wrinkled
        }
    }

    /// u, w and their angle derivatives at θ (module doc).
    fn angular(&self, eps: &Vector3<f64>, theta: f64) -> Angular {
        let (s, c) = theta.sin_cos();
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let p = Vector3::new(cc, ss, cs);
        let dp = Vector3::new(-2.0 * cs, 2.0 * cs, cc - ss);
        let ddp = Vector3::new(-2.0 * (cc - ss), 2.0 * (cc - ss), -4.0 * cs);
        let kp = self.k * p;
        let (u, du, ddu) = (p.dot(eps), dp.dot(eps), ddp.dot(eps));
        let w = p.dot(&kp);
        let dw = 2.0 * dp.dot(&kp);
        let ddw = 2.0 * (ddp.dot(&kp) + dp.dot(&(self.k * dp)));
        let (w2, w3) = (w * w, w * w * w);
        let df = u * du / w - 0.5 * u * u * dw / w2;
        let ddf = (du * du + u * ddu) / w - 2.0 * u * du * dw / w2 - 0.5 * u * u * ddw / w2
            + u * u * dw * dw / w3;
        Angular {
            p,
            dp,
            u,
            du,
            w,
            dw,
            df,
            ddf,
        }
    }

    /// The tension direction θ* maximizing f(θ) = ½u₊²/w (wrinkled regime).
    ///
    /// Seeds: [`SAMPLES`] angles and the largest principal strain's direction,
    /// scored by u·|u|/w — f where u > 0, and still pointing at the peak where
    /// it is so narrow (a nearly slack strain) that no sample is stretched.
    /// The best seed is refined by Newton on f′ = 0, safeguarded by bisection
    /// inside the bracket of the neighbouring samples.
    fn tension_angle(&self, eps: &Vector3<f64>) -> f64 {
        let h = std::f64::consts::PI / SAMPLES as f64;
        let score = |c: f64, s: f64| {
            let p = Vector3::new(c * c, s * s, c * s);
            let u = p.dot(eps);
            u * u.abs() / p.dot(&(self.k * p))
        };
        let strain_axis = 0.5 * eps.z.atan2(eps.x - eps.y);
        let (sa, ca) = strain_axis.sin_cos();
        let (mut best, mut best_score) = (strain_axis, score(ca, sa));
        // The samples by rotation, without a sine per sample.
        let (sh, ch) = h.sin_cos();
        let (mut c, mut s) = (1.0, 0.0);
        for i in 0..SAMPLES {
            let v = score(c, s);
            if v > best_score {
                (best, best_score) = (i as f64 * h, v);
            }
            (c, s) = (c * ch - s * sh, s * ch + c * sh);
        }
        let (mut lo, mut hi) = (best - h, best + h);
        let mut theta = best;
        for _ in 0..64 {
            let a = self.angular(eps, theta);
            let newton_ok = a.u > 0.0 && a.ddf < 0.0;
            if newton_ok && (a.df / a.ddf).abs() <= NEWTON_STEP_DONE {
                // Quadratic convergence: this last step leaves an error far
                // below rounding. The stress is only as accurate as θ (the
                // envelope theorem is exact only at θ*), so stopping here
                // rather than on a bracket width matters.
                return theta - a.df / a.ddf;
            }
            // Where u ≤ 0 f is flat at zero: the peak lies towards `best`.
            let rising = if a.u <= 0.0 { theta < best } else { a.df > 0.0 };
            if rising {
                lo = theta;
            } else {
                hi = theta;
            }
            let newton = theta - a.df / a.ddf;
            theta = if newton_ok && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= f64::EPSILON * (1.0 + theta.abs()) {
                break;
            }
        }
        theta
    }
}

/// Smaller eigenvalue of the symmetric 2×2 matrix [[a, b], [b, d]].
fn min_eigenvalue(a: f64, d: f64, b: f64) -> f64 {
    0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt()
}
