//! The generator: deterministic from its seed, every shape one outward manifold of
//! its built genus and drawn size, every written file accepted by formwork's intake
//! as the same mesh.

use formwork::mesh::intake::{load, LoadOptions};
use formwork::mesh::Topology;
use formwork_corpus::{corpus, shape, slot, write, Family, Quality, COUNT, SIZES_M};
use std::collections::BTreeSet;

#[test]
fn a_seed_names_one_corpus() {
    for i in [0, 11, 26, 44] {
        let a = shape(7, i, Quality::coarse()).unwrap();
        let b = shape(7, i, Quality::coarse()).unwrap();
        assert_eq!(
            a.mesh, b.mesh,
            "shape {i} differs between two draws of seed 7"
        );
        let c = shape(8, i, Quality::coarse()).unwrap();
        assert_ne!(a.mesh, c.mesh, "shape {i} is the same for seeds 7 and 8");
    }
    assert!(shape(7, COUNT, Quality::coarse()).is_err());
}

#[test]
fn every_shape_is_a_manifold_of_its_genus_and_size_and_intake_reads_it_back() {
    let shapes = corpus(3, Quality::coarse()).unwrap();
    assert_eq!(shapes.len(), COUNT);
    assert!(shapes.len() >= 60);
    let families: BTreeSet<&str> = shapes.iter().map(|s| s.family.name()).collect();
    assert_eq!(families.len(), Family::ALL.len());
    let mut genera = BTreeSet::new();
    for s in &shapes {
        assert_eq!(slot(s.index).unwrap().0, s.family);
        let topo = Topology::new(&s.mesh).unwrap();
        let loops = topo.boundary_loops().len();
        assert_eq!(topo.components(), 1, "{}", s.name);
        assert_eq!(loops, usize::from(s.open_top), "{}", s.name);
        assert_eq!(s.open_top, s.family == Family::Vessel, "{}", s.name);
        assert_eq!(
            topo.euler_characteristic(),
            2 - 2 * s.genus as i64 - loops as i64,
            "{}: V − E + F does not match genus {}",
            s.name,
            s.genus
        );
        genera.insert(s.genus);
        let (lo, hi) = s.mesh.bbox();
        let longest = (hi - lo).max();
        assert!(
            (longest - s.size).abs() < 1e-6 * s.size,
            "{}: {longest} m",
            s.name
        );
        assert!((SIZES_M.0..=SIZES_M.1).contains(&s.size), "{}", s.name);
        assert!(lo.z.abs() < 1e-6, "{} does not stand on z = 0", s.name);
    }
    assert_eq!(genera, BTreeSet::from([0, 1, 2, 3]));

    let dir = tempfile::tempdir().unwrap();
    let entries = write(&shapes, dir.path()).unwrap();
    let exts: BTreeSet<&str> = entries
        .iter()
        .map(|e| e.file.rsplit('.').next().unwrap())
        .collect();
    assert_eq!(exts, BTreeSet::from(["obj", "off", "ply", "stl"]));
    for (e, s) in entries.iter().zip(&shapes) {
        let opts = LoadOptions {
            open_top: e.open_top,
            ..LoadOptions::default()
        };
        let loaded = load(&dir.path().join(&e.file), &opts)
            .unwrap_or_else(|err| panic!("intake refused {}: {err}", e.file));
        assert_eq!(
            loaded.mesh.positions.len(),
            s.mesh.positions.len(),
            "{}",
            e.file
        );
        assert_eq!(loaded.mesh.faces.len(), s.mesh.faces.len(), "{}", e.file);
        assert!(
            !loaded.report.flipped_orientation,
            "{} was written inward",
            e.file
        );
        assert_eq!(loaded.report.flipped_faces, 0, "{}", e.file);
        let topo = Topology::new(&loaded.mesh).unwrap();
        assert_eq!(topo.genus(), e.genus, "{}", e.file);
    }
    let manifest: Vec<formwork_corpus::Entry> =
        serde_json::from_slice(&std::fs::read(dir.path().join("corpus.json")).unwrap()).unwrap();
    assert_eq!(manifest.len(), COUNT);
}
