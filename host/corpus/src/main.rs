//! `formwork-corpus`: write the generated corpus, plan it, tabulate the rows.
//!
//! - `formwork-corpus generate --out DIR [--seed S] [--coarse] [--only I,J…]`
//! - `formwork-corpus run --corpus DIR --out DIR [--formwork BIN] [--cpu-timeout S]
//!   [--wall-timeout S]
//!   [--only I,J…] [--resume] [-- EXTRA PLAN ARGS…]`
//! - `formwork-corpus table --out DIR`: table.md and summary.md from rows.jsonl.

use clap::{Parser, Subcommand};
use formwork_corpus::run::{read_rows, run, summary, table, RunOptions};
use formwork_corpus::{shape, write, Entry, Quality, COUNT};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(
    name = "formwork-corpus",
    about = "The generated shape corpus and its plan run"
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Write the corpus's mesh files and corpus.json into DIR.
    Generate {
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Seed naming the corpus.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Coarse meshes (`Quality::coarse`) for quick runs.
        #[arg(long)]
        coarse: bool,
        /// Only these corpus indices (comma-separated).
        #[arg(long, value_delimiter = ',')]
        only: Vec<usize>,
    },
    /// Plan every shape of a generated corpus and tabulate.
    Run {
        /// The generated corpus (with corpus.json).
        #[arg(long)]
        corpus: PathBuf,
        /// Output directory: rows.jsonl, table.md, summary.md, one plan per shape.
        #[arg(long)]
        out: PathBuf,
        /// The formwork binary (default: beside this one).
        #[arg(long)]
        formwork: Option<PathBuf>,
        /// CPU seconds (all threads) a plan may use before it is ended.
        #[arg(long, default_value_t = 360.0)]
        cpu_timeout: f64,
        /// Wall seconds a plan may take before it is ended.
        #[arg(long, default_value_t = 3600.0)]
        wall_timeout: f64,
        /// Only these corpus indices (comma-separated), planned in this order.
        #[arg(long, value_delimiter = ',')]
        only: Vec<usize>,
        /// Keep the rows already in rows.jsonl and plan the rest.
        #[arg(long)]
        resume: bool,
        /// Extra arguments for every `formwork plan`.
        #[arg(last = true)]
        extra: Vec<String>,
    },
    /// Rewrite table.md and summary.md from DIR/rows.jsonl.
    Table {
        /// The run's output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    match execute(Cli::parse().command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("formwork-corpus: {e}");
            ExitCode::FAILURE
        }
    }
}

fn execute(cmd: Cmd) -> Result<(), Box<dyn std::error::Error>> {
    match cmd {
        Cmd::Generate {
            out,
            seed,
            coarse,
            only,
        } => {
            let quality = if coarse {
                Quality::coarse()
            } else {
                Quality::default()
            };
            let indices: Vec<usize> = if only.is_empty() {
                (0..COUNT).collect()
            } else {
                only
            };
            let shapes = {
                use rayon::prelude::*;
                indices
                    .par_iter()
                    .map(|&i| {
                        let start = std::time::Instant::now();
                        let s = shape(seed, i, quality);
                        (s, start.elapsed().as_secs_f64())
                    })
                    .collect::<Vec<_>>()
            };
            let seconds: Vec<f64> = shapes.iter().map(|(_, t)| *t).collect();
            let shapes = shapes
                .into_iter()
                .map(|(s, _)| s)
                .collect::<Result<Vec<_>, _>>()?;
            let entries = write(&shapes, &out)?;
            for (e, t) in entries.iter().zip(&seconds) {
                eprintln!(
                    "{}: {} vertices, genus {}, {:.2} m, made in {t:.1} s",
                    e.file, e.vertices, e.genus, e.size_m
                );
            }
            eprintln!("{} shapes in {}", entries.len(), out.display());
        }
        Cmd::Run {
            corpus,
            out,
            formwork,
            cpu_timeout,
            wall_timeout,
            only,
            resume,
            extra,
        } => {
            let manifest = corpus.join("corpus.json");
            let entries: Vec<Entry> =
                serde_json::from_slice(&std::fs::read(&manifest).map_err(|e| {
                    format!(
                        "reading {}: {e} (run `formwork-corpus generate` first)",
                        manifest.display()
                    )
                })?)?;
            let entries: Vec<Entry> = if only.is_empty() {
                entries
            } else {
                only.iter()
                    .filter_map(|i| entries.iter().find(|e| e.index == *i).cloned())
                    .collect()
            };
            let formwork = match formwork {
                Some(f) => f,
                None => std::env::current_exe()?.with_file_name("formwork"),
            };
            let opts = RunOptions {
                formwork,
                out: out.clone(),
                cpu_timeout: Duration::from_secs_f64(cpu_timeout),
                wall_timeout: Duration::from_secs_f64(wall_timeout),
                extra,
                resume,
            };
            let total = entries.len();
            let mut done = 0;
            let rows = run(&corpus, &entries, &opts, |r| {
                done += 1;
                eprintln!(
                    "[{done}/{total}] {}: exit {} in {:.0} s ({} CPU s), max {} %{}",
                    r.name,
                    r.exit.map_or("timeout".into(), |c| c.to_string()),
                    r.wall_s,
                    r.cpu_s.map_or("–".into(), |c| format!("{c:.0}")),
                    r.max_rel_diag
                        .map_or("–".into(), |m| format!("{:.2}", 100.0 * m)),
                    if r.reason.is_empty() {
                        String::new()
                    } else {
                        format!(" — {}", r.reason)
                    }
                );
            })?;
            write_tables(&out, &rows)?;
        }
        Cmd::Table { out } => write_tables(&out, &read_rows(&out.join("rows.jsonl")))?,
    }
    Ok(())
}

fn write_tables(out: &Path, rows: &[formwork_corpus::run::Row]) -> std::io::Result<()> {
    std::fs::write(out.join("table.md"), table(rows))?;
    let s = summary(rows);
    std::fs::write(out.join("summary.md"), &s)?;
    print!("{s}");
    Ok(())
}
