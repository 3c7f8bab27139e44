//! `hexa study`: reads a study (a file, or the short form's options), its automata and worlds,
//! runs the runs of its shard that its results file does not hold yet, in parallel (rayon),
//! appending each row as it finishes, then prints the summary table and draws the plots;
//! `hexa study merge` joins shards' results files. The runs, the rows, the reading of a results
//! file's lines and what a resume and a merge make of them are `hexa_sim::study`'s; this module
//! reads and writes the files and holds their locks.

use super::lock::Lock;
use super::run::{install_interrupt_handler, interrupted};
use super::world::read;
use super::{eoutln, outln, AfterWork, Exit};
use anyhow::{anyhow, bail, Context};
use clap::{Args, Subcommand};
use hexa_sim::study::results::{self, Format, Merge, Reader, Resume};
use hexa_sim::study::summary::Summary;
use hexa_sim::study::{parse_spec, AutomatonSpec, Plan, Row, Shard, ShardError, StudySpec};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Run a study: automata × worlds × parameters × seeds × noise, one row per run.
#[derive(Debug, Args)]
#[command(
    args_conflicts_with_subcommands = true,
    after_help = "Examples:\n  hexa study examples/studies/compare.toml --plots plots/\n  hexa study --automata automata/navigation.ha --worlds 'worlds/*.toml' --generate maze:20\n  hexa study compare.toml --shard 2/10 --out runs.2.jsonl     # the third of ten shards\n  hexa study compare.toml --shard env/10 --out runs.$SLURM_ARRAY_TASK_ID.jsonl\n  hexa study merge runs.*.jsonl -o runs.jsonl\n\nRows are appended to the results file (--out; `.csv` for CSV, else JSON lines) as runs finish; a study started again skips the runs its results file holds. One study at a time writes a results file: a second one started with the same --out exits (or, with --wait, waits). RAYON_NUM_THREADS sets the threads (default: every core). Exit codes: 0 the study ran (its runs may have failed: that is a result), 1 an error after runs were done (the results file keeps the rows written, whole), 2 bad input or a results file another study is writing (nothing ran), 130 interrupted (rerun to resume)."
)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    /// The study file (TOML; see the README).
    #[arg(value_name = "STUDY.toml")]
    pub file: Option<PathBuf>,
    /// Short form: the automata (`.ha` files).
    #[arg(long, num_args = 1.., value_name = "FILE.ha", conflicts_with = "file")]
    pub automata: Vec<PathBuf>,
    /// Short form: scenario files or globs (quoted: `'worlds/*.toml'`).
    #[arg(long, num_args = 1.., value_name = "GLOB", conflicts_with = "file")]
    pub worlds: Vec<String>,
    /// Short form: generated worlds, `KIND:COUNT` or `KIND:COUNT:SIZE` (seeds 0..COUNT).
    #[arg(long, value_name = "KIND:COUNT[:SIZE]", conflicts_with = "file")]
    pub generate: Vec<String>,
    /// Short form: the study's seed.
    #[arg(long, conflicts_with = "file")]
    pub seed: Option<u64>,
    /// Short form: runs of each combination, each with its own seed.
    #[arg(long, conflicts_with = "file")]
    pub seeds: Option<u32>,
    /// Short form: the time limit of every run, s.
    #[arg(
        long,
        value_name = "S",
        conflicts_with = "file",
        allow_negative_numbers = true
    )]
    pub until: Option<f64>,
    /// The results file (default: NAME.jsonl, NAME.shard-K-of-N.jsonl for a shard).
    #[arg(long, short = 'o', value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Run only the K-th of N slices (0 <= K < N: the runs whose number is K modulo N);
    /// `env/N` takes K from JOB_COMPLETION_INDEX (Kubernetes) or SLURM_ARRAY_TASK_ID (Slurm).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Draw the plots into this directory: comparison.svg, sweep-PARAM.svg, worst.svg.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Write the summary's tables into this Markdown file (again for more), between its lines
    /// `<!-- study NAME TABLE -->` and `<!-- end study -->` (NAME the study's; TABLE summary,
    /// kinds, paired, time-limit, arrival or runs); the rest of the file is kept.
    #[arg(long, value_name = "FILE.md")]
    pub markdown: Vec<PathBuf>,
    /// The worst runs drawn in worst.svg.
    #[arg(long, default_value_t = 9)]
    pub worst: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// When another study is writing the results file, wait for it to end (then resume from
    /// its rows) instead of exiting.
    #[arg(long)]
    pub wait: bool,
}

#[derive(Debug, Subcommand)]
pub enum StudyCommand {
    /// Join results files (shards) into one, by run number; print the summary.
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The results files to join (`.csv` or JSON lines).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// The merged file (`.csv` for CSV, else JSON lines).
    #[arg(long, short = 'o', value_name = "FILE", required = true)]
    pub out: PathBuf,
    /// Exit 1 unless every run of the study is merged (the merged file is written either way).
    #[arg(long)]
    pub complete: bool,
    /// When another study or merge is writing the merged file, wait for it to end instead of
    /// exiting.
    #[arg(long)]
    pub wait: bool,
}

/// The shard of `--shard`, `env/N` read from the environment.
fn shard(arg: Option<&str>) -> anyhow::Result<Shard> {
    let Some(arg) = arg else {
        return Ok(Shard::ALL);
    };
    let spec = match arg.strip_prefix("env/") {
        Some(n) => {
            let vars = ["JOB_COMPLETION_INDEX", "SLURM_ARRAY_TASK_ID"];
            let found: Vec<(&str, String)> = vars
                .iter()
                .filter_map(|v| std::env::var(v).ok().map(|k| (*v, k)))
                .collect();
            match found.as_slice() {
                [] => bail!(
                    "--shard env/{n}: neither JOB_COMPLETION_INDEX nor SLURM_ARRAY_TASK_ID is set"
                ),
                [(_, k)] => format!("{k}/{n}"),
                [(a, k), (b, l)] if k != l => {
                    bail!("--shard env/{n}: {a}={k} and {b}={l} disagree")
                }
                [(_, k), _] => format!("{k}/{n}"),
                _ => unreachable!("two variables at most"),
            }
        }
        None => arg.to_string(),
    };
    spec.parse()
        .map_err(|e: ShardError| anyhow!("--shard: {e}"))
}

/// A study file's or the short form's plan, and the study's name.
fn plan(args: &StudyArgs) -> anyhow::Result<(Plan, String)> {
    // The study file and its text, for the places of its errors.
    let mut source: Option<(&Path, String)> = None;
    let (spec, base, name) = match &args.file {
        Some(path) => {
            let text = read(path, &super::input::STUDY)?;
            let spec = parse_spec(&text).map_err(|e| anyhow!("{}: {e}", path.display()))?;
            let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
            let name = spec
                .name
                .clone()
                .unwrap_or_else(|| hexa::studies::stem(path));
            source = Some((path, text));
            (spec, base, name)
        }
        None => {
            if args.automata.is_empty() {
                bail!("give a study file, or --automata with --worlds or --generate (see --help)");
            }
            let mut spec = StudySpec {
                seed: args.seed.unwrap_or(0),
                seeds: args.seeds,
                until: args.until,
                automata: args
                    .automata
                    .iter()
                    .map(|p| AutomatonSpec {
                        file: Some(p.display().to_string()),
                        ..AutomatonSpec::default()
                    })
                    .collect(),
                ..StudySpec::default()
            };
            if !args.worlds.is_empty() {
                spec.worlds.push(hexa_sim::study::WorldSpec {
                    files: Some(hexa_sim::study::Paths::Many(args.worlds.clone())),
                    ..Default::default()
                });
            }
            for g in &args.generate {
                let parts: Vec<&str> = g.split(':').collect();
                let bad = || {
                    anyhow!(
                        "--generate {g}: give KIND:COUNT or KIND:COUNT:SIZE (rooms, clutter, maze)"
                    )
                };
                let (kind, count, size) = match parts.as_slice() {
                    [k, c] => (*k, c.parse().map_err(|_| bad())?, None),
                    [k, c, s] => (
                        *k,
                        c.parse().map_err(|_| bad())?,
                        Some(s.parse().map_err(|_| bad())?),
                    ),
                    _ => return Err(bad()),
                };
                spec.worlds.push(hexa_sim::study::WorldSpec {
                    generate: Some(kind.to_string()),
                    count: Some(count),
                    size,
                    ..Default::default()
                });
            }
            (spec, PathBuf::new(), "study".to_string())
        }
    };
    let source = source.as_ref().map(|(path, text)| (*path, text.as_str()));
    let plan = hexa::studies::plan(&spec, source, &base, &hexa::input::Disk)?;
    Ok((plan, name))
}

fn read_rows(path: &Path, mut f: impl FnMut(Row) -> anyhow::Result<()>) -> anyhow::Result<u64> {
    let file = File::open(path).with_context(|| format!("cannot read `{}`", path.display()))?;
    let mut reader = BufReader::new(file);
    let mut rows = Reader::new(Format::of(path));
    let mut line = Vec::new();
    loop {
        let limit = super::input::MAX_RESULTS_ROW_BYTES;
        let n = super::input::read_line_limited(&mut reader, &mut line, limit)
            .with_context(|| format!("cannot read `{}`", path.display()))?;
        let Some(n) = n else {
            bail!(
                "{}:{}: a line longer than {}: this is no results file of `hexa study`",
                path.display(),
                rows.lines() + 1,
                super::input::size(limit)
            );
        };
        if n == 0 {
            break;
        }
        let row = rows
            .line(&line)
            .map_err(|e| anyhow!("{}:{e}", path.display()))?;
        if let Some(row) = row {
            f(row)?;
        }
        if rows.is_cut() {
            break;
        }
    }
    Ok(rows.whole_bytes())
}

/// Appends rows to a results file, whole rows at a time.
struct Results {
    file: File,
    format: Format,
    /// The file's length: its whole rows.
    len: u64,
    /// The rows written by this process.
    written: u64,
}

impl Results {
    /// Opens `path` to append, first cutting off a last row written only in part; writes the
    /// CSV header to a new CSV file, and refuses a CSV file of other columns (rows appended to
    /// it would not read back).
    fn open(path: &Path, whole_bytes: u64) -> anyhow::Result<Results> {
        let format = Format::of(path);
        let csv = format == Format::Csv;
        let file = OpenOptions::new()
            .create(true)
            .read(true)
            .append(true)
            .open(path)
            .with_context(|| format!("cannot open `{}`", path.display()))?;
        let len = file.metadata()?.len();
        let header = if csv {
            results::csv_header()
        } else {
            Vec::new()
        };
        if csv && whole_bytes > 0 {
            let mut first = String::new();
            BufReader::new(&file)
                .read_line(&mut first)
                .with_context(|| format!("cannot read `{}`", path.display()))?;
            if first.as_bytes() != header.as_slice() {
                bail!(
                    "`{}` has other columns than this hexa writes (written by another version?): give another --out, or `hexa study merge` it into a new file first",
                    path.display()
                );
            }
        }
        if len > whole_bytes {
            file.set_len(whole_bytes)?;
        }
        let mut results = Results {
            file,
            format,
            len: whole_bytes,
            written: 0,
        };
        if csv && whole_bytes == 0 {
            results
                .append(&header)
                .with_context(|| format!("cannot write `{}`", path.display()))?;
        }
        Ok(results)
    }

    /// Appends `bytes`; a write that fails (a full disk) is cut off, so that the file keeps
    /// whole rows.
    fn append(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        match self.file.write_all(bytes).and_then(|()| self.file.flush()) {
            Ok(()) => {
                self.len += bytes.len() as u64;
                Ok(())
            }
            Err(e) => {
                let _ = self.file.set_len(self.len);
                Err(e)
            }
        }
    }

    fn write(&mut self, row: &Row) -> anyhow::Result<()> {
        self.append(&results::row_bytes(row, self.format))?;
        self.written += 1;
        Ok(())
    }
}

pub fn run(args: StudyArgs) -> anyhow::Result<Exit> {
    if let Some(StudyCommand::Merge(m)) = args.command {
        return merge(m);
    }
    let shard = shard(args.shard.as_deref())?;
    let (plan, name) = plan(&args)?;
    // A Markdown file whose markers cannot be filled is refused before any run.
    for path in &args.markdown {
        let text = read(path, &super::input::MARKDOWN)?;
        hexa_sim::study::summary::fill_markdown(&text, &name, &Summary::new(0))
            .map_err(|e| anyhow!("--markdown `{}`: {e}", path.display()))?;
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(if shard == Shard::ALL {
            format!("{name}.jsonl")
        } else {
            format!("{name}.shard-{}-of-{}.jsonl", shard.index, shard.count)
        })
    });
    // A study reads its results back (to resume, and for the summary): a FIFO or a device
    // cannot be.
    if std::fs::metadata(&out).is_ok_and(|m| !m.is_file()) {
        bail!(
            "`{}` is not a regular file: a study reads its results file back (to resume, and for the summary); give a file as --out",
            out.display()
        );
    }
    // One study at a time reads and appends the results file, until this one ends.
    let _lock = Lock::take(&out, args.wait)?;
    // Resume: the runs the results file holds are done.
    let mut resume = Resume::new(&plan);
    let whole = if out.exists() {
        read_rows(&out, |row| {
            resume
                .add(&row)
                .map_err(|e| anyhow!("`{}` {e}: give another --out, or remove it", out.display()))
        })?
    } else {
        0
    };
    let (in_shard, todo) = resume.todo(shard);
    let in_shard = in_shard as usize;
    eoutln!(
        "study `{name}`: {} runs ({} automata, {} worlds), {} in this shard, {} done, {} to run; results in `{}`",
        plan.len(),
        plan.automata.len(),
        plan.worlds.len(),
        in_shard,
        in_shard - todo.len(),
        todo.len(),
        out.display()
    )?;
    let results = Mutex::new(Results::open(&out, whole)?);
    install_interrupt_handler()?;
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::with_draw_target(Some(todo.len() as u64), ProgressDrawTarget::hidden())
    } else {
        ProgressBar::new(todo.len() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let failed: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let stop = || interrupted() || failed.lock().is_ok_and(|f| f.is_some());
    todo.par_iter().for_each(|&i| {
        if stop() {
            return;
        }
        if let Some(row) = plan.run(i, &stop) {
            let written = results
                .lock()
                .map_err(|_| anyhow!("a writer failed"))
                .and_then(|mut r| {
                    r.write(&row)
                        .with_context(|| format!("cannot write `{}`", out.display()))
                });
            if let Err(e) = written {
                if let Ok(mut f) = failed.lock() {
                    f.get_or_insert(e);
                }
            }
            bar.inc(1);
        }
    });
    bar.finish_and_clear();
    let written = results.into_inner().map_or(0, |r| r.written);
    // What the results file holds from here on: whatever fails now fails after the work.
    let scope = if shard == Shard::ALL {
        "study"
    } else {
        "shard"
    };
    let kept = |what: &str| {
        format!(
            "{} of the {scope}'s {in_shard} runs are in `{}` ({} of them run now){what}",
            in_shard - todo.len() + written as usize,
            out.display(),
            written
        )
    };
    if let Some(e) = failed.into_inner().ok().flatten() {
        return Err(AfterWork::wrap(
            e,
            kept(", in whole rows; run the same command again to go on"),
        ));
    }
    if interrupted() {
        eoutln!(
            "interrupted: the finished runs are in `{}`; run the same command again to go on",
            out.display()
        )?;
        return Ok(Exit::Interrupted);
    }
    let after = |e: anyhow::Error| AfterWork::wrap(e, kept(""));
    let mut summary = Summary::new(args.worst);
    summary.time_limit = Some(plan.time_limit());
    summary.tolerance = plan.settings.tolerance;
    read_rows(&out, |row| {
        summary.add(&row);
        Ok(())
    })
    .map_err(after)?;
    outln!("{}", summary.report()).map_err(|e| after(e.into()))?;
    for path in &args.markdown {
        markdown(path, &name, &summary).map_err(after)?;
    }
    if let Some(dir) = &args.plots {
        plots(&plan, &summary, dir, &name).map_err(after)?;
    }
    Ok(Exit::Clean)
}

/// Writes the summary's tables into the Markdown file `path` between its markers of study
/// `name`.
fn markdown(path: &Path, name: &str, summary: &Summary) -> anyhow::Result<()> {
    let text = read(path, &super::input::MARKDOWN)?;
    let filled = hexa_sim::study::summary::fill_markdown(&text, name, summary)
        .map_err(|e| anyhow!("--markdown `{}`: {e}", path.display()))?;
    if filled != text {
        super::output::write_whole(path, filled.as_bytes(), false)?;
    }
    eoutln!("tables of study `{name}` in `{}`", path.display())?;
    Ok(())
}

/// Draws the plots: the comparison, one per swept parameter, and the worst runs (run again).
fn plots(plan: &Plan, summary: &Summary, dir: &Path, name: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create `{}`", dir.display()))?;
    let write = |file: String, svg: String| {
        let path = dir.join(file);
        super::output::write_whole(&path, svg.as_bytes(), false)
    };
    write(
        "comparison.svg".into(),
        hexa_sim::plot::comparison_svg(
            &format!("{name}: success rate and path ratio"),
            &summary.bars(),
        ),
    )?;
    for parameter in summary.sweeps.keys() {
        write(
            format!("sweep-{parameter}.svg"),
            hexa_sim::plot::sweep_svg(
                &format!("{name}: against {parameter}"),
                parameter,
                &summary.sweep(parameter),
            ),
        )?;
    }
    let stop = || interrupted();
    let worst: Vec<_> = summary
        .worst
        .par_iter()
        .filter_map(|(_, i)| plan.trajectory(*i, &stop))
        .collect();
    write(
        "worst.svg".into(),
        hexa_sim::plot::trajectory_grid_svg(&format!("{name}: the worst runs"), &worst, 3),
    )?;
    eoutln!("plots in `{}`", dir.display())?;
    Ok(())
}

/// `hexa study merge`.
fn merge(args: MergeArgs) -> anyhow::Result<Exit> {
    let mut merge = Merge::new();
    let _lock = Lock::take(&args.out, args.wait)?;
    let own = super::lock::lock_path(&args.out);
    for path in &args.files {
        let held = (super::lock::lock_path(path) != own).then(|| Lock::holder_of(path));
        if let Some(pid) = held.flatten() {
            eoutln!(
                "note: `{}` is being written by a study ({}): its rows so far are merged",
                path.display(),
                Lock::describe(pid)
            )?;
        }
        read_rows(path, |row| {
            merge.add(row).map_err(|e| match e {
                results::MergeError::OtherStudy { .. } => anyhow!("`{}` {e}", path.display()),
                results::MergeError::Conflict { .. } => anyhow!("{e} (`{}`)", path.display()),
            })
        })?;
    }
    // Emptied in place (`Results::open` with no whole rows): a symlink keeps pointing at its
    // target, which gets the rows, and a device or FIFO is written as it is.
    let mut out = Results::open(&args.out, 0)?;
    let mut summary = Summary::new(0);
    for row in merge.rows() {
        out.write(row)
            .with_context(|| format!("cannot write `{}`", args.out.display()))
            .map_err(|e| {
                AfterWork::wrap(
                    e,
                    format!(
                        "`{}` holds the first {} of the {} runs, in whole rows",
                        args.out.display(),
                        out.written,
                        merge.len()
                    ),
                )
            })?;
        summary.add(row);
    }
    let account = merge.account();
    let merged = account.merged;
    let shown = args.out.display();
    let absent = &account.absent;
    match account.total {
        None => eoutln!(
            "{merged} runs merged into `{shown}` (how many runs the study has is unknown: its rows were written by a hexa that did not record it)"
        )?,
        Some(total) if absent.is_empty() => {
            eoutln!("{merged} of {total} runs merged into `{shown}`; none is absent")?
        }
        Some(total) => {
            const LISTED: usize = 10;
            let mut list: Vec<String> = absent.iter().take(LISTED).map(u64::to_string).collect();
            if absent.len() > LISTED {
                list.push("…".into());
            }
            let shards = (account.shards.as_ref()).map_or_else(String::new, |(ks, n)| {
                let names: Vec<String> = ks.iter().map(|k| format!("{k}/{n}")).collect();
                let s = if names.len() == 1 { "" } else { "s" };
                format!(" (shard{s} {}?)", names.join(", "))
            });
            eoutln!(
                "{merged} of {total} runs merged into `{shown}`; {} absent: run{} {}{shards}",
                absent.len(),
                if absent.len() == 1 { "" } else { "s" },
                list.join(", ")
            )?;
        }
    }
    outln!("{}", summary.report())?;
    if args.complete && !account.is_complete() {
        eoutln!(
            "error: the merge is not complete (--complete): {}",
            if absent.is_empty() {
                "the rows do not say how many runs their study has".to_string()
            } else {
                format!(
                    "{} of the study's runs are absent; `{shown}` holds the {merged} merged",
                    absent.len()
                )
            }
        )?;
        return Ok(Exit::Findings);
    }
    Ok(Exit::Clean)
}
