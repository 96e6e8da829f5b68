//! The design as `formwork plan` writes it: its seams equalized (or left as
//! optimized) after the last optimization, and the result solved again from the
//! last equilibrium ([`super::settle`]). The plan makes its written design here,
//! and the optimizer's walk-back checks each candidate as it would be written
//! with the same step.
//!
//! Equalization moves sew-line vertices by up to about a millimetre; nothing
//! re-optimizes after it, so the figures of the written design come from this
//! solve, not from the design before it.

use nalgebra::{Point3, Unit, Vector3};

use super::options::OptimizeOptions;
use super::settle::{settle, settle_within, SettleError, Settled};
use crate::model::Design;
use crate::panels::equalize::{
    equalize_seams, measure_seams, EqualizeError, EqualizeParams, EqualizeReport,
};

/// How the seams of the written design are made.
#[derive(Clone, Copy, Debug)]
pub enum WrittenSeams<'a> {
    /// Both sides of every seam made equal in length with these parameters.
    Equalized(&'a EqualizeParams),
    /// Left as optimized, measured only.
    AsOptimized,
}

/// Why a design could not be made as written.
#[derive(Debug, thiserror::Error)]
pub enum WrittenError {
    /// Equalization failed; nothing was moved or solved.
    #[error("seam equalization: {0}")]
    Equalize(#[from] EqualizeError),
    /// The design with its seams made could not be solved.
    #[error(transparent)]
    Settle(#[from] SettleError),
}

/// A design as written and its full-fill equilibrium.
#[derive(Clone, Debug)]
pub struct Written {
    /// The design with its seams made.
    pub design: Design,
    /// What equalization did (nothing moved with [`WrittenSeams::AsOptimized`]).
    pub equalization: EqualizeReport,
    /// Its equilibrium, warm started from the last one.
    pub settled: Settled,
}

/// `design` with its seams made as `seams` says, solved from `warm` (m, one
/// position per sewn vertex) hung along `up` with the physics of `options`:
/// by [`settle`], or with `cap` by [`settle_within`] (the warm start alone, at
/// most `cap` Newton iterations).
pub fn equalize_and_settle(
    mut design: Design,
    seams: WrittenSeams<'_>,
    up: Unit<Vector3<f64>>,
    warm: &[Point3<f64>],
    options: &OptimizeOptions,
    cap: Option<usize>,
) -> Result<Written, WrittenError> {
    let equalization = match seams {
        WrittenSeams::Equalized(params) => equalize_seams(&mut design, params)?,
        WrittenSeams::AsOptimized => measure_seams(&design),
    };
    let settled = match cap {
        Some(n) => settle_within(&design, up, warm, options, n),
        None => settle(&design, up, warm, options),
    }?;
    Ok(Written {
        design,
        equalization,
        settled,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::panels::{make_panels, vsa::Target, PanelParams};
    use formwork_mesh::primitives::icosphere;

    /// A seam side with a zero-length edge cannot be equalized (its direction
    /// is undefined): the step stops with the reason before solving anything.
    #[test]
    fn seams_that_cannot_be_equalized_stop_before_the_solve() {
        let mut params = PanelParams::default();
        params.vsa.target = Target::Count(4);
        let (mut design, _) = make_panels(&icosphere(0.1, 2), &params).unwrap();
        let seam = &design.seams[0];
        let (p, a, b) = (seam.panels[0], seam.sides[0][0], seam.sides[0][1]);
        design.panels[p].vertices_2d[b] = design.panels[p].vertices_2d[a];
        let up = Unit::new_normalize(Vector3::z());
        // No warm start at all: a solve would fail with WarmStart, so an
        // Equalize error shows nothing was solved.
        let e = equalize_and_settle(
            design.clone(),
            WrittenSeams::Equalized(&EqualizeParams::default()),
            up,
            &[],
            &OptimizeOptions::compensated(),
            None,
        )
        .unwrap_err();
        assert!(matches!(e, WrittenError::Equalize(_)), "{e}");
        assert!(e.to_string().contains("zero-length edge"), "{e}");
        let e = equalize_and_settle(
            design,
            WrittenSeams::AsOptimized,
            up,
            &[],
            &OptimizeOptions::compensated(),
            None,
        )
        .unwrap_err();
        assert!(
            matches!(e, WrittenError::Settle(SettleError::WarmStart { .. })),
            "{e}"
        );
    }
}
