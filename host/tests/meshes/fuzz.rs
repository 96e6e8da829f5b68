//! Property tests over random and mutated bytes for every mesh reader: intake returns
//! a mesh or an error, never panics, and never allocates from a lying header.
//!
//! Bounded (a few hundred cases per reader) so CI runs them in seconds; set
//! PROPTEST_CASES for a longer local run.

use formwork::mesh::intake::{load_bytes, Format, LoadOptions};
use formwork::mesh::primitives::{cuboid_subdivided, torus};
use formwork::mesh::write::{encode, Encoding};
use nalgebra::Vector3;
use proptest::prelude::*;

const FORMATS: [Format; 4] = [Format::Obj, Format::Stl, Format::Ply, Format::Off];

/// Seed files: one valid file per encoding, so mutations reach deep into each parser.
fn seeds() -> Vec<(Format, Vec<u8>)> {
    let a = torus(0.3, 0.1, 6, 4);
    let b = cuboid_subdivided(Vector3::new(1.0, 2.0, 3.0), 2);
    let mut out = Vec::new();
    for m in [&a, &b] {
        for (enc, fmt) in [
            (Encoding::Obj, Format::Obj),
            (Encoding::StlAscii, Format::Stl),
            (Encoding::StlBinary, Format::Stl),
            (Encoding::PlyAscii, Format::Ply),
            (Encoding::PlyLittle, Format::Ply),
            (Encoding::PlyBig, Format::Ply),
            (Encoding::Off, Format::Off),
        ] {
            out.push((fmt, encode(m, enc)));
        }
    }
    out
}

fn intake(bytes: &[u8], fmt: Format, open_top: bool) {
    let opts = LoadOptions {
        open_top,
        ..Default::default()
    };
    if let Ok(l) = load_bytes(bytes, fmt, "fuzz", &opts) {
        // Whatever passes intake is a valid mesh for the later stages.
        let t = formwork::mesh::Topology::new(&l.mesh).expect("accepted mesh is manifold");
        assert_eq!(t.components(), 1);
        assert!(open_top || t.is_closed());
        assert!(l
            .mesh
            .positions
            .iter()
            .all(|p| p.coords.iter().all(|c| c.is_finite())));
    }
}

#[derive(Clone, Debug)]
enum Edit {
    Flip(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Flip(i, b)),
        (
            any::<usize>(),
            prop_oneof![
                proptest::collection::vec(any::<u8>(), 1..8),
                Just(b" -1".to_vec()),
                Just(b" 4294967295".to_vec()),
                Just(b" nan".to_vec()),
                Just(b"\n".to_vec()),
                Just(vec![0xff, 0xff, 0xff, 0x7f]),
            ]
        )
            .prop_map(|(i, b)| Edit::Insert(i, b)),
        (any::<usize>(), 1usize..64).prop_map(|(i, n)| Edit::Delete(i, n)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(bytes: &mut Vec<u8>, e: &Edit) {
    let n = bytes.len().max(1);
    match e {
        Edit::Flip(i, b) => {
            if !bytes.is_empty() {
                bytes[i % n] ^= b | 1;
            }
        }
        Edit::Insert(i, b) => {
            let at = i % (bytes.len() + 1);
            bytes.splice(at..at, b.iter().copied());
        }
        Edit::Delete(i, k) => {
            let at = i % n;
            let end = (at + k).min(bytes.len());
            if at < end {
                bytes.drain(at..end);
            }
        }
        Edit::Truncate(i) => bytes.truncate(i % n),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600), f in 0usize..4, open in any::<bool>()) {
        intake(&bytes, FORMATS[f], open);
    }

    #[test]
    fn random_text_never_panics(text in "(ply|OFF|solid|v|f|facet|vertex|element|property|format|[-0-9. \n])*", f in 0usize..4) {
        intake(text.as_bytes(), FORMATS[f], true);
    }

    #[test]
    fn mutated_valid_files_never_panic(seed in 0usize..14, edits in proptest::collection::vec(edit(), 1..6), open in any::<bool>()) {
        let seeds = seeds();
        let (fmt, mut bytes) = seeds[seed % seeds.len()].clone();
        for e in &edits {
            apply(&mut bytes, e);
        }
        intake(&bytes, fmt, open);
    }
}
