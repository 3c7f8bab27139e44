//! What a plot draws, gathered while a run goes in buffers whose size is bounded whatever the
//! run's length: the drawing's scale is known only at the end, so each buffer keeps every sample
//! until it is full, then reduces what it holds at a resolution finer than any drawing of it
//! shows, coarsening (by halves) only as far as the bound needs. The drawing then reduces again
//! at its own resolution (`decimate`). A run short enough to fill no buffer draws exactly as if
//! every sample were kept.
//!
//! - [`PathBuffer`]: a path with the behaviour at each sample (a trajectory, a phase portrait,
//!   the replay page's path), at most [`PATH_POINTS`] points. A reduction groups the samples
//!   into runs of one behaviour (as the drawing does: a run that covers less than four
//!   tolerances when the next behaviour starts is continued) and simplifies each run
//!   (`decimate::simplify`) to a tolerance that is a fraction of the path's extent on each axis:
//!   first 2⁻¹⁴ (below 0.06 px of any plot of the path, whose area is at most 1000 px across),
//!   doubled until the path fits in half the buffer; what a reduction kept is reduced again only
//!   at a coarser tolerance. Each reduction moves a sample by at most its tolerance, so the path
//!   drawn is within the sum of them (less than twice the last) of the path at every sample.
//! - [`SeriesBuffer`]: series sampled at the same instants with the behaviour at each, at most
//!   [`SERIES_VALUES`] values in all. A reduction divides time into buckets of a power of two
//!   seconds, first the finest that has at most [`BUCKETS`] across the span so far, and keeps
//!   in each the first and last sample, each series' lowest and highest, its first unusable
//!   sample (where the drawn line breaks) and the first sample of another behaviour than the
//!   bucket's first: the samples a line through all of them passes at the bucket's extremes.
//!   Buckets are nested (each a union of finer ones), so reducing what was reduced keeps what
//!   reducing every sample keeps. With 8192 buckets across a 650 px panel a bucket is under a
//!   sixth of a pixel while at most half the buffer holds the samples kept; a reduction that
//!   needs coarser buckets (many series, or a buffer too small for them) says so in
//!   [`SeriesBuffer::bucket_s`]. The transition times are thinned to the first in each bucket.
//! - [`MarkBuffer`]: the transitions a trajectory or a phase portrait marks (a circle at each,
//!   the edge's label at its first), at most [`MARKS`]. A reduction divides the plane into cells
//!   of a fraction of the marks' extent on each axis (first 2⁻¹⁴, doubled until the marks fit
//!   in half the buffer) and keeps, of each edge's marks in a cell, the first: every mark left
//!   out is within the sum of the reductions' cells (less than twice the last) of one drawn for
//!   the same edge, and each edge's first mark, where its label goes, is kept.

use super::{usable2, BehaviourPath};

/// The most points a [`PathBuffer`] holds (24 bytes each).
pub const PATH_POINTS: usize = 1 << 16;
/// The first tolerance of a path's reduction, as a fraction of its extent on each axis.
const FIRST_TOL: f64 = 1.0 / 16384.0;
/// The most values (times, behaviours and the series' values) a [`SeriesBuffer`] holds (8 bytes
/// each).
pub const SERIES_VALUES: usize = 1 << 20;
/// The most buckets a series' first reduction divides its span into.
pub const BUCKETS: f64 = 8192.0;

/// The most marks a [`MarkBuffer`] holds (40 bytes each), unless an automaton has more edges
/// that fire (pairs of behaviours) than half of it.
pub const MARKS: usize = 1 << 12;

/// A transition to mark: where (the plot's coordinates), from, to (behaviours' indices).
pub type Mark = ([f64; 2], usize, usize);

/// Transitions' marks gathered a transition at a time in a bounded buffer (see the module's
/// documentation), in the order they fired.
#[derive(Debug, Clone)]
pub struct MarkBuffer {
    /// The marks kept, each with its place in the order (for a reduction, which sorts them).
    marks: Vec<(Mark, u64)>,
    cap: usize,
    /// The last reduction's cell, a fraction of the extent; 0 before any.
    tol: f64,
    pushed: u64,
}

impl Default for MarkBuffer {
    fn default() -> MarkBuffer {
        MarkBuffer::with_cap(MARKS)
    }
}

impl MarkBuffer {
    /// A buffer of at most `cap` marks (at least 16).
    pub fn with_cap(cap: usize) -> MarkBuffer {
        MarkBuffer {
            marks: Vec::new(),
            cap: cap.max(16),
            tol: 0.0,
            pushed: 0,
        }
    }

    /// Adds a mark.
    pub fn push(&mut self, mark: Mark) {
        if self.marks.len() >= self.cap {
            self.reduce();
        } else if self.marks.len() == self.marks.capacity() {
            // Doubling, but never past the bound.
            let len = self.marks.len();
            self.marks
                .reserve_exact((2 * len).max(16).min(self.cap) - len);
        }
        self.marks.push((mark, self.pushed));
        self.pushed += 1;
    }

    /// The marks kept, in the order they fired.
    pub fn marks(&self) -> impl Iterator<Item = &Mark> {
        self.marks.iter().map(|(m, _)| m)
    }

    pub fn len(&self) -> usize {
        self.marks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.marks.is_empty()
    }

    /// The last reduction's cell as a fraction of the marks' extent on each axis; 0 while every
    /// mark is kept.
    pub fn tolerance(&self) -> f64 {
        self.tol
    }

    /// Reduces the marks to at most half the buffer (or, for an automaton with more edges that
    /// fire than that, one per edge, the buffer growing to twice that).
    fn reduce(&mut self) {
        // A mark that is not drawn is left out.
        self.marks.retain(|((p, _, _), _)| usable2(*p));
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for ((p, _, _), _) in &self.marks {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let mut tol = if self.tol > 0.0 { self.tol } else { FIRST_TOL };
        while self.marks.len() > self.cap / 2 {
            let cell = [0, 1].map(|k| (hi[k] - lo[k]) * tol);
            let key = |((p, from, to), _): &(Mark, u64)| {
                let at = |k: usize| {
                    if cell[k] > 0.0 {
                        ((p[k] - lo[k]) / cell[k]).floor() as i64
                    } else {
                        0
                    }
                };
                (*from, *to, at(0), at(1))
            };
            // The first of each edge's marks in a cell, back in the order they fired.
            self.marks
                .sort_unstable_by(|a, b| key(a).cmp(&key(b)).then(a.1.cmp(&b.1)));
            self.marks.dedup_by(|a, b| key(a) == key(b));
            self.marks.sort_unstable_by_key(|(_, i)| *i);
            self.tol = tol;
            if tol >= 1.0 {
                // One cell holds every mark: one mark per edge is left.
                self.cap = self.cap.max(2 * self.marks.len());
                break;
            }
            tol *= 2.0;
        }
    }
}

/// A path gathered a sample at a time, in at most a given number of points (see the module's
/// documentation for what a reduction keeps).
#[derive(Debug, Clone)]
pub struct PathBuffer {
    path: BehaviourPath,
    cap: usize,
    /// The last reduction's tolerance, a fraction of the extent; 0 before any.
    tol: f64,
    /// The points that reduction kept (at the front).
    settled: usize,
    /// A run's points (scaled) and their indices, and the indices a simplification keeps:
    /// kept between reductions, so that a reduction allocates nothing.
    run_points: Vec<[f64; 2]>,
    run_indices: Vec<usize>,
    kept: Vec<usize>,
    /// Whether breaks ([`PathBuffer::push_break`]) are kept: until a reduction cannot fit the
    /// path with them, whereupon the path is drawn joined across its jumps.
    breaks: bool,
}

impl Default for PathBuffer {
    fn default() -> PathBuffer {
        PathBuffer::with_cap(PATH_POINTS)
    }
}

impl PathBuffer {
    /// A buffer of at most `cap` points (at least 16).
    pub fn with_cap(cap: usize) -> PathBuffer {
        PathBuffer {
            path: BehaviourPath::default(),
            cap: cap.max(16),
            tol: 0.0,
            settled: 0,
            run_points: Vec::new(),
            run_indices: Vec::new(),
            kept: Vec::new(),
            breaks: true,
        }
    }

    /// Breaks the path after its last sample: a jump of the state (a reset), not a flow, so no
    /// line joins the samples either side. A break is an unusable sample (the drawing breaks
    /// its line there); breaks kept by a reduction count toward the bound, and once a reduction
    /// cannot fit the path with them all, they are dropped, this one and every later one.
    pub fn push_break(&mut self) {
        let Some(&b) = self.path.behaviour.last() else {
            return;
        };
        let last = self.path.points_global[self.path.points_global.len() - 1];
        if self.breaks && usable2(last) {
            self.push([f64::NAN; 2], b);
        }
    }

    /// The path so far: every sample, or, once the buffer has filled, the samples a reduction
    /// kept and those after it.
    pub fn path(&self) -> &BehaviourPath {
        &self.path
    }

    /// The last reduction's tolerance as a fraction of the path's extent on each axis; 0 while
    /// every sample is kept.
    pub fn tolerance(&self) -> f64 {
        self.tol
    }

    /// At the run's end: a path that was reduced is reduced once more, so that what is drawn
    /// holds as few points however far the buffer had filled again (a path never reduced is
    /// kept whole).
    pub fn finish(&mut self) {
        if self.tol > 0.0 {
            self.reduce();
        }
    }

    /// Adds the sample `p` in behaviour `b`.
    pub fn push(&mut self, p: [f64; 2], b: usize) {
        let len = self.path.points_global.len();
        if len >= self.cap {
            self.reduce();
        } else if len == self.path.points_global.capacity() {
            // Doubling, but never past the bound.
            let more = (2 * len).max(64).min(self.cap) - len;
            self.path.points_global.reserve_exact(more);
            self.path.behaviour.reserve_exact(more);
        }
        self.path.points_global.push(p);
        self.path.behaviour.push(b);
    }

    /// Reduces the path to at most half the buffer.
    fn reduce(&mut self) {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in self.path.points_global.iter().filter(|p| usable2(**p)) {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let scale = [0, 1].map(|k| {
            let w = hi[k] - lo[k];
            if w > 0.0 && w.is_finite() {
                1.0 / w
            } else {
                1.0
            }
        });
        // The points a reduction at this tolerance kept are not reduced again at it (each
        // pass could move a point by another tolerance): only those after them, from the last
        // of them on.
        let mut tol = if self.tol > 0.0 { self.tol } else { FIRST_TOL };
        let mut from = if self.tol > 0.0 {
            self.settled.saturating_sub(1)
        } else {
            0
        };
        // At four extents every run is one segment and fast switching one run: it fits, but
        // for the breaks.
        while self.pass(from, tol, lo, scale, false) > self.cap / 2 && tol < 4.0 {
            tol *= 2.0;
            from = 0;
        }
        if self.breaks && self.pass(from, tol, lo, scale, false) > self.cap / 2 {
            self.breaks = false;
            from = 0;
        }
        let mut n = self.pass(from, tol, lo, scale, true);
        // Behaviours switching at almost every sample fit no tolerance (each run is a point):
        // every other point is dropped until the bound holds (drawn at any scale, such a stretch
        // is a band of switches).
        while n > self.cap / 2 {
            let mut w = 0;
            for i in (0..n).filter(|i| i % 2 == 0 || *i == n - 1) {
                self.path.points_global[w] = self.path.points_global[i];
                self.path.behaviour[w] = self.path.behaviour[i];
                w += 1;
            }
            n = w;
        }
        self.path.points_global.truncate(n);
        self.path.behaviour.truncate(n);
        self.tol = tol;
        self.settled = n;
    }

    /// One reduction at `tol` of the samples from `from` on: the number of samples then held,
    /// and, if `write`, the samples kept moved to follow those before `from` (in place: a kept
    /// sample never moves back past one still to read).
    fn pass(&mut self, from: usize, tol: f64, lo: [f64; 2], scale: [f64; 2], write: bool) -> usize {
        let mut written = from;
        let mut run: Option<(usize, [f64; 2])> = None;
        self.run_points.clear();
        self.run_indices.clear();
        let min_extent = 4.0 * tol;
        for i in from..self.path.points_global.len() {
            let p = self.path.points_global[i];
            if !usable2(p) {
                // A break ends the run, and is kept where it is (once only: the runs either
                // side then are not joined).
                if self.breaks && run.is_some() {
                    let (rb, _) = run.take().expect("a run");
                    written = self.end_run(rb, tol, true, written, write);
                    self.run_points.clear();
                    self.run_indices.clear();
                    if write {
                        self.path.points_global[written] = p;
                        self.path.behaviour[written] = rb;
                    }
                    written += 1;
                }
                continue;
            }
            let b = self.path.behaviour[i];
            let q = [(p[0] - lo[0]) * scale[0], (p[1] - lo[1]) * scale[1]];
            match run {
                Some((rb, spread)) if rb != b => {
                    let small = spread[0] < min_extent && spread[1] < min_extent;
                    self.run_points.push(q);
                    self.run_indices.push(i);
                    if small {
                        run = Some((rb, self.spread(spread, q)));
                    } else {
                        written = self.end_run(rb, tol, false, written, write);
                        self.run_points.clear();
                        self.run_indices.clear();
                        self.run_points.push(q);
                        self.run_indices.push(i);
                        run = Some((b, [0.0; 2]));
                    }
                }
                Some((rb, spread)) => {
                    self.run_points.push(q);
                    self.run_indices.push(i);
                    run = Some((rb, self.spread(spread, q)));
                }
                None => {
                    self.run_points.push(q);
                    self.run_indices.push(i);
                    run = Some((b, [0.0; 2]));
                }
            }
        }
        if let Some((rb, _)) = run {
            written = self.end_run(rb, tol, true, written, write);
        }
        written
    }

    /// How far the current run reaches from its first point on each axis, with `q`.
    fn spread(&self, spread: [f64; 2], q: [f64; 2]) -> [f64; 2] {
        let o = self.run_points[0];
        [
            spread[0].max((q[0] - o[0]).abs()),
            spread[1].max((q[1] - o[1]).abs()),
        ]
    }

    /// Simplifies the current run (behaviour `b`) and keeps its points from `written` on; the
    /// run's last point, unless it is the path's `last`, is the next run's first and is kept
    /// with it.
    fn end_run(&mut self, b: usize, tol: f64, last: bool, written: usize, write: bool) -> usize {
        self.kept.clear();
        super::decimate::simplify_indices(&self.run_points, tol, &mut self.kept);
        if !last {
            // The next run's first point (by value: `simplify` drops a repeat of its last).
            let next = self.run_points[self.run_points.len() - 1];
            if self.kept.last().map(|&k| self.run_points[k]) == Some(next) {
                self.kept.pop();
            }
        }
        let mut w = written;
        for &k in &self.kept {
            if write {
                let i = self.run_indices[k];
                self.path.points_global[w] = self.path.points_global[i];
                self.path.behaviour[w] = b;
            }
            w += 1;
        }
        w
    }
}

/// Series sampled at the same instants, with the behaviour at each and the transitions' times,
/// gathered a sample at a time in a bounded buffer (see the module's documentation).
#[derive(Debug, Clone)]
pub struct SeriesBuffer {
    /// Time, s; the behaviour; each series' values, at the samples kept.
    pub time_s: Vec<f64>,
    pub behaviour: Vec<usize>,
    pub values: Vec<Vec<f64>>,
    /// When transitions fired, s.
    pub transitions_s: Vec<f64>,
    cap: usize,
    /// The last reduction's bucket, s; 0 before any.
    bucket_s: f64,
    /// A bucket's picks, kept between reductions.
    picks: Vec<usize>,
}

impl SeriesBuffer {
    /// A buffer for `series` series, in at most [`SERIES_VALUES`] values.
    pub fn new(series: usize) -> SeriesBuffer {
        SeriesBuffer::with_cap(series, SERIES_VALUES / (series + 2))
    }

    /// A buffer for `series` series of at most `cap` samples (at least 64).
    pub fn with_cap(series: usize, cap: usize) -> SeriesBuffer {
        SeriesBuffer {
            time_s: Vec::new(),
            behaviour: Vec::new(),
            values: vec![Vec::new(); series],
            transitions_s: Vec::new(),
            cap: cap.max(64),
            bucket_s: 0.0,
            picks: Vec::new(),
        }
    }

    /// The last reduction's bucket, s: 0 while every sample is kept.
    pub fn bucket_s(&self) -> f64 {
        self.bucket_s
    }

    /// At the run's end: series that were reduced are reduced once more (see
    /// [`PathBuffer::finish`]).
    pub fn finish(&mut self) {
        if self.bucket_s > 0.0 {
            self.reduce();
        }
    }

    /// Adds a sample: its time (s, not decreasing), behaviour and one value per series (extra
    /// values are ignored, missing ones are NaN).
    pub fn push(&mut self, t_s: f64, b: usize, values: impl IntoIterator<Item = f64>) {
        let len = self.time_s.len();
        if len >= self.cap {
            self.reduce();
        } else if len == self.time_s.capacity() {
            // Doubling, but never past the bound.
            let more = (2 * len).max(64).min(self.cap) - len;
            self.time_s.reserve_exact(more);
            self.behaviour.reserve_exact(more);
            for series in &mut self.values {
                series.reserve_exact(more);
            }
        }
        self.time_s.push(t_s);
        self.behaviour.push(b);
        let mut values = values.into_iter();
        for series in &mut self.values {
            series.push(values.next().unwrap_or(f64::NAN));
        }
    }

    /// Adds a transition's time, s.
    pub fn transition(&mut self, t_s: f64) {
        if self.transitions_s.len() >= self.cap {
            self.reduce();
        }
        self.transitions_s.push(t_s);
    }

    /// Reduces the samples to at most half the buffer, and the transitions with them.
    fn reduce(&mut self) {
        let mut bucket = self.bucket_s;
        if bucket <= 0.0 {
            let finite = || self.time_s.iter().chain(&self.transitions_s).copied();
            let first = finite()
                .filter(|t| t.is_finite())
                .fold(f64::INFINITY, f64::min);
            let last = finite()
                .filter(|t| t.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            let span = last - first;
            bucket = if span > 0.0 && span.is_finite() {
                let exp = (span / BUCKETS).log2().ceil().clamp(-1000.0, 1000.0);
                2f64.powi(exp as i32)
            } else {
                1.0
            };
        }
        while self.pass(bucket, false) > self.cap / 2 && bucket < f64::MAX / 4.0 {
            bucket *= 2.0;
        }
        let n = self.pass(bucket, true);
        self.time_s.truncate(n);
        self.behaviour.truncate(n);
        for series in &mut self.values {
            series.truncate(n);
        }
        self.bucket_s = bucket;
        // The first transition in each bucket; more transitions than that need coarser
        // buckets of their own.
        let mut thin = bucket;
        while {
            thin_out(&mut self.transitions_s, thin);
            self.transitions_s.len() > self.cap / 2 && thin < f64::MAX / 4.0
        } {
            thin *= 2.0;
        }
    }

    /// One reduction with buckets of `bucket` s: the number of samples kept, and, if `write`,
    /// the samples moved to the front (in place, in time order).
    fn pass(&mut self, bucket: f64, write: bool) -> usize {
        let n = self.time_s.len();
        let mut written = 0;
        let mut start = 0;
        while start < n {
            let key = (self.time_s[start] / bucket).floor();
            let mut end = start + 1;
            while end < n && (self.time_s[end] / bucket).floor() == key {
                end += 1;
            }
            self.picks.clear();
            self.picks.push(start);
            self.picks.push(end - 1);
            let b0 = self.behaviour[start];
            if let Some(i) = (start..end).find(|&i| self.behaviour[i] != b0) {
                self.picks.push(i);
            }
            for series in &self.values {
                let (mut lo, mut hi, mut broken) = (None::<usize>, None::<usize>, None);
                for (i, v) in series.iter().enumerate().take(end).skip(start) {
                    if !super::usable(*v) {
                        broken.get_or_insert(i);
                        continue;
                    }
                    if lo.is_none_or(|k| *v < series[k]) {
                        lo = Some(i);
                    }
                    if hi.is_none_or(|k| *v > series[k]) {
                        hi = Some(i);
                    }
                }
                self.picks.extend([lo, hi, broken].into_iter().flatten());
            }
            self.picks.sort_unstable();
            self.picks.dedup();
            for &i in &self.picks {
                if write {
                    self.time_s[written] = self.time_s[i];
                    self.behaviour[written] = self.behaviour[i];
                    for series in &mut self.values {
                        series[written] = series[i];
                    }
                }
                written += 1;
            }
            start = end;
        }
        written
    }
}

/// Keeps the first of `times` (s, not decreasing) in each bucket of `bucket` s.
fn thin_out(times: &mut Vec<f64>, bucket: f64) {
    let mut kept = 0;
    let mut last_key = f64::NAN;
    for i in 0..times.len() {
        let t = times[i];
        let key = (t / bucket).floor();
        if key != last_key {
            times[kept] = t;
            kept += 1;
            last_key = key;
        }
    }
    times.truncate(kept);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Marks on a cycle (the same two places, a little apart each time) and a few edges that
    /// fire once: the buffer stays bounded, keeps each edge's first mark, and every mark left
    /// out is near one kept for its edge.
    #[test]
    fn the_marks_stay_bounded_and_near_every_transition() {
        let mut buf = MarkBuffer::with_cap(64);
        let mut all = Vec::new();
        for k in 0..10_000 {
            let wobble = (k % 97) as f64 * 1e-3;
            let mark = if k % 2 == 0 {
                ([1.0 + wobble, 0.0], 0, 1)
            } else {
                ([-1.0, wobble], 1, 0)
            };
            all.push(mark);
            buf.push(mark);
            if k % 2500 == 7 {
                let once = ([0.5, 0.5], 2, 3 + k);
                all.push(once);
                buf.push(once);
            }
            assert!(buf.len() <= 64);
        }
        let kept: Vec<Mark> = buf.marks().copied().collect();
        assert!(buf.tolerance() > 0.0);
        // Each edge's first mark is kept, first.
        for (from, to) in [(0, 1), (1, 0), (2, 10), (2, 2510)] {
            let first = all.iter().find(|m| (m.1, m.2) == (from, to)).unwrap();
            let kept_first = kept.iter().find(|m| (m.1, m.2) == (from, to)).unwrap();
            assert_eq!(first, kept_first);
        }
        // Within twice the last cell (the extent is 2 on x, 1 on y) of a kept mark of its edge.
        let tol = 2.0 * buf.tolerance() * 2.2;
        for m in &all {
            assert!(
                kept.iter().any(|k| (k.1, k.2) == (m.1, m.2)
                    && (k.0[0] - m.0[0]).abs() <= tol
                    && (k.0[1] - m.0[1]).abs() <= tol),
                "{m:?}"
            );
        }
        // A buffer never full keeps every mark.
        let mut whole = MarkBuffer::with_cap(64);
        for m in &all[..40] {
            whole.push(*m);
        }
        assert_eq!(whole.marks().copied().collect::<Vec<_>>(), all[..40]);
    }

    /// Distance from p to the segment a–b.
    fn seg(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
        let len2 = abx * abx + aby * aby;
        let t = if len2 > 0.0 {
            (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((p[0] - a[0] - t * abx).powi(2) + (p[1] - a[1] - t * aby).powi(2)).sqrt()
    }

    /// A spiral walked with a wobble, switching behaviour now and then (and once fast): 200,000
    /// samples into a buffer of 4,096 points.
    fn spiral(i: usize) -> ([f64; 2], usize) {
        let a = i as f64 * 1e-4;
        let r = 1.0 + 0.2 * a + 0.001 * (a * 300.0).sin();
        let b = if (i / 37_000).is_multiple_of(2)
            || (100_000..100_050).contains(&i) && i.is_multiple_of(2)
        {
            0
        } else {
            1
        };
        ([r * a.cos(), r * a.sin()], b)
    }

    #[test]
    fn a_path_stays_within_its_bound_and_near_every_sample() {
        let n = 200_000;
        let mut buf = PathBuffer::with_cap(4096);
        for i in 0..n {
            let (p, b) = spiral(i);
            buf.push(p, b);
            assert!(buf.path().points_global.len() <= 4096);
        }
        let path = buf.path();
        assert_eq!(path.points_global.len(), path.behaviour.len());
        assert!(buf.tolerance() > 0.0);
        // A smooth path coarsens once at most: what a reduction kept is not reduced again at
        // its tolerance, so the kept points fill half the buffer before the tolerance doubles.
        assert!(buf.tolerance() <= 2.0 * FIRST_TOL, "{}", buf.tolerance());
        // Extent ≈ 2 × 5 m; every sample within twice the last tolerance (of the extent), plus
        // the cone's slack (3×, as `decimate`'s own test allows).
        let bound = 3.0 * 2.0 * buf.tolerance() * 10.0;
        let pts = &path.points_global;
        let mut j = 0usize;
        for i in (0..n).step_by(7) {
            let (p, _) = spiral(i);
            // The path is in time order: search near where the last sample was.
            let near = |j: usize| seg(p, pts[j], pts[(j + 1).min(pts.len() - 1)]);
            let from = j.saturating_sub(64);
            let (k, d) = (from..(j + 256).min(pts.len()))
                .map(|k| (k, near(k)))
                .fold((j, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            assert!(d <= bound, "sample {i} is {d} off (bound {bound})");
            j = k;
        }
        // Both behaviours are still there, and the first and last samples.
        assert!(path.behaviour.contains(&0) && path.behaviour.contains(&1));
        assert_eq!(pts[0], spiral(0).0);
        assert_eq!(*pts.last().unwrap(), spiral(n - 1).0);
    }

    /// A break after a reset (`push_break`) survives reductions while the breaks fit, and a
    /// buffer whose breaks cannot all fit drops them and stays bounded.
    #[test]
    fn breaks_survive_reductions_while_they_fit() {
        let breaks = |buf: &PathBuffer| {
            buf.path()
                .points_global
                .iter()
                .filter(|p| !usable2(**p))
                .count()
        };
        // A sawtooth reset every 10,000 samples: 20 jumps in 200,000 samples, 4,096 points.
        let mut buf = PathBuffer::with_cap(4096);
        for i in 0..200_000 {
            let (p, b) = spiral(i);
            buf.push(p, b);
            if i % 10_000 == 9_999 {
                buf.push_break();
                buf.push_break(); // once only
            }
        }
        buf.finish();
        assert!(buf.tolerance() > 0.0);
        assert_eq!(breaks(&buf), 20);
        assert!(buf.path().points_global.len() <= 4096);
        // A jump after every other sample: more breaks than the bound; dropped, still bounded.
        let mut buf = PathBuffer::with_cap(64);
        for i in 0..10_000 {
            buf.push(spiral(i).0, 0);
            if i % 2 == 0 {
                buf.push_break();
            }
            assert!(buf.path().points_global.len() <= 64);
        }
        buf.finish();
        assert_eq!(breaks(&buf), 0);
    }

    #[test]
    fn a_path_that_never_fills_the_buffer_is_kept_whole() {
        let mut buf = PathBuffer::with_cap(1000);
        for i in 0..1000 {
            buf.push(spiral(i).0, i % 3);
        }
        assert_eq!(buf.path().points_global.len(), 1000);
        assert_eq!(buf.tolerance(), 0.0);
        // Unusable samples are dropped at a reduction, as the drawing drops them; all-equal
        // samples collapse.
        let mut buf = PathBuffer::with_cap(64);
        for i in 0..10_000 {
            let p = if i % 2 == 0 {
                [f64::NAN, 1.0]
            } else {
                [1.0, 1.0]
            };
            buf.push(p, 0);
        }
        assert!(buf.path().points_global.len() <= 64);
        // Noise at every sample: the tolerance doubles until the path fits.
        let mut buf = PathBuffer::with_cap(256);
        for i in 0..100_000u64 {
            let h = i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
            let p = [(h >> 40) as f64, (h >> 20 & 0xFFFFF) as f64];
            buf.push(p, (i % 5) as usize);
            assert!(buf.path().points_global.len() <= 256);
        }
        assert!(buf.tolerance() > FIRST_TOL, "{}", buf.tolerance());
    }

    #[test]
    fn series_keep_each_buckets_extremes_and_the_behaviour_switches() {
        let mut buf = SeriesBuffer::with_cap(2, 10_000);
        let n = 1_000_000;
        let value = |i: usize| ((i as f64) * 0.001).sin() + if i == 777_777 { 5.0 } else { 0.0 };
        for i in 0..n {
            let t = i as f64 * 0.01;
            let b = usize::from(i == 500_001);
            let second = if i == 300_000 { f64::NAN } else { -value(i) };
            buf.push(t, b, [value(i), second]);
            if i % 100_000 == 0 {
                buf.transition(t);
            }
            assert!(buf.time_s.len() <= 10_000);
        }
        assert!(buf.bucket_s() > 0.0);
        assert!(buf.time_s.windows(2).all(|w| w[0] < w[1]));
        // The spike, its mirror, the one-sample behaviour and the NaN survive.
        assert!(buf.values[0].contains(&value(777_777)));
        assert!(buf.values[1].contains(&-value(777_777)));
        assert!(buf.behaviour.contains(&1));
        assert!(buf.values[1].iter().any(|v| v.is_nan()));
        assert_eq!(buf.time_s[0], 0.0);
        assert_eq!(*buf.time_s.last().unwrap(), (n - 1) as f64 * 0.01);
        assert_eq!(buf.transitions_s.len(), 10);
        // In each bucket, the lowest and highest of every sample in it are kept.
        let w = buf.bucket_s();
        let mut lo = std::collections::BTreeMap::<i64, f64>::new();
        for i in 0..n {
            let key = ((i as f64 * 0.01) / w).floor() as i64;
            let e = lo.entry(key).or_insert(f64::INFINITY);
            *e = e.min(value(i));
        }
        for (key, v) in lo {
            let kept = buf
                .time_s
                .iter()
                .zip(&buf.values[0])
                .filter(|(t, _)| (*t / w).floor() as i64 == key)
                .map(|(_, v)| *v)
                .fold(f64::INFINITY, f64::min);
            assert_eq!(kept, v, "bucket {key}");
        }
    }
}
