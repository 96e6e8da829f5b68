//! An open-top vessel (the corpus pot) is poured through its opening: a fill head,
//! which would stand the liquid above that opening, is refused as a usage error
//! before any optimization.

use formwork::mesh::intake::{self, LoadOptions, Units};
use formwork::plan::{ErrorKind, FillHead, PlanError, Quiet};
use formwork_corpus::{shape, write, Quality};

use crate::support::plan::small;

#[test]
fn a_fill_head_on_an_open_vessel_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let pot = shape(1, 56, Quality::coarse()).unwrap();
    assert!(pot.open_top);
    let entries = write(&[pot], dir.path()).unwrap();
    let loaded = intake::load(
        &dir.path().join(&entries[0].file),
        &LoadOptions {
            units: Units::M,
            size: None,
            open_top: true,
        },
    )
    .unwrap();
    let options = formwork::plan::PlanOptions {
        fill_head: FillHead::Given(0.1),
        ..small()
    };
    let e = match formwork::plan::plan(&loaded, &options, &Quiet) {
        Err(e) => e,
        Ok(_) => panic!("planned an open vessel under a fill head"),
    };
    assert!(
        matches!(e, PlanError::HeadOnOpening { head_m, .. } if head_m == 0.1),
        "{e}"
    );
    assert_eq!(e.kind(), ErrorKind::Usage);
    assert!(e.to_string().contains("open-top"), "{e}");
}
