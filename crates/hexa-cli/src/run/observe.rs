//! The command line's observer of a run: it feeds the trace (`trace`), the events (`events`),
//! the detectors' findings (`hexa::report::Findings`) and the behaviour sequence as the run goes,
//! sends the buffers to the files at row boundaries (the events first, and a block of rows to
//! the trace's writer only once the events before it are written, so that the events are never
//! behind the trace), moves the progress bar, answers a signal's request to stop, draws the
//! plots at the end and puts the files in place.

use super::{interrupted, RunArgs};
use crate::events::Events;
use crate::output::{Output, Placed};
use crate::trace::{Format, Trace};
use anyhow::bail;
use hexa::closed::VariableTracks;
use hexa::report::Findings;
use hexa_core::ir::Compiled;
use hexa_core::sema::model::Model;
use hexa_exec::trace::Columns;
use hexa_exec::{Event, NoPlant, Observer, Probe, Record, Sequence, Summary};
use hexa_sim::plot;
use hexa_sim::stats::{ReplayTracks, Tracks};
use hexa_sim::world::scenario::Scenario;
use hexa_sim::{PlantState, RobotPlant};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The buffered text that makes the files be written at the next row boundary, bytes.
const SYNC_BYTES: usize = 64 * 1024;
/// The longest the files lag the run, checked every 64 rows.
const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// The progress bar (on stderr, when it is a terminal): how much of the time limit is
/// simulated, and when the time limit would be reached at the pace so far (a run may end
/// before, at rest or stopped).
pub const PROGRESS: &str =
    "{bar:40} {percent:>3}% of the time limit, {msg} simulated, {elapsed} wall, ETA {eta}";

/// The progress bar ([`PROGRESS`]) of a run with the time limit `until_s` (s), started
/// `elapsed` ago, drawn on `target`.
fn progress_bar(
    until_s: f64,
    elapsed: Duration,
    target: indicatif::ProgressDrawTarget,
) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(Some((until_s * 1000.0) as u64), target)
        .with_elapsed(elapsed);
    bar.set_style(
        indicatif::ProgressStyle::with_template(PROGRESS)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Moves the bar to the simulated time `t_s` (s).
fn show_progress(bar: &indicatif::ProgressBar, t_s: f64) {
    bar.set_position((t_s * 1000.0) as u64);
    bar.set_message(format!("{t_s:.1} s"));
}

/// The command line's observer of a run: the files as they are written, the detectors'
/// findings, the progress bar, and whether a signal asked the run to stop.
pub struct RunObserver<'a> {
    trace: Option<Trace>,
    events: Option<Events<'a>>,
    /// The plots and the replay page (robot runs only), created with the other files and
    /// drawn at the end.
    pub plot: Option<Output>,
    pub series: Option<Output>,
    pub html: Option<Output>,
    /// The first error writing a file: the run goes on, and its files are kept as `FILE.partial`.
    io_error: Option<String>,
    pub findings: Findings<'a>,
    /// The behaviours in the order the run entered them.
    pub sequence: Sequence,
    progress: Option<indicatif::ProgressBar>,
    progress_allowed: bool,
    pub started: Instant,
    /// When the buffers last went to the files.
    synced: Instant,
    until_s: f64,
    records: u64,
}

impl<'a> RunObserver<'a> {
    /// Creates the output files (as `FILE.PID.partial`, see `cli::output`), all or none; the
    /// replay page only for a robot run.
    pub fn create(
        args: &RunArgs,
        model: &'a Model,
        code: &'a Compiled,
        src: &'a str,
        (dt_s, until_s, out_every): (f64, f64, u64),
        (plant_columns, recorded): (Option<Vec<String>>, &[(String, Probe)]),
    ) -> anyhow::Result<Self> {
        let robot = plant_columns.is_some();
        let drawn = |p: &Option<PathBuf>| p.clone().filter(|_| robot);
        let paths = [
            args.out.clone(),
            args.events.clone(),
            args.plot.clone(),
            args.plot_series.clone(),
            drawn(&args.html),
        ];
        let mut files: Vec<Option<Output>> = Vec::new();
        for p in &paths {
            match p.as_deref().map(Output::create_or_stdout).transpose() {
                Ok(f) => files.push(f),
                Err(e) => {
                    // All or none: a file that cannot be created leaves no other behind.
                    files.into_iter().flatten().for_each(Output::discard);
                    return Err(e);
                }
            }
        }
        let mut files = files.into_iter();
        let columns = plant_columns.unwrap_or_default();
        let trace = files
            .next()
            .flatten()
            .map(|f| {
                let format = args.out.as_deref().map_or(Format::Csv, Format::of);
                Trace::new(
                    (f, format),
                    model,
                    code,
                    (dt_s, out_every),
                    columns,
                    recorded,
                )
            })
            .transpose();
        let trace = match trace {
            Ok(t) => t,
            Err(e) => {
                // The trace's own file is discarded; the others too.
                files.flatten().for_each(Output::discard);
                return Err(e);
            }
        };
        let mut next = || files.next().flatten();
        Ok(RunObserver {
            trace,
            events: next().map(|f| Events::new(f, model, src)),
            plot: next(),
            series: next(),
            html: next(),
            io_error: None,
            findings: Findings::new(model),
            sequence: Sequence::new(code.initial, 0.0),
            progress: None,
            progress_allowed: !args.quiet && std::io::stderr().is_terminal(),
            started: Instant::now(),
            synced: Instant::now(),
            until_s,
            records: 0,
        })
    }

    /// The first recorded name (by index) with no finite value at a row of the trace, and the
    /// row's time, s.
    pub fn undefined(&self) -> Option<(usize, f64)> {
        self.trace.as_ref().and_then(Trace::undefined)
    }

    fn failed(&mut self, e: impl std::fmt::Display) {
        self.io_error.get_or_insert(e.to_string());
    }

    /// Writes the buffered events, then sends the rows taken to the trace's writer, to be
    /// written to its file at once.
    fn sync(&mut self) {
        self.synced = Instant::now();
        self.sync_events();
        if let Some(t) = &mut self.trace {
            t.send(true);
        }
    }

    /// Writes the buffered events to their file.
    fn sync_events(&mut self) {
        if let Some(Err(e)) = self.events.as_mut().map(|e| e.output().sync()) {
            self.failed(e);
        }
    }

    /// At the start of a record (the buffers end in a whole row and event): the events go to
    /// their file, and the rows taken to the trace's, when the events have grown or a second
    /// has passed, the events first, so that the events on disk are never behind the trace; and
    /// the progress bar moves.
    fn tick(&mut self, t_s: f64) {
        let pending = self.events.as_mut().map_or(0, |e| e.output().pending());
        if pending >= SYNC_BYTES
            || (self.records.is_multiple_of(64) && self.synced.elapsed() >= SYNC_INTERVAL)
        {
            self.sync();
        }
        self.records += 1;
        if !self.records.is_multiple_of(64) {
            return;
        }
        if self.progress.is_none()
            && self.progress_allowed
            && self.started.elapsed().as_secs_f64() > 1.0
        {
            self.progress = Some(progress_bar(
                self.until_s,
                self.started.elapsed(),
                indicatif::ProgressDrawTarget::stderr(),
            ));
        }
        if let Some(bar) = &self.progress {
            show_progress(bar, t_s);
        }
    }

    /// A row of the trace, with the plant's columns.
    fn row<S>(&mut self, r: &Record<'_, S>, plant: &impl Columns<S>) {
        self.tick(r.t_s);
        if self.io_error.is_some() {
            return;
        }
        let full = self.trace.as_mut().is_some_and(|t| t.row(r, plant));
        if full {
            // The events before the block's rows are written first.
            self.sync_events();
            if let Some(t) = &mut self.trace {
                t.send(false);
            }
        }
    }

    fn on_event(&mut self, e: &Event) {
        Observer::<()>::event(&mut self.findings, e);
        Observer::<()>::event(&mut self.sequence, e);
        if let Some(events) = &mut self.events {
            events.event(e);
            if events.output().pending() >= SYNC_BYTES {
                if let Err(err) = events.output().sync() {
                    self.failed(err);
                }
            }
        }
    }

    /// Draws the plots asked for, from the run's tracks; `safety` is the safety distance (m)
    /// and where it comes from.
    pub fn draw(
        &mut self,
        model: &Model,
        s: &Scenario,
        tracks: &Tracks<'_>,
        safety: Option<(f64, String)>,
    ) {
        let title = format!("{} on {}", model.name, s.name);
        if let Some(f) = &mut self.plot {
            let svg =
                plot::trajectory_svg(&tracks.trajectory_plot(model, s, title.clone(), safety));
            f.push(svg.as_bytes());
        }
        if let Some(f) = &mut self.series {
            f.push(tracks.series_svg(model, &title).as_bytes());
        }
    }

    /// Writes the replay page of a robot run.
    pub fn draw_replay(
        &mut self,
        model: &Model,
        s: &Scenario,
        plant: &RobotPlant,
        replay: &ReplayTracks<'_>,
        safety: Option<(f64, String)>,
    ) {
        let Some(f) = &mut self.html else {
            return;
        };
        let (safety_radius, safety_label) = safety.unwrap_or_default();
        let page = plot::replay::replay_html(&replay.page(
            format!("{} on {}", model.name, s.name),
            model,
            plant,
            s,
            (safety_radius, safety_label),
        ));
        f.push(page.as_bytes());
    }

    /// Draws the plots of a closed automaton's run: its variables against time, and the phase
    /// portrait of the two names `VariableTracks::draw` was given.
    pub fn draw_closed(&mut self, model: &Model, vars: &VariableTracks) {
        let (series, phase) = vars.svgs(model, self.series.is_some(), self.plot.is_some());
        if let (Some(f), Some(svg)) = (&mut self.series, series) {
            f.push(svg.as_bytes());
        }
        if let (Some(f), Some(svg)) = (&mut self.plot, phase) {
            f.push(svg.as_bytes());
        }
    }

    /// Writes the end event and puts every file in place, or, for an interrupted run, keeps
    /// them as `FILE.partial`. Returns where the files now are; an error when a file could not
    /// be written whole (the files are then kept as `FILE.partial`; a stream has what reached it).
    pub fn finish(&mut self, summary: &Summary, interrupted: bool) -> anyhow::Result<Vec<Placed>> {
        if let Some(bar) = self.progress.take() {
            bar.finish_and_clear();
        }
        if let Some(events) = &mut self.events {
            events.end(summary);
        }
        self.sync();
        // Every row is written (the writer ends) before a file is put in place.
        let trace = self.trace.take().map(Trace::finish);
        let (trace, trace_error) = trace.unwrap_or_default();
        if let Some(e) = trace_error {
            self.failed(e);
        }
        let files: Vec<Output> = [
            self.events.take().map(Events::into_output),
            trace,
            self.plot.take(),
            self.series.take(),
            self.html.take(),
        ]
        .into_iter()
        .flatten()
        .collect();
        // A file that could not be written whole is kept as `FILE.partial`, with the others.
        let keep = interrupted || self.io_error.is_some();
        let placed: Vec<anyhow::Result<Placed>> = files
            .into_iter()
            .map(|f| if keep { f.keep_partial() } else { f.commit() })
            .collect();
        let mut problems: Vec<String> = self.io_error.take().into_iter().collect();
        let mut kept = Vec::new();
        for p in placed {
            match p {
                Ok(placed) => kept.push(placed),
                Err(e) => problems.push(format!("{e:#}")),
            }
        }
        if problems.is_empty() {
            return Ok(kept);
        }
        let names = |streamed: bool| -> Vec<String> {
            kept.iter()
                .filter(|p| p.streamed == streamed)
                .map(|p| format!("`{}`", p.path.display()))
                .collect()
        };
        let (files, streams) = (names(false), names(true));
        if !files.is_empty() {
            problems.push(format!("what was written is kept as {}", files.join(", ")));
        }
        if !streams.is_empty() {
            problems.push(format!(
                "what was written went straight to {}",
                streams.join(", ")
            ));
        }
        bail!("writing the run's files failed: {}", problems.join("; "))
    }
}

impl Observer<()> for RunObserver<'_> {
    fn record(&mut self, r: &Record<'_, ()>) {
        self.row(r, &NoPlant);
    }
    fn event(&mut self, e: &Event) {
        self.on_event(e);
    }
    fn stop_requested(&mut self) -> bool {
        interrupted()
    }
}

/// The command line's observer of a robot run: the same, with the plant's columns.
pub struct RobotRows<'o, 'a, 'p> {
    pub obs: &'o mut RunObserver<'a>,
    pub plant: &'p RobotPlant,
}

impl Observer<PlantState> for RobotRows<'_, '_, '_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        self.obs.row(r, self.plant);
    }
    fn event(&mut self, e: &Event) {
        self.obs.on_event(e);
    }
    fn stop_requested(&mut self) -> bool {
        Observer::<()>::stop_requested(self.obs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    /// A terminal that keeps what is drawn on it.
    #[derive(Debug, Clone, Default)]
    struct Screen(Arc<Mutex<String>>);

    impl indicatif::TermLike for Screen {
        fn width(&self) -> u16 {
            160
        }
        fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
            Ok(())
        }
        fn write_line(&self, s: &str) -> std::io::Result<()> {
            self.write_str(&format!("{s}\n"))
        }
        fn write_str(&self, s: &str) -> std::io::Result<()> {
            self.0.lock().expect("the screen's lock").push_str(s);
            Ok(())
        }
        fn clear_line(&self) -> std::io::Result<()> {
            self.write_str("\n")
        }
        fn flush(&self) -> std::io::Result<()> {
            Ok(())
        }
    }

    /// The bar as a run draws it, a quarter through a 60 s limit: the share of the time limit,
    /// the simulated time, the wall time and an ETA (its value depends on the pace, so only its
    /// place is checked), and a bar a quarter full.
    #[test]
    fn the_progress_bar_shows_the_share_of_the_time_limit_and_an_eta() {
        let screen = Screen::default();
        let target = indicatif::ProgressDrawTarget::term_like(Box::new(screen.clone()));
        let bar = progress_bar(60.0, Duration::from_secs(2), target);
        show_progress(&bar, 15.0);
        bar.tick();
        let text = screen.0.lock().expect("the screen's lock").clone();
        let line = text
            .lines()
            .rfind(|l| !l.trim().is_empty())
            .unwrap_or_default();
        let (drawn, words) = line.split_at(line.find(' ').expect("a space after the bar"));
        assert_eq!(drawn.chars().count(), 40, "{line:?}");
        let full = drawn.chars().filter(|&c| c == '█').count();
        assert_eq!(full, 10, "{line:?}");
        assert!(
            words.starts_with("  25% of the time limit, 15.0 s simulated, "),
            "{line:?}"
        );
        assert!(words.contains(" wall, ETA "), "{line:?}");
    }
}
