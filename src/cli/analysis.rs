//! The analysis part of `hexa check`: `--budget`, `--explain CODE`, `--witness DIR`. Runs
//! `hexa::analysis` on a well-formed model, adds its findings, prints the explanation and the
//! claims (certificates, undecided searches) of a code, and writes confirming runs as CSV.

use super::Exit;
use clap::Args;
use hexa::analysis;
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct AnalysisArgs {
    /// Describe a finding code with a small example; with files, also list that code's
    /// certificates and undecided searches for them.
    #[arg(long, value_name = "CODE")]
    pub explain: Option<String>,
    /// Write each confirming run of the analysis as CSV into this directory.
    #[arg(long, value_name = "DIR")]
    pub witness: Option<PathBuf>,
    /// Boxes one proof may evaluate before it gives up (the analysis's search budget).
    #[arg(long, value_name = "N", default_value_t = analysis::Options::default().budget)]
    pub budget: usize,
    /// Skip the analysis (front-end findings only).
    #[arg(long)]
    pub no_analysis: bool,
}

fn explanation(code: &str) -> anyhow::Result<&'static str> {
    analysis::explain(code).ok_or_else(|| {
        anyhow::anyhow!(
            "no explanation for `{code}`; codes: {}",
            analysis::explain::CODES.join(", ")
        )
    })
}

/// `hexa check --explain CODE` without files.
pub fn explain_only(args: &AnalysisArgs) -> anyhow::Result<Exit> {
    let code = args.explain.as_deref().unwrap_or_default();
    let text = explanation(code)?;
    writeln!(std::io::stdout(), "{text}")?;
    Ok(Exit::Ok)
}

/// Runs the analysis on a loaded file and adds its findings; the explanation (unless
/// `explained` says it was given for an earlier file) and the claims go to `out`.
pub fn extend(
    args: &AnalysisArgs,
    path: &Path,
    loaded: &mut hexa::Loaded,
    out: &mut String,
    explained: &mut bool,
) -> anyhow::Result<()> {
    if let Some(code) = &args.explain {
        let text = explanation(code)?;
        if !*explained {
            out.push_str(text);
            out.push_str("\n\n");
            *explained = true;
        }
    }
    let Some(model) = &loaded.model else {
        return Ok(());
    };
    if args.no_analysis || loaded.has_errors() {
        return Ok(());
    }
    let options = analysis::Options {
        budget: args.budget.max(1),
        ..Default::default()
    };
    let report = analysis::analyse(model, &options);
    loaded.diagnostics.extend(report.diagnostics);
    loaded
        .diagnostics
        .sort_by_key(|d| (d.span.start, d.span.end));
    if let Some(code) = &args.explain {
        for c in report.claims.iter().filter(|c| c.code == code) {
            out.push_str(&format!(
                "{}: {} [{}]\n",
                path.display(),
                c.text,
                c.status.as_str()
            ));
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
