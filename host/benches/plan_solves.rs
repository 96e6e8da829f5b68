//! The forward solves of `formwork plan`: for S_round and star_round of
//! ../shared/meshes (mm, scaled to 0.5 m, the default working mesh, 8 panels,
//! StVK, no supports), the solve of the naive design from the target and the
//! whole panel optimization (one start, 20 iterations, at most 60 forward
//! solves), each with the line-search Newton (the default) and with the
//! trust-region end game ([`formwork::solve::Method`]), in the same run; then
//! three warm trial solves from the trust region's naive equilibrium with
//! both. Prints CPU seconds, counters, the energy and objective reached, and
//! how far apart the two methods' equilibria are.
//!
//! `cargo bench -p formwork --bench plan_solves`. Each case runs in its own
//! child process; times are the process's CPU seconds (the machine may be
//! shared). Prints `SKIP` when the meshes are missing.

mod support;

use std::path::Path;
use std::process::Command;

use formwork::design::optimize::evaluate::Evaluator;
use formwork::design::optimize::search::search;
use formwork::design::optimize::{OptimizeOptions, Problem};
use formwork::design::sampling::SamplingParams;
use formwork::mesh::intake::Units;
use formwork::solve::Method;
use support::{meshes, peak_up, plan_design, process_cpu_seconds};

/// One case; prints `cold_cpu cold_iterations cold_factorizations cold_cg
/// cold_energy opt_cpu forward_solves iterations objective max_rel mean_rel`
/// and writes the naive equilibrium to `out`.
fn run_case(mesh: &Path, method: Method, exact_below: f64, out: &Path) {
    let mut options = OptimizeOptions {
        max_iterations: 20,
        max_forward_solves: 60,
        target_max_rel: Some(0.015),
        ..OptimizeOptions::compensated()
    };
    options.newton.method = method;
    options.newton.exact_below = exact_below;
    let (design, map) = plan_design(mesh, Units::Mm);
    let up = peak_up(&map);
    let problem = Problem::new(&design, options.physical.clone(), options.weights);
    let params = problem.params_of(&design, up);
    let mut ev = Evaluator::new(&problem, options.newton.clone());
    let c0 = process_cpu_seconds();
    let point = ev.point(&params, None, None).unwrap();
    let cold = process_cpu_seconds() - c0;
    let eq = &point.equilibrium;
    assert!(eq.converged && eq.residual_rel <= options.newton.tolerance);
    let text: String = eq
        .positions
        .iter()
        .map(|p| format!("{} {} {}\n", p.x, p.y, p.z))
        .collect();
    std::fs::write(out, text).unwrap();
    let warm = if method == Method::TrustRegion {
        warm_trials(&problem, &params, &point, &options)
    } else {
        "-".to_string()
    };
    let c1 = process_cpu_seconds();
    let sampling = SamplingParams {
        max_runs: 1,
        ..SamplingParams::default()
    };
    let found = search(&design, &map, &sampling, &options).unwrap();
    let opt = process_cpu_seconds() - c1;
    let best = &found.best;
    assert!(best.residual_rel <= options.newton.tolerance);
    println!(
        "{:.2} {} {} {} {:.6} {:.2} {} {} {:.6e} {:.5} {:.5} {}",
        cold,
        eq.stats.iterations,
        eq.stats.factorizations,
        eq.stats.cg_iterations,
        eq.terms.total(),
        opt,
        best.forward_solves,
        best.iterations,
        best.final_objective,
        best.deviation.max_rel_diag,
        best.deviation.mean_rel_diag,
        warm,
    );
}

/// Warm trial solves as the optimizer makes them: the panels moved against
/// the objective's gradient so that the largest panel-vertex move is 0.5, 2
/// and 8 mm, each started from the first-order prediction of the naive
/// equilibrium and solved with both methods; returns `cpu_line_search,
/// cpu_trust_region, largest distance between their equilibria (m)` per trial,
/// joined by `;`.
fn warm_trials(
    problem: &Problem,
    params: &formwork::design::optimize::Params,
    point: &formwork::design::optimize::evaluate::Point,
    options: &OptimizeOptions,
) -> String {
    let mut ev = Evaluator::new(problem, options.newton.clone());
    let grad = ev.gradient(point, 1e-8).unwrap();
    let gmax = grad.panel.iter().map(|g| g.norm()).fold(0.0, f64::max);
    let mut out = Vec::new();
    for mm in [0.5, 2.0, 8.0] {
        let mut next = params.clone();
        for (x, g) in next.panel.iter_mut().zip(&grad.panel) {
            *x -= g * (mm * 1e-3 / gmax);
        }
        let dx = ev.predict(point, &next).unwrap();
        let x0: Vec<_> = point
            .equilibrium
            .positions
            .iter()
            .zip(&dx)
            .map(|(p, d)| p + d)
            .collect();
        let mut row = Vec::new();
        let mut eqs = Vec::new();
        for method in [Method::LineSearch, Method::TrustRegion] {
            let mut newton = options.newton.clone();
            newton.method = method;
            let mut e = Evaluator::new(problem, newton);
            let c = process_cpu_seconds();
            let p = e.point(&next, Some(&x0), None).unwrap();
            row.push(format!("{:.2}", process_cpu_seconds() - c));
            eqs.push(p.equilibrium.positions);
        }
        let diff = eqs[0]
            .iter()
            .zip(&eqs[1])
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        row.push(format!("{diff:.3e}"));
        out.push(row.join(","));
    }
    out.join(";")
}

fn read_positions(path: &Path) -> Vec<[f64; 3]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--case") {
        let method = match args[i + 2].as_str() {
            "line_search" => Method::LineSearch,
            _ => Method::TrustRegion,
        };
        let exact_below = args[i + 4].parse().unwrap();
        run_case(
            Path::new(&args[i + 1]),
            method,
            exact_below,
            Path::new(&args[i + 3]),
        );
        return;
    }
    // `--exact-below X` sets the trust region's hand-over residual, `--mesh
    // NAME` runs one mesh only.
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .map(|i| args[i + 1].clone())
    };
    let exact_below = flag("--exact-below").unwrap_or_else(|| {
        formwork::solve::NewtonParams::default()
            .exact_below
            .to_string()
    });
    let only = flag("--mesh");
    let dir = meshes();
    if !dir.join("S_round.stl").exists() {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "plan_solves bench: no meshes at {}",
            dir.display()
        );
        eprintln!("SKIP: plan_solves bench: no meshes at {}", dir.display());
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    println!("plan's forward solves, release build; times are process CPU seconds");
    println!(
        "{:<26} {:>7} {:>6} {:>7} {:>6} {:>11} {:>7} {:>6} {:>5} {:>10} {:>8} {:>8}",
        "case",
        "cold s",
        "iters",
        "factors",
        "cg",
        "energy J",
        "opt s",
        "solves",
        "steps",
        "objective",
        "max %",
        "mean %"
    );
    println!("trust region hands over at a relative residual of {exact_below}");
    for name in ["S_round.stl", "star_round.stl"] {
        if only.as_ref().is_some_and(|o| o != name) {
            continue;
        }
        let mut cpu = Vec::new();
        let mut eqs = Vec::new();
        for method in ["line_search", "trust_region"] {
            let out = tmp.path().join(format!("{name}.{method}"));
            let exe = std::env::current_exe().unwrap();
            let o = Command::new(exe)
                .arg("--case")
                .arg(dir.join(name))
                .arg(method)
                .arg(&out)
                .arg(&exact_below)
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let r: Vec<String> = String::from_utf8_lossy(&o.stdout)
                .split_whitespace()
                .map(str::to_string)
                .collect();
            let pct = |s: &str| s.parse::<f64>().unwrap() * 100.0;
            println!(
                "{:<26} {:>7} {:>6} {:>7} {:>6} {:>11} {:>7} {:>6} {:>5} {:>10} {:>8.3} {:>8.3}",
                format!("{name}, {method}"),
                r[0],
                r[1],
                r[2],
                r[3],
                r[4],
                r[5],
                r[6],
                r[7],
                r[8],
                pct(&r[9]),
                pct(&r[10])
            );
            cpu.push((
                r[0].parse::<f64>().unwrap(),
                r[5].parse::<f64>().unwrap(),
                r[6].parse::<f64>().unwrap(),
            ));
            eqs.push(read_positions(&out));
            if method == "trust_region" {
                for (k, t) in r[11].split(';').enumerate() {
                    let f: Vec<f64> = t.split(',').map(|v| v.parse().unwrap()).collect();
                    println!(
                        "  warm trial {k}: line search {:.2} s, trust region {:.2} s ({:.2}x), equilibria differ by up to {:.4} mm",
                        f[0], f[1], f[0] / f[1], f[2] * 1e3
                    );
                }
            }
        }
        let diff = eqs[0]
            .iter()
            .zip(&eqs[1])
            .map(|(a, b)| {
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            })
            .fold(0.0, f64::max);
        println!(
            "  {name}: line search / trust region CPU: naive solve {:.2}x, optimization {:.2}x, per forward solve {:.2}x; naive equilibria differ by up to {:.3} mm",
            cpu[0].0 / cpu[1].0,
            cpu[0].1 / cpu[1].1,
            (cpu[0].1 / cpu[0].2) / (cpu[1].1 / cpu[1].2),
            diff * 1e3
        );
    }
}
