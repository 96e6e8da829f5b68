//! Command-line options of support placement, for a subcommand to flatten in
//! (`#[command(flatten)] supports: SupportArgs`); defaults are those of
//! [`SupportOptions`].

use formwork::supports::{Aim, SupportOptions};

/// Support placement flags.
#[derive(Clone, Debug, PartialEq, clap::Args)]
pub struct SupportArgs {
    /// Place no supports at all.
    #[arg(long)]
    pub no_supports: bool,
    /// At most this many strings.
    #[arg(long, value_name = "N", default_value_t = SupportOptions::default().max_strings)]
    pub max_strings: usize,
    /// At most this many plane supports.
    #[arg(long, value_name = "N", default_value_t = SupportOptions::default().max_planes)]
    pub max_planes: usize,
    /// At most this many cables.
    #[arg(long, value_name = "N", default_value_t = SupportOptions::default().max_cables)]
    pub max_cables: usize,
    /// τ_A: smallest plane region, as a fraction of the target's surface area.
    #[arg(long, value_name = "FRACTION", default_value_t = SupportOptions::default().plane_min_area)]
    pub plane_min_area: f64,
    /// τ_e: smallest RMS deviation of a plane region, as a fraction of the bounding-box diagonal.
    #[arg(long, value_name = "FRACTION", default_value_t = SupportOptions::default().plane_min_deviation)]
    pub plane_min_deviation: f64,
    /// Keep a string only if it lowers the deviation M_d by this fraction.
    #[arg(long, value_name = "FRACTION", default_value_t = SupportOptions::default().string_min_improvement)]
    pub string_min_improvement: f64,
    /// Keep a cable only if it lowers the deviation M_d by this fraction.
    #[arg(long, value_name = "FRACTION", default_value_t = SupportOptions::default().cable_min_improvement)]
    pub cable_min_improvement: f64,
    /// Optimizer iterations of the re-optimization after each support.
    #[arg(long, value_name = "N", default_value_t = SupportOptions::default().reoptimize_iterations)]
    pub support_iterations: usize,
    /// Forward solves of the re-optimization after each support.
    #[arg(long, value_name = "N", default_value_t = SupportOptions::default().reoptimize_forward_solves,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    pub support_forward_solves: usize,
    /// What ranks the candidate supports: `statics` puts first, in each round, the
    /// plate, string or cable where the load no tension-only membrane on the target
    /// can carry points the way it acts, then the deviation's own candidate;
    /// `deviation` ranks by the deviation alone.
    #[arg(long, value_name = "statics|deviation", default_value_t = SupportOptions::default().aim)]
    pub support_aim: Aim,
}

impl SupportArgs {
    /// The placement options these flags select.
    pub fn options(&self) -> SupportOptions {
        if self.no_supports {
            return SupportOptions::none();
        }
        SupportOptions {
            max_strings: self.max_strings,
            max_planes: self.max_planes,
            max_cables: self.max_cables,
            plane_min_area: self.plane_min_area,
            plane_min_deviation: self.plane_min_deviation,
            string_min_improvement: self.string_min_improvement,
            cable_min_improvement: self.cable_min_improvement,
            reoptimize_iterations: self.support_iterations,
            reoptimize_forward_solves: self.support_forward_solves,
            aim: self.support_aim,
            ..SupportOptions::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        supports: SupportArgs,
    }

    #[test]
    fn no_flags_give_the_documented_defaults() {
        let cli = Cli::try_parse_from(["x"]).unwrap();
        assert_eq!(cli.supports.options(), SupportOptions::default());
    }

    #[test]
    fn flags_reach_the_options_and_no_supports_wins() {
        let cli =
            Cli::try_parse_from(["x", "--max-strings", "2", "--plane-min-area", "0.1"]).unwrap();
        let o = cli.supports.options();
        assert_eq!((o.max_strings, o.plane_min_area), (2, 0.1));
        let cli = Cli::try_parse_from(["x", "--no-supports", "--max-strings", "2"]).unwrap();
        let o = cli.supports.options();
        assert!(!o.planes && !o.strings && !o.cables);
        assert!(Cli::try_parse_from(["x", "--max-strings", "-1"]).is_err());
        assert!(Cli::try_parse_from(["x", "--support-forward-solves", "0"]).is_err());
        let cli = Cli::try_parse_from(["x", "--support-iterations", "0"]).unwrap();
        assert_eq!(cli.supports.options().reoptimize_iterations, 0);
        let cli = Cli::try_parse_from(["x", "--support-aim", "deviation"]).unwrap();
        assert_eq!(cli.supports.options().aim, Aim::Deviation);
        assert!(Cli::try_parse_from(["x", "--support-aim", "luck"]).is_err());
    }
}
