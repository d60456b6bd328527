//! `railwear bench WHAT`: micro-benchmarks that print medians (criterion has the full set).

use super::CliError;

/// Flags of `railwear bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Which benchmark.
    pub what: BenchWhat,
}

/// The benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchWhat {
    /// FASTSIM per-call time at 81×81 and 25×25.
    Fastsim,
    /// Bogie time simulation: 20 s at 52 m/s, full scale, SHE and FASTSIM 25×25.
    Simulate,
    /// Wear campaigns: examples/paper-full-scale.json, examples/regional-100000km.json and the
    /// first 40 updates of examples/curved-line-100000km.json, median of 3 runs each.
    Campaign,
    /// A wear.scale calibration beside one campaign of the same case (wall times, ratio).
    Calibration,
    /// A wear.scale + wear.flange_scale calibration of the same case: campaigns run, wall time.
    CalibrationSearch,
}

/// Run the subcommand.
pub fn run(args: BenchArgs) -> Result<(), CliError> {
    match args.what {
        BenchWhat::Fastsim => super::contact::bench(),
        BenchWhat::Simulate => super::dynamics::bench(),
        BenchWhat::Campaign => super::run::bench(),
        BenchWhat::Calibration => super::calibrate::bench(),
        BenchWhat::CalibrationSearch => super::calibrate::bench_search(),
    }
}
