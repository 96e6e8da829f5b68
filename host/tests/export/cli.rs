//! `formwork export` end to end: a design made by the panel stage, exported by
//! the real binary, its DXF and SVG re-read by independent readers (Python
//! ezdxf, xml.etree) and its report rendered by headless Chromium.

use crate::support::export::designs::{
    box_design, design_of, export, export_ok, grown_box_design, panels_cli,
};
use crate::support::export::{chromium, meshes, missing, peer_check, python_with_ezdxf};
use formwork::export::from_design::boundary_loop;
use formwork::mesh::primitives::{cuboid_subdivided, icosphere};
use nalgebra::Vector3;

#[test]
fn box_design_exports_patterns_and_report_with_a_json_summary() {
    let dir = tempfile::tempdir().unwrap();
    let design = box_design(dir.path());
    let out = dir.path().join("out");
    let run = export(&design, &out, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON object");
    let files: Vec<&str> = summary["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(files.len(), 3);
    for name in ["patterns.svg", "patterns.dxf", "report.html"] {
        assert!(out.join(name).is_file(), "{name}");
    }
    assert!(summary["panels"].as_u64().unwrap() >= 6);
    // A box flattens without distortion: the seams match exactly.
    assert!(summary["max_seam_mismatch_m"].as_f64().unwrap() < 1e-6);
    assert!(summary["fabric_area_m2"].as_f64().unwrap() > 2.0 * (0.06 + 0.045 + 0.03));
}

#[test]
fn dxf_and_svg_match_the_design_in_independent_readers() {
    let Some(py) = python_with_ezdxf() else {
        return missing("python3 with ezdxf");
    };
    let dir = tempfile::tempdir().unwrap();
    let mut designs = Vec::new();
    for (name, mesh) in [
        ("box", cuboid_subdivided(Vector3::new(0.3, 0.2, 0.15), 6)),
        ("sphere", icosphere(0.12, 2)),
    ] {
        let sub = dir.path().join(name);
        std::fs::create_dir(&sub).unwrap();
        designs.push((name, design_of(&mesh, &sub), sub));
    }
    if let Some(meshes) = meshes() {
        let sub = dir.path().join("S_round");
        let design = panels_cli(
            &meshes.join("S_round.stl"),
            &["--units", "mm", "--size", "0.5"],
            &sub,
        );
        designs.push(("S_round", design, sub));
    }
    for (name, design, sub) in designs {
        export_ok(&design, &sub);
        let (ok, said) = peer_check(&py, &design, &sub, None);
        assert!(ok && said.contains("0 failures"), "{name}: {said}");
        eprint!("{name}: {said}");
    }
}

/// The 0.5 mm seam gate is real: a design whose panel was grown 1 % after
/// equalization exports (with a warning) but fails the independent check.
#[test]
fn unequal_seams_fail_the_independent_check() {
    let Some(py) = python_with_ezdxf() else {
        return missing("python3 with ezdxf");
    };
    let dir = tempfile::tempdir().unwrap();
    let path = grown_box_design(dir.path());
    export_ok(&path, dir.path());
    let (ok, said) = peer_check(&py, &path, dir.path(), None);
    assert!(!ok, "{said}");
    assert!(said.contains("differ by more than 0.5 mm"), "{said}");
}

#[test]
fn report_renders_in_headless_chromium() {
    let (Some(py), Some(chrome)) = (python_with_ezdxf(), chromium()) else {
        return missing("python3 with ezdxf and chromium");
    };
    let dir = tempfile::tempdir().unwrap();
    let design = box_design(dir.path());
    export_ok(&design, dir.path());
    let (ok, said) = peer_check(&py, &design, dir.path(), Some(&chrome));
    assert!(ok, "{said}");
}

#[test]
fn a_design_with_a_wrong_index_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let design = box_design(dir.path());
    let text = std::fs::read_to_string(&design).unwrap();
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        text.replacen("\"sewn_faces\":[", "\"sewn_faces\":[99999,", 1),
    )
    .unwrap();
    let run = export(&bad, dir.path(), &[]);
    assert_eq!(run.status.code(), Some(3));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("invalid design") && err.contains("panel 0"),
        "{err}"
    );
}

/// A support's numbers are checked on load: a string with a negative rest length
/// and a plane whose normal is not a unit vector are refused by support and field.
#[test]
fn a_design_with_an_unusable_support_number_is_refused_with_exit_3() {
    let dir = tempfile::tempdir().unwrap();
    let design = formwork::model::Design::load(&box_design(dir.path())).unwrap();
    let spoilt = |name: &str, supports: formwork::model::Supports| {
        let mut d = design.clone();
        d.supports = supports;
        let path = dir.path().join(name);
        std::fs::write(&path, d.to_json()).unwrap();
        path
    };
    let string = spoilt(
        "string.json",
        formwork::model::Supports {
            strings: vec![formwork::model::StringSupport {
                anchor: [0.0, 0.0, 0.5],
                vertex: 0,
                rest_length: -0.2,
                stiffness: 5e3,
            }],
            ..Default::default()
        },
    );
    let plane = spoilt(
        "plane.json",
        formwork::model::Supports {
            planes: vec![formwork::model::PlaneSupport {
                point: [0.0, 0.0, -0.1],
                normal: [0.0, 0.0, 0.5],
                stiffness: 1e4,
                contact: Vec::new(),
            }],
            ..Default::default()
        },
    );
    for (path, said) in [
        (string, "string 0 rest_length is -0.2, it must be positive"),
        (
            plane,
            "plane 0 normal has length 0.5, it must be a unit vector",
        ),
    ] {
        let out = dir.path().join("out");
        let run = export(&path, &out, &[]);
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(3), "{err}");
        assert!(
            err.starts_with("formwork: ") && err.contains("invalid design") && err.contains(said),
            "{err}"
        );
        assert!(!out.exists(), "nothing written for a rejected design");
    }
}

#[test]
fn a_corrupt_design_is_refused_with_exit_3_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let design = box_design(dir.path());
    let text = std::fs::read_to_string(&design).unwrap();
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, &text[..text.len() / 2]).unwrap();
    let out = dir.path().join("out");
    let run = export(&broken, &out, &[]);
    assert_eq!(run.status.code(), Some(3));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.starts_with("formwork: ") && err.contains("broken.json"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written for a rejected design");
}

#[test]
fn bad_options_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let design = box_design(dir.path());
    let run = export(&design, dir.path(), &["--seam-allowance-mm", "-1"]);
    assert_eq!(
        run.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let run = export(&design, dir.path(), &["--fabric-width-mm", "50"]);
    assert_eq!(
        run.status.code(),
        Some(3),
        "panels wider than the fabric: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stderr).contains("mm wide"));
}

#[test]
fn seam_mismatch_bound_fails_with_exit_5_after_writing() {
    let dir = tempfile::tempdir().unwrap();
    let design = grown_box_design(dir.path());
    let run = export(&design, dir.path(), &["--max-seam-mismatch-mm", "0.5"]);
    assert_eq!(
        run.status.code(),
        Some(5),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stderr).contains("seam length mismatch"));
    assert!(dir.path().join("patterns.dxf").is_file());
}

/// Attachment marks on a real design: the rounded S from `formwork panels`, with a
/// string at an inner vertex of one panel and a cable around another panel's
/// boundary (so it crosses into every neighbour); the independent check finds each
/// mark where design.json puts it.
#[test]
fn attachment_marks_on_a_real_design_sit_where_the_design_puts_them() {
    let (Some(py), Some(meshes)) = (python_with_ezdxf(), meshes()) else {
        return missing("python3 with ezdxf and the test meshes");
    };
    let dir = tempfile::tempdir().unwrap();
    let path = panels_cli(
        &meshes.join("S_round.stl"),
        &["--units", "mm", "--size", "0.5"],
        dir.path(),
    );
    let mut design = formwork::model::Design::load(&path).unwrap();
    let big = (0..design.panels.len())
        .max_by_key(|&p| design.panels[p].triangles.len())
        .unwrap();
    let panel = &design.panels[big];
    let rim = boundary_loop(panel).unwrap();
    let n = panel.vertices_2d.len() as f64;
    let c = panel
        .vertices_2d
        .iter()
        .fold([0.0, 0.0], |a, q| [a[0] + q[0] / n, a[1] + q[1] / n]);
    let inner = (0..panel.vertices_2d.len())
        .filter(|k| !rim.contains(k))
        .min_by(|&a, &b| {
            let d = |k: usize| {
                let q = panel.vertices_2d[k];
                (q[0] - c[0]).hypot(q[1] - c[1])
            };
            d(a).total_cmp(&d(b))
        })
        .expect("the largest panel has an inner vertex");
    let string_vertex = panel.sewn_vertices[inner];
    let other = (big + 1) % design.panels.len();
    let ring: Vec<usize> = boundary_loop(&design.panels[other])
        .unwrap()
        .iter()
        .map(|&k| design.panels[other].sewn_vertices[k])
        .collect();
    let at = design.mesh.positions[string_vertex];
    design
        .supports
        .strings
        .push(formwork::model::StringSupport {
            anchor: [at[0], at[1], at[2] + 0.3],
            vertex: string_vertex,
            rest_length: 0.29,
            stiffness: 5e3,
        });
    design.supports.cables.push(formwork::model::CableSupport {
        vertices: ring,
        rest_length: 0.5,
        stiffness: 1e4,
    });
    design.save(&path).unwrap();
    export_ok(&path, dir.path());
    let (ok, said) = peer_check(&py, &path, dir.path(), None);
    assert!(ok, "{said}");
    let marks: usize = said
        .split(" marks")
        .next()
        .and_then(|s| s.rsplit(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no mark count in {said}"));
    assert!(
        marks >= 3,
        "a string and a cable over two panels at least: {said}"
    );
    eprint!("{said}");
    // The check can fail: the same patterns against a design whose string moved to
    // a neighbouring vertex of the same panel.
    let moved = design.panels[big].triangles.iter().find_map(|t| {
        let k = t.iter().position(|&k| k == inner)?;
        Some(design.panels[big].sewn_vertices[t[(k + 1) % 3]])
    });
    design.supports.strings[0].vertex = moved.unwrap();
    design.save(&path).unwrap();
    let (ok, said) = peer_check(&py, &path, dir.path(), None);
    assert!(
        !ok && said.contains("FAIL: string S1:"),
        "a moved string must fail: {said}"
    );
}
