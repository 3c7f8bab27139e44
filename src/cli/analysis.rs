//! The analysis part of `hexa check`: `--budget`, `--explain CODE`, `--witness DIR`. Runs
//! `hexa::analysis` on a well-formed model, adds its findings, prints the explanation and the
//! searches that are no finding (certificates, undecided searches) of a code, and writes
//! confirming runs as CSV.

use super::Exit;
use clap::Args;
use hexa::analysis;
use hexa::diag::Code;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct AnalysisArgs {
    /// Describe a finding code with a small example; with files, also list that code's
    /// certificates and undecided searches for them.
    #[arg(long, value_name = "CODE")]
    pub explain: Option<Code>,
    /// Write each confirming run of the analysis as CSV into this directory.
    #[arg(long, value_name = "DIR")]
    pub witness: Option<PathBuf>,
    /// Boxes one proof may evaluate before it gives up (the analysis's search budget).
    #[arg(long, value_name = "N", default_value_t = analysis::Options::default().budget as u32,
          value_parser = clap::value_parser!(u32).range(1..), allow_negative_numbers = true)]
    pub budget: u32,
    /// Skip the analysis (front-end findings only).
    #[arg(long)]
    pub no_analysis: bool,
}

/// `hexa check --explain CODE` without files.
pub fn explain_only(args: &AnalysisArgs) -> anyhow::Result<Exit> {
    if let Some(code) = args.explain {
        writeln!(std::io::stdout(), "{}", code.explanation())?;
    }
    Ok(Exit::Ok)
}

/// Runs the analysis on a loaded file, for a run of step `dt_s`, and adds its findings; the
/// explanation and the searches go to `out`.
pub fn extend(
    args: &AnalysisArgs,
    path: &Path,
    dt_s: f64,
    loaded: &mut hexa::Loaded,
    out: &mut String,
) -> anyhow::Result<()> {
    if let Some(code) = args.explain {
        let text = code.explanation();
        if !out.contains(text) {
            out.push_str(text);
            out.push_str("\n\n");
        }
    }
    let Some(model) = &loaded.model else {
        return Ok(());
    };
    if args.no_analysis || loaded.has_errors() {
        return Ok(());
    }
    let options = analysis::Options {
        budget: args.budget as usize,
        dt_s,
        ..Default::default()
    };
    let report = analysis::analyse(model, &options);
    loaded.diagnostics.extend(report.diagnostics);
    loaded
        .diagnostics
        .sort_by_key(|d| (d.span.start, d.span.end));
    if let Some(code) = args.explain {
        for s in report.searches.iter().filter(|s| s.code == code) {
            out.push_str(&format!("{}: {s}\n", path.display()));
        }
    }
    if let Some(dir) = &args.witness {
        std::fs::create_dir_all(dir)?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "automaton".into());
        for run in &report.runs {
            let file = dir.join(format!("{stem}-{}.csv", run.name));
            let mut w = csv::Writer::from_path(&file)?;
            w.write_record(&run.columns)?;
            for row in &run.rows {
                w.write_record(row)?;
            }
            w.flush()?;
        }
    }
    Ok(())
}
