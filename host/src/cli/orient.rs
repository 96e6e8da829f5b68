//! `formwork orient`: the stability map Φ̂(d) of a model (paper Eq. 10) on the
//! Fibonacci sphere, its peaks, and the orientations the sampling loop would start
//! local optimizations from; the map is written as an equirectangular PNG.

use super::exit::{Exit, Failure};
use super::intake_args::IntakeArgs;
use super::output::emit;
use super::progress::spinner;
use super::Ctx;
use formwork::design::render::{render_map, write_png};
use formwork::design::sampling::{sample_orientations, MapBasin, SamplingParams};
use formwork::design::sphere::to_angles;
use formwork::design::stability::StabilityError;
use formwork::design::stability_map::{MapParams, MapSample, StabilityMap};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Map the suspension stability of every hanging orientation, list its peaks and the
/// ranked starting orientations, and write the map as an image.
#[derive(Clone, Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub intake: IntakeArgs,
    /// Directory for the map image (stability_map.png); created if missing.
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub out: PathBuf,
    /// Number of Fibonacci-sphere orientations sampled.
    #[arg(long, value_name = "N", default_value_t = 10_000,
          value_parser = clap::value_parser!(u32).range(12..=1_000_000))]
    pub samples: u32,
    /// Suspension band ε as a fraction of the bounding-box diagonal: vertices within ε
    /// of the top are held by the frame.
    #[arg(long, value_name = "REL", default_value_t = 0.02, value_parser = parse_epsilon)]
    pub epsilon: f64,
    /// Largest accepted compactness L²/(4πA) of the suspended region (1 = a disk);
    /// orientations above it get Φ̂ = 0.
    #[arg(long, value_name = "C", default_value_t = 3.0, value_parser = parse_compactness)]
    pub max_compactness: f64,
    /// Stop the sampling loop when the damped prior's maximum falls below τ.
    #[arg(long, value_name = "T", default_value_t = 0.3, value_parser = parse_tau)]
    pub tau: f64,
    /// Width of the map image, pixels (the height is half of it).
    #[arg(long, value_name = "PX", default_value_t = 720,
          value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub width: u32,
}

fn parse_in(s: &str, lo: f64, hi: f64, what: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v > lo && v < hi {
        Ok(v)
    } else {
        Err(format!("{what} must lie in ({lo}, {hi}), got {v}"))
    }
}

fn parse_epsilon(s: &str) -> Result<f64, String> {
    parse_in(s, 0.0, 1.0, "ε")
}

fn parse_tau(s: &str) -> Result<f64, String> {
    parse_in(s, 0.0, 1.0, "τ")
}

fn parse_compactness(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v >= 1.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "the compactness limit must be ≥ 1 (a disk), got {v}"
        ))
    }
}

/// One orientation as reported.
#[derive(Serialize)]
struct Orientation {
    /// Unit vector d (up during the cast), model frame.
    direction: [f64; 3],
    polar_rad: f64,
    azimuth_rad: f64,
    polar_deg: f64,
    azimuth_deg: f64,
    phi: f64,
    phi_hat: f64,
    suspended_vertices: usize,
    compactness: f64,
}

impl Orientation {
    fn of(s: &MapSample) -> Self {
        let (theta, phi) = to_angles(&s.direction);
        Self {
            direction: s.direction.into(),
            polar_rad: theta,
            azimuth_rad: phi,
            polar_deg: theta.to_degrees(),
            azimuth_deg: phi.to_degrees(),
            phi: s.stability.phi,
            phi_hat: s.phi_hat,
            suspended_vertices: s.stability.suspended,
            compactness: s.stability.compactness,
        }
    }
}

#[derive(Serialize)]
struct Candidate {
    rank: usize,
    /// Order in which the sampling loop started it.
    order: usize,
    /// Φ̂ in the damped prior when it was chosen.
    prior: f64,
    #[serde(flatten)]
    orientation: Orientation,
}

#[derive(Serialize)]
struct Seconds {
    load: f64,
    map: f64,
    sampling: f64,
    image: f64,
}

#[derive(Serialize)]
struct Report {
    file: String,
    vertices: usize,
    faces: usize,
    diag_m: f64,
    samples: usize,
    epsilon_rel: f64,
    epsilon_m: f64,
    max_compactness: f64,
    tau: f64,
    /// Whether some orientation that passes the compactness filter is stable (Φ > 0).
    stable: bool,
    filtered_fraction: f64,
    /// An open-top model's opening axis (unit, model frame); null when closed.
    opening_axis: Option<[f64; 3]>,
    /// Share of the orientations that leave part of the opening below the
    /// suspension band (Φ̂ = 0; 0 on a closed model).
    off_top_fraction: f64,
    peaks: Vec<Orientation>,
    candidates: Vec<Candidate>,
    image: String,
    seconds: Seconds,
}

fn stability_failure(file: &str, e: StabilityError) -> Failure {
    match e {
        StabilityError::Mesh(m) => m.in_file(file).into(),
        StabilityError::Parameter { .. } => Failure::new(Exit::Usage, file, e),
        other => Failure::new(Exit::Invalid, file, other),
    }
}

/// Run `orient`.
pub fn run(args: &Args, ctx: &Ctx) -> Result<(), Failure> {
    let t0 = Instant::now();
    let loaded = args.intake.load()?;
    let load = t0.elapsed().as_secs_f64();

    let params = MapParams {
        samples: args.samples as usize,
        epsilon_rel: args.epsilon,
        max_compactness: args.max_compactness,
        ..MapParams::default()
    };
    let t1 = Instant::now();
    let spin = spinner("stability map");
    let map = StabilityMap::compute(&loaded.mesh, &params)
        .map_err(|e| stability_failure(&loaded.file, e))?;
    spin.finish_and_clear();
    let map_s = t1.elapsed().as_secs_f64();

    let t2 = Instant::now();
    let peaks = map.peaks();
    let sampling = SamplingParams {
        tau: args.tau,
        ..SamplingParams::default()
    };
    let candidates = sample_orientations(&map, &MapBasin::new(&map), &sampling);
    let sampling_s = t2.elapsed().as_secs_f64();

    let t3 = Instant::now();
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::new(Exit::Io, format!("creating {}", args.out.display()), e))?;
    let image_path = args.out.join("stability_map.png");
    let chosen: Vec<usize> = candidates.iter().map(|c| c.start_index).collect();
    let image = render_map(&map, args.width, args.width / 2, &peaks, &chosen);
    write_png(&image, &image_path)
        .map_err(|e| Failure::new(Exit::Io, format!("writing {}", image_path.display()), e))?;
    let image_s = t3.elapsed().as_secs_f64();

    let samples = map.samples();
    let report = Report {
        file: loaded.file.clone(),
        vertices: loaded.mesh.positions.len(),
        faces: loaded.mesh.faces.len(),
        diag_m: loaded.mesh.diag(),
        samples: samples.len(),
        epsilon_rel: args.epsilon,
        epsilon_m: map.epsilon(),
        max_compactness: args.max_compactness,
        tau: args.tau,
        stable: map.stable(),
        filtered_fraction: samples.iter().filter(|s| s.filtered).count() as f64
            / samples.len() as f64,
        opening_axis: map.opening().map(|o| o.axis.into_inner().into()),
        off_top_fraction: samples.iter().filter(|s| s.off_top).count() as f64
            / samples.len() as f64,
        peaks: peaks
            .iter()
            .map(|&i| Orientation::of(&samples[i]))
            .collect(),
        candidates: candidates
            .iter()
            .enumerate()
            .map(|(rank, c)| Candidate {
                rank,
                order: c.order,
                prior: c.prior,
                orientation: Orientation::of(&samples[c.start_index]),
            })
            .collect(),
        image: image_path.display().to_string(),
        seconds: Seconds {
            load,
            map: map_s,
            sampling: sampling_s,
            image: image_s,
        },
    };
    if !report.stable {
        tracing::warn!(file = %report.file, "no orientation is stable: the centre of mass hangs outside every suspension polygon; supports are needed");
    }
    emit(ctx, &report, |w| write_human(w, &report))
}

fn write_human(w: &mut dyn Write, r: &Report) -> std::io::Result<()> {
    writeln!(
        w,
        "{}: {} orientations, ε = {:.1} mm, {:.0} % filtered as not compact, map {:.2} s",
        r.file,
        r.samples,
        r.epsilon_m * 1e3,
        100.0 * r.filtered_fraction,
        r.seconds.map
    )?;
    if let Some(a) = r.opening_axis {
        writeln!(
            w,
            "open-top: opening axis ({:+.3}, {:+.3}, {:+.3}); {:.1} % of orientations leave the opening below the band",
            a[0],
            a[1],
            a[2],
            100.0 * r.off_top_fraction
        )?;
    }
    if !r.stable {
        writeln!(
            w,
            "warning: no stable orientation (Φ ≤ 0 everywhere): supports are needed"
        )?;
    }
    let line = |w: &mut dyn Write, lead: String, o: &Orientation| {
        writeln!(
            w,
            "{lead} d = ({:+.3}, {:+.3}, {:+.3})  θ {:6.1}°  φ {:7.1}°  Φ {:+.3}  Φ̂ {:.3}  {} held, compactness {:.2}",
            o.direction[0], o.direction[1], o.direction[2], o.polar_deg, o.azimuth_deg, o.phi, o.phi_hat,
            o.suspended_vertices, o.compactness
        )
    };
    writeln!(w, "peaks ({}):", r.peaks.len())?;
    for (k, p) in r.peaks.iter().take(10).enumerate() {
        line(w, format!("  {:2}", k + 1), p)?;
    }
    writeln!(w, "candidate orientations (sampling loop, τ = {}):", r.tau)?;
    for c in &r.candidates {
        line(w, format!("  {:2}", c.rank + 1), &c.orientation)?;
    }
    writeln!(w, "map image: {}", r.image)
}
