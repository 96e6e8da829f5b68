//! Forward solves on a naive design — the panels of a lopsided egg, flattened
//! and sewn back, hung from the band at the top along d and filled — where a
//! quarter of the area starts compressed. The tension-field membrane converges
//! to a relative residual ≤ 1e-9; StVK's figures are printed beside it (on the
//! sideways hang it does not converge within the same budget).

use crate::support::physics::naive::naive_egg;
use formwork::design::objective::Weights;
use formwork::design::optimize::{Physical, Problem};
use formwork::physics::MembraneModel;
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{Unit, Vector3};

#[test]
fn tension_field_converges_on_naive_panels() {
    let design = naive_egg(3, 6);
    let problem = Problem::new(&design, Physical::default(), Weights::default());
    let newton = NewtonParams {
        tolerance: 1e-9,
        max_iterations: 60,
        ..NewtonParams::default()
    };
    for up in [Vector3::z(), Vector3::x()] {
        let up = Unit::new_normalize(up);
        let params = problem.params_of(&design, up);
        let suspended = problem.suspended(&up);
        for law in [MembraneModel::StVK, MembraneModel::TensionField] {
            let mut model = problem.model(&params, &suspended).unwrap();
            model.set_membrane_model(law);
            let x0 = &problem.target.positions;
            let compressed = model.not_taut_area_fraction(x0);
            let eq = Solver::new(&model)
                .unwrap()
                .solve(&model, x0, &newton)
                .unwrap();
            eprintln!(
                "naive egg, up {:?}, {}: converged {}, residual {:.2e}, {} iterations, {} factorizations, load factor {}, compressed at the start {:.1} %, not taut at the end {:.1} %",
                up.as_slice(),
                law.name(),
                eq.converged,
                eq.residual_rel,
                eq.stats.iterations,
                eq.stats.factorizations,
                eq.load_factor,
                100.0 * compressed,
                100.0 * model.not_taut_area_fraction(&eq.positions)
            );
            assert!(compressed > 0.2, "the naive panels start compressed");
            if law == MembraneModel::TensionField {
                assert!(
                    eq.converged && eq.residual_rel <= 1e-9,
                    "residual {}",
                    eq.residual_rel
                );
                assert!(eq.stats.iterations <= 40);
                assert!(
                    eq.factor.is_some(),
                    "the relaxed equilibrium Hessian is positive definite"
                );
            }
        }
    }
}
