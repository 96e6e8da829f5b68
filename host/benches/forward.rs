//! Forward-solve benchmark: one equilibrium of a closed container (a capped
//! cylinder, radius 0.1 m, height 0.3 m, cotton, hung by its top cap and filled
//! with plaster to it; the result column is the sag of the bottom centre) at
//! about 1k, 5k and 20k vertices, a naive design (the lopsided egg's panels,
//! a quarter of the area compressed at the start; hung upright and sideways —
//! sideways StVK does not converge), and the clamped 1 m square
//! of the CalculiX test against CalculiX itself on the same mesh. Every case
//! but the CalculiX one runs with both membrane laws (StVK and the tension
//! field) and the ratio of their solve CPU times is printed.
//!
//! `cargo bench -p formwork --bench forward`. Each case runs in its own child
//! process so its peak resident memory (VmHWM) is its own. Prints one table.

#[path = "../tests/support/physics/calculix.rs"]
mod calculix;
#[path = "../tests/support/physics/naive.rs"]
mod naive;

use std::process::Command;
use std::time::Instant;

use formwork::design::objective::Weights;
use formwork::design::optimize::{Physical, Problem};
use formwork::mesh::primitives::{cylinder, grid_square};
use formwork::physics::rest::{rest_from_flat, rest_from_surface};
use formwork::physics::{
    boundary_vertices, top_vertices, Hydrostatic, Load, Material, MembraneModel, Model, Pressure,
    STANDARD_GRAVITY,
};
use formwork::solve::{NewtonParams, Solver};
use nalgebra::{Point3, Unit, Vector3};

/// CPU time of the calling thread, s (the machine may be shared: wall time
/// alone would measure the neighbours).
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| {
            s.split_whitespace()
                .next()
                .and_then(|ns| ns.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|kb| kb.parse::<f64>().ok())
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// The reported result of a case (a displacement, m) from the solution.
type Probe = dyn Fn(&[Point3<f64>]) -> f64;

/// One solve; prints `vertices setup_s solve_s wall_s iterations factorizations
/// residual peak_mib extra converged`. Only the naive design may fail to converge.
fn run_case(kind: &str, size: usize, law: MembraneModel) {
    let c0 = thread_cpu_seconds();
    let (mut model, x0, extra): (Model, Vec<Point3<f64>>, Box<Probe>) = match kind {
        "cylinder" => {
            let rings = ((size as f64 / 1.7).sqrt()) as usize;
            let segments = (size - 2) / (rings + 1);
            let m = cylinder(0.1, 0.3, segments, rings, true);
            let up = Vector3::z();
            // Hung by its whole top cap, filled to it.
            let fixed = top_vertices(&m.positions, &up, 1e-9);
            let rest = rest_from_surface(&m.positions, &m.faces, &Vector3::z());
            let mut model =
                Model::new(&m.positions, m.faces, rest, &Material::cotton(), &fixed).unwrap();
            let hy = Hydrostatic {
                density: 1130.0,
                gravity: STANDARD_GRAVITY,
                up,
                fill_level: 0.15,
            };
            model.set_load(Load::Hydrostatic(hy)).unwrap();
            let bottom = m.positions.len() - 2;
            (
                model,
                m.positions,
                Box::new(move |x: &[Point3<f64>]| -0.15 - x[bottom].z),
            )
        }
        "naive" | "naive_sideways" => {
            let design = naive::naive_egg(size, 6);
            let problem = Problem::new(&design, Physical::default(), Weights::default());
            let up = Unit::new_normalize(if kind == "naive" {
                Vector3::z()
            } else {
                Vector3::x()
            });
            let params = problem.params_of(&design, up);
            let model = problem.model(&params, &problem.suspended(&up)).unwrap();
            let x0 = problem.target.positions.clone();
            let start = x0.clone();
            let probe = move |x: &[Point3<f64>]| {
                x.iter()
                    .zip(&start)
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max)
            };
            (model, x0, Box::new(probe))
        }
        _ => {
            let m = grid_square(1.0, size);
            let border = boundary_vertices(m.positions.len(), &m.faces);
            let rest = rest_from_flat(&m.positions, &m.faces).unwrap();
            let mat = Material::isotropic("iso", 1e9, 0.3, 1e-3).unwrap();
            let mut model = Model::new(&m.positions, m.faces, rest, &mat, &border).unwrap();
            model
                .set_load(Load::Pressure(Pressure { pressure_pa: 1e3 }))
                .unwrap();
            let x0: Vec<Point3<f64>> = (0..m.positions.len())
                .map(|v| {
                    if model.fixed[v] {
                        Point3::from(m.positions[v].coords * 1.00001)
                    } else {
                        m.positions[v]
                    }
                })
                .collect();
            let centre = (size / 2) * (size + 1) + size / 2;
            (model, x0, Box::new(move |x: &[Point3<f64>]| x[centre].z))
        }
    };
    model.set_membrane_model(law);
    let mut solver = Solver::new(&model).unwrap();
    let c1 = thread_cpu_seconds();
    let t1 = Instant::now();
    let eq = solver.solve(&model, &x0, &NewtonParams::default()).unwrap();
    let wall = t1.elapsed().as_secs_f64();
    let solve = thread_cpu_seconds() - c1;
    let setup = c1 - c0;
    assert!(
        kind.starts_with("naive") || (eq.converged && eq.residual_rel <= 1e-8),
        "{kind} {size}: not converged ({})",
        eq.residual_rel
    );
    println!(
        "{} {:.4} {:.4} {:.4} {} {} {:.2e} {:.1} {:.6} {}",
        model.n_vertices,
        setup,
        solve,
        wall,
        eq.stats.iterations,
        eq.stats.factorizations,
        eq.residual_rel,
        peak_rss_mib(),
        extra(&eq.positions),
        eq.converged
    );
}

fn child(kind: &str, size: usize, law: MembraneModel) -> Vec<String> {
    let exe = std::env::current_exe().unwrap();
    let out = Command::new(exe)
        .args(["--case", kind, &size.to_string(), law.name()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .map(str::to_string)
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--case") {
        tracing_subscriber::fmt()
            .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
            .with_writer(std::io::stderr)
            .init();
        let law = match args[i + 3].as_str() {
            "stvk" => MembraneModel::StVK,
            _ => MembraneModel::TensionField,
        };
        run_case(&args[i + 1], args[i + 2].parse().unwrap(), law);
        return;
    }
    println!("forward solve, one core (faer Par::Seq), release build; times are CPU seconds");
    println!(
        "{:<38} {:>8} {:>8} {:>8} {:>8} {:>6} {:>8} {:>9} {:>9} {:>10} {:>5}",
        "case",
        "vertices",
        "setup s",
        "solve s",
        "wall s",
        "iters",
        "factors",
        "residual",
        "peak MiB",
        "result mm",
        "conv"
    );
    let row = |name: &str, r: &[String]| {
        let mm = r[8].parse::<f64>().unwrap() * 1e3;
        println!(
            "{:<38} {:>8} {:>8} {:>8} {:>8} {:>6} {:>8} {:>9} {:>9} {:>10.3} {:>5}",
            name, r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], mm, r[9]
        );
    };
    let mut ratios = Vec::new();
    let mut both = |name: &str, kind: &str, size: usize| {
        let mut solve = [0.0; 2];
        let mut last = Vec::new();
        for (k, law) in [MembraneModel::StVK, MembraneModel::TensionField]
            .into_iter()
            .enumerate()
        {
            let r = child(kind, size, law);
            row(&format!("{name}, {}", law.name()), &r);
            solve[k] = r[2].parse::<f64>().unwrap();
            last = r;
        }
        ratios.push((
            format!("{name} ({} vertices)", last[0]),
            solve[1] / solve[0],
        ));
        last
    };
    for size in [1000, 5000, 20000] {
        both("hung cylinder, plaster", "cylinder", size);
    }
    both("naive egg, 6 panels", "naive", 3);
    both("naive egg hung sideways", "naive_sideways", 3);
    let n = 20;
    let r = both("clamped square, 1 kPa", "square", n);
    println!("solve CPU time, tension field / StVK (same run):");
    for (name, ratio) in &ratios {
        println!("  {name:<40} {ratio:.2}x");
    }
    if calculix::available("forward bench") {
        let m = grid_square(1.0, n);
        let border = boundary_vertices(m.positions.len(), &m.faces);
        let centre = (n / 2) * (n + 1) + n / 2;
        let deck = calculix::square_deck(
            &m.positions,
            &m.faces,
            &border,
            centre,
            1e9,
            0.3,
            1e-3,
            1e3,
            1e-5,
        );
        let dir = tempfile::tempdir().unwrap();
        let t = Instant::now();
        let (u, cpu) = calculix::run(dir.path(), &deck).unwrap();
        let wall = t.elapsed().as_secs_f64();
        println!(
            "{:<38} {:>8} {:>8} {:>8.2} {:>8.2} {:>6} {:>8} {:>9} {:>9} {:>10.3}",
            "CalculiX, same square",
            r[0],
            "",
            cpu,
            wall,
            "",
            "",
            "",
            "",
            u[2].abs() * 1e3
        );
        let ours: f64 = r[1].parse::<f64>().unwrap() + r[2].parse::<f64>().unwrap();
        println!(
            "square (tension field): formwork setup + solve {ours:.4} s CPU vs CalculiX {cpu:.2} s CPU: {:.0}x",
            cpu / ours
        );
    }
}
