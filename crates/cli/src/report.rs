//! `impact report …`: measured reports (the work is in `impact-report`).

use clap::Subcommand;
use impact_report::{Progress, ReportConfig};
use std::path::PathBuf;

/// The reports `impact report` writes.
#[derive(Subcommand)]
pub(crate) enum ReportCommand {
    /// What accuracy costs in time: bounding volumes, the BVH cost model, broad phases
    /// and simulation settings, measured on this machine; writes report.md and SVG plots.
    Accuracy {
        /// Output directory (created if missing; its report files are replaced).
        #[arg(short, long, default_value = "benches/report")]
        out: PathBuf,
        /// Small sizes (seconds instead of minutes): a smoke test, not numbers to quote.
        #[arg(long)]
        quick: bool,
    },
    /// The BVH over each volume kind on the ray benchmarks' meshes (section 5 of
    /// `accuracy` alone): writes bvh-volumes.md and its plot.
    BvhVolumes {
        /// Output directory (created if missing; its files are replaced).
        #[arg(short, long, default_value = "benches/report")]
        out: PathBuf,
        /// Small meshes (seconds): a smoke test, not numbers to quote.
        #[arg(long)]
        quick: bool,
    },
}

/// Runs the report and prints where it went.
pub(crate) fn report(command: &ReportCommand) -> Result<(), String> {
    match command {
        ReportCommand::Accuracy { out, quick } => {
            let config = if *quick {
                ReportConfig::quick()
            } else {
                ReportConfig::full()
            };
            let report =
                impact_report::run(&config, out, &Progress::bar()).map_err(|e| e.to_string())?;
            println!(
                "wrote {} files to {} in {:.1} s",
                report.files.len(),
                out.display(),
                report.elapsed.as_secs_f64()
            );
            for f in &report.files {
                println!("  {}", f.display());
            }
            Ok(())
        }
        ReportCommand::BvhVolumes { out, quick } => {
            let config = if *quick {
                ReportConfig::quick()
            } else {
                ReportConfig::full()
            };
            let (_, text) = impact_report::bvh_volumes(&config, out, &Progress::bar())
                .map_err(|e| e.to_string())?;
            let md = out.join("bvh-volumes.md");
            std::fs::write(&md, text).map_err(|e| format!("{}: {e}", md.display()))?;
            println!("wrote {}", md.display());
            Ok(())
        }
    }
}
