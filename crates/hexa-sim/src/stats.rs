//! What a robot run did, gathered row by row as the run goes: observers of the robot plant's
//! runs, no I/O. [`StatsObserver`] keeps the run's statistics ([`Stats`]: path length, closest
//! approach, stability margin, fastest joint, limited steps, distance to the goal), as `hexa run`
//! reports them and a study would tabulate them; [`Tracks`] keeps the paths and time series the
//! plots draw, only those asked for, in buffers bounded whatever the run's length
//! (`plot::stream`).

use super::{PlantState, RobotPlant};
use crate::plot::replay::{ReplayFrame, ReplayPage, MAX_FRAMES};
use crate::plot::stream::{MarkBuffer, PathBuffer, SeriesBuffer};
use crate::plot::{BodySnapshot, TrajectoryPlot};
use crate::world::scenario::Scenario;
use hexa_core::sema::model::{BehaviourId, Model, Value};
use hexa_exec::{Event, Observer, Probe, Record};

/// The fastest joint of a run: its rate, which joint, and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FastestJoint {
    /// |dq/dt|, rad/s.
    pub rate_radps: f64,
    /// The leg, 0–5 (leg 1 to 6).
    pub leg: usize,
    /// The joint: 0 α (coxa), 1 β (femur), 2 γ (tibia).
    pub joint: usize,
    /// When, s.
    pub t_s: f64,
}

/// The statistics of a robot run, over its rows (one per step, and the start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// The length of the CoG's path, m (straight segments between rows).
    pub path_length_m: f64,
    /// The length of the reference point's path, m (likewise).
    pub reference_path_length_m: f64,
    /// The reference point's and the CoG's least distance to any obstacle point, m (infinite
    /// with no obstacle).
    pub closest_reference_m: f64,
    pub closest_cog_m: f64,
    /// The lowest static stability margin, m.
    pub lowest_margin_m: f64,
    /// The fastest joint; `None` before the first row.
    pub fastest_joint: Option<FastestJoint>,
    /// The rows whose (v, ω) the gait's bounds limited.
    pub limited_steps: u64,
    /// The reference point's distance to the goal at the last row, m.
    pub goal_distance_m: Option<f64>,
    /// The CoG's pose at the last row (global frame); `None` before the first row.
    pub final_pose: Option<hexa_robot::Pose>,
}

impl Default for Stats {
    fn default() -> Stats {
        Stats {
            path_length_m: 0.0,
            reference_path_length_m: 0.0,
            closest_reference_m: f64::INFINITY,
            closest_cog_m: f64::INFINITY,
            lowest_margin_m: f64::INFINITY,
            fastest_joint: None,
            limited_steps: 0,
            goal_distance_m: None,
            final_pose: None,
        }
    }
}

/// Gathers a robot run's [`Stats`].
pub struct StatsObserver<'p> {
    plant: &'p RobotPlant,
    /// The last row's CoG and reference point.
    last: Option<([f64; 2], [f64; 2])>,
    /// The closest approach of the reference point and of the CoG.
    closest_reference: Closest,
    closest_cog: Closest,
    pub stats: Stats,
}

impl<'p> StatsObserver<'p> {
    pub fn new(plant: &'p RobotPlant) -> StatsObserver<'p> {
        StatsObserver {
            plant,
            last: None,
            closest_reference: Closest::default(),
            closest_cog: Closest::default(),
            stats: Stats::default(),
        }
    }
}

/// A point's least distance to any obstacle over a run, without a query of the map at every
/// row: the distance now is at least the last one queried less how far the point has moved
/// since (the triangle inequality), so the map is asked only when that bound falls below the
/// least distance so far (less 1e-9 m against rounding). The result is the one a query at every
/// row gives.
#[derive(Debug, Clone, Copy)]
struct Closest {
    /// The least distance so far, m (∞ before the first query or with no obstacle).
    least_m: f64,
    /// A lower bound of the distance now, m.
    bound_m: f64,
    last: Option<[f64; 2]>,
}

impl Default for Closest {
    fn default() -> Closest {
        Closest {
            least_m: f64::INFINITY,
            bound_m: f64::NEG_INFINITY,
            last: None,
        }
    }
}

impl Closest {
    fn at(&mut self, map: &crate::world::map::ObstacleMap, p: [f64; 2]) -> f64 {
        if let Some(q) = self.last {
            self.bound_m -= distance(p, q);
        }
        self.last = Some(p);
        // Also on a NaN bound: a point that moved by a non-finite amount is queried.
        let may_be_closer = self.bound_m.is_nan() || self.bound_m < self.least_m - 1e-9;
        if may_be_closer {
            if let Some(d) = map.nearest_distance(p) {
                self.least_m = self.least_m.min(d);
                self.bound_m = d;
            }
        }
        self.least_m
    }
}

impl Observer<PlantState> for StatsObserver<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let st = r.plant;
        let pose = st.robot.pose;
        let cog = [pose.x_m, pose.y_m];
        let reference = self.plant.reference_global(st);
        let s = &mut self.stats;
        if let Some((last_cog, last_reference)) = self.last {
            s.path_length_m += distance(cog, last_cog);
            s.reference_path_length_m += distance(reference, last_reference);
        }
        self.last = Some((cog, reference));
        s.closest_reference_m = self.closest_reference.at(&self.plant.map, reference);
        s.closest_cog_m = self.closest_cog.at(&self.plant.map, cog);
        s.lowest_margin_m = s.lowest_margin_m.min(st.robot.stability_margin_m);
        for (leg, rates) in st.robot.joint_rates_radps.iter().enumerate() {
            for (joint, rate) in rates.iter().enumerate() {
                if s.fastest_joint.is_none_or(|f| rate.abs() > f.rate_radps) {
                    s.fastest_joint = Some(FastestJoint {
                        rate_radps: rate.abs(),
                        leg,
                        joint,
                        t_s: r.t_s,
                    });
                }
            }
        }
        if st.limited {
            s.limited_steps += 1;
        }
        s.goal_distance_m = Some(goal_distance(self.plant, reference));
        s.final_pose = Some(pose);
    }
}

/// The reference point's distance to the goal, m.
fn goal_distance(plant: &RobotPlant, reference: [f64; 2]) -> f64 {
    distance(plant.goal_global, reference)
}

/// The distance between two points, m: √(dx² + dy²), and `hypot` (a few times slower, and run
/// several times per record) only where the squares overflow.
fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    let d = (dx * dx + dy * dy).sqrt();
    if d.is_finite() {
        d
    } else {
        dx.hypot(dy)
    }
}

/// What the plots of a robot run draw; each part is kept only when asked for, so that a long run
/// does not grow what is not drawn.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrackParts {
    /// The paths and the transitions (the trajectory plot).
    pub paths: bool,
    /// The time series (the series plot).
    pub series: bool,
    /// Body snapshots at the start, after each transition and every this many seconds.
    pub snapshot_every_s: Option<f64>,
}

/// The series of a robot run's series plot, in [`Tracks::series`]'s order.
pub const SERIES: [&str; 4] = [
    "v (m/s)",
    "ω (rad/s)",
    "reference point speed (m/s)",
    "distance to goal (m)",
];

/// The paths and time series of a robot run, for its plots, in bounded buffers
/// (`plot::stream`).
pub struct Tracks<'p> {
    plant: &'p RobotPlant,
    parts: TrackParts,
    /// The CoG's and the reference point's paths, with the behaviour at each row.
    pub cog: PathBuffer,
    pub reference: PathBuffer,
    /// The transitions: where the reference point was when each fired (global frame, m), from,
    /// to.
    pub transitions: MarkBuffer,
    /// The behaviour and the [`SERIES`] against time: v, m/s; ω, rad/s; the reference point's
    /// speed |dX̃/dt|, m/s; its distance to the goal, m; and when each transition fired.
    pub series: SeriesBuffer,
    /// The robot's body and feet at the snapshot instants.
    pub snapshots: Vec<BodySnapshot>,
    /// The reference point at the last row; `None` before the first.
    last_reference: Option<[f64; 2]>,
    /// Transitions before the first row (at t = 0): placed at the first row's reference point.
    early: Vec<(BehaviourId, BehaviourId)>,
    next_snapshot_s: f64,
    snapshot_due: bool,
    /// The names recorded besides [`SERIES`] (`hexa run --record`), and their panels' labels.
    recorded: Vec<(Probe, usize)>,
    recorded_labels: Vec<String>,
}

impl<'p> Tracks<'p> {
    /// Keeps the `parts` asked for.
    pub fn new(plant: &'p RobotPlant, parts: TrackParts) -> Tracks<'p> {
        Tracks {
            plant,
            parts,
            cog: PathBuffer::default(),
            reference: PathBuffer::default(),
            transitions: MarkBuffer::default(),
            series: SeriesBuffer::new(if parts.series { SERIES.len() } else { 0 }),
            snapshots: Vec::new(),
            last_reference: None,
            early: Vec::new(),
            next_snapshot_s: 0.0,
            snapshot_due: true,
            recorded: Vec::new(),
            recorded_labels: Vec::new(),
        }
    }

    /// The same tracks with the names `recorded` (each as given, and what it is) drawn in the
    /// series plot under [`SERIES`], a panel per column (`Probe::columns`; a guard 0 or 1).
    pub fn recording(mut self, model: &Model, recorded: &[(String, Probe)]) -> Tracks<'p> {
        self.recorded = probes(model, recorded);
        self.recorded_labels = recorded
            .iter()
            .flat_map(|(name, p)| p.columns(model, name))
            .collect();
        if self.parts.series {
            self.series = SeriesBuffer::new(SERIES.len() + self.recorded_labels.len());
        }
        self
    }

    /// At the run's end, before drawing: the buffers reduced once more (`PathBuffer::finish`).
    pub fn finish(&mut self) {
        self.cog.finish();
        self.reference.finish();
        self.series.finish();
    }

    /// The robot seen from above: the hips around the body and each leg's foot.
    fn snapshot(&self, st: &PlantState) -> BodySnapshot {
        let robot = &self.plant.robot;
        let pose = st.robot.pose;
        let hips: Vec<[f64; 2]> = robot
            .legs()
            .iter()
            .map(|l| {
                let g = pose.to_global(&l.hip_body, robot.body_height_m());
                [g.x, g.y]
            })
            .collect();
        let points: Vec<nalgebra::Vector2<f64>> = hips
            .iter()
            .map(|p| nalgebra::Vector2::new(p[0], p[1]))
            .collect();
        let mut hull = [nalgebra::Vector2::zeros(); 2 * hexa_robot::geometry::LEGS];
        let k = hexa_robot::stability::convex_hull(&points, &mut hull);
        BodySnapshot {
            outline_global: hull[..k].iter().map(|p| [p.x, p.y]).collect(),
            legs: hips
                .iter()
                .zip(&st.robot.feet_global)
                .zip(&st.robot.contacts)
                .map(|((h, f), c)| (*h, [f.x, f.y], *c))
                .collect(),
        }
    }
}

/// The safety distance a plot draws round each obstacle: the automaton's real parameter `name`
/// (m), with its label (`d_o = 0.2 m`); `None` when the automaton has no real parameter of that
/// name. The name is declared (`hexa run --safety-param`, a scenario's `plot.safety_param`),
/// never guessed.
pub fn safety_circle(model: &Model, name: &str) -> Option<(f64, String)> {
    model
        .params
        .iter()
        .find(|p| p.name == name)
        .and_then(|p| match p.value {
            Value::Real(x) => Some((x, format!("{name} = {} m", hexa_exec::fmt_real(x)))),
            _ => None,
        })
}

impl Tracks<'_> {
    /// The trajectory plot of the run (`hexa run --plot`, a study's worst runs): the paths
    /// kept, the scenario's obstacles, start and goal, the transitions by behaviour names, the
    /// body snapshots kept, and the safety circles of `safety` (radius, m, and label; see
    /// [`safety_circle`]) where one is declared.
    pub fn trajectory_plot(
        &self,
        model: &Model,
        s: &Scenario,
        title: String,
        safety: Option<(f64, String)>,
    ) -> TrajectoryPlot {
        let (safety_radius, safety_label) = safety.unwrap_or_default();
        // The modes coloured: the behaviours and the sliding modes the run used.
        let (mut cog_path, mut reference_path) =
            (self.cog.path().clone(), self.reference.path().clone());
        let behaviours = hexa_exec::mode_names(
            model,
            &mut [&mut cog_path.behaviour, &mut reference_path.behaviour],
        );
        TrajectoryPlot {
            title,
            behaviours,
            cog_path,
            reference_path,
            obstacles_global: s.obstacle_points(),
            safety_radius,
            safety_label,
            start_global: Some([s.robot.start.x, s.robot.start.y]),
            goal_global: Some(s.goal_global),
            transitions: self.transition_labels(model),
            snapshots: self.snapshots.clone(),
            ..TrajectoryPlot::default()
        }
    }

    /// The series plot of the run (SVG): [`SERIES`] against time, coloured by mode (the sliding
    /// modes numbered as in the paths: the same rows, in the same order, record both), with the
    /// transitions' times.
    pub fn series_svg(&self, model: &Model, title: &str) -> String {
        let series = &self.series;
        let mut modes = series.behaviour.clone();
        let names = hexa_exec::mode_names(model, &mut [&mut modes]);
        let panels: Vec<crate::plot::Panel<'_>> = SERIES
            .iter()
            .copied()
            .chain(self.recorded_labels.iter().map(String::as_str))
            .zip(&series.values)
            .map(|(label, values)| crate::plot::Panel { label, values })
            .collect();
        crate::plot::series_svg(&crate::plot::SeriesPlot {
            title,
            time: &series.time_s,
            panels: &panels,
            behaviour: &modes,
            behaviours: &names,
            transitions_s: &series.transitions_s,
        })
    }

    /// The transitions where they fired, each labelled `from -> to` by behaviour names.
    pub fn transition_labels(&self, model: &Model) -> Vec<([f64; 2], String)> {
        let name = |b: usize| &model.behaviours[b].name;
        self.transitions
            .marks()
            .map(|&(p, from, to)| (p, format!("{} -> {}", name(from), name(to))))
            .collect()
    }
}

impl Observer<PlantState> for Tracks<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let st = r.plant;
        let reference = self.plant.reference_global(st);
        if self.last_reference.is_none() {
            for (from, to) in self.early.drain(..) {
                self.transitions.push((reference, from.index(), to.index()));
            }
        }
        self.last_reference = Some(reference);
        // The mode: the behaviour, or the pair a|b while sliding (`exec::mode_names`).
        let b = r.mode();
        if self.parts.paths {
            let pose = st.robot.pose;
            self.cog.push([pose.x_m, pose.y_m], b);
            self.reference.push(reference, b);
        }
        if self.parts.series {
            // dX̃/dt = v h + L ω h', with h ⟂ h' unit vectors (Eq. 24).
            let l = self.plant.robot.reference_offset_m();
            let base = [
                st.v_mps,
                st.omega_radps,
                st.v_mps.hypot(l * st.omega_radps),
                goal_distance(self.plant, reference),
            ];
            let recorded = self
                .recorded
                .iter()
                .flat_map(|&(p, w)| probe_columns(r.probe(p), w));
            self.series.push(r.t_s, b, base.into_iter().chain(recorded));
        }
        if let Some(every) = self.parts.snapshot_every_s {
            if self.snapshot_due || r.t_s >= self.next_snapshot_s {
                self.snapshots.push(self.snapshot(st));
                self.snapshot_due = false;
                self.next_snapshot_s = ((r.t_s / every).floor() + 1.0) * every;
            }
        }
    }

    fn event(&mut self, e: &Event) {
        if let Event::Transition(tr) = e {
            self.snapshot_due = true;
            if self.parts.series {
                self.series.transition(tr.t_s);
            }
            if !self.parts.paths {
                return;
            }
            match self.last_reference {
                Some(reference_global) => {
                    self.transitions
                        .push((reference_global, tr.from.index(), tr.to.index()));
                }
                None => self.early.push((tr.from, tr.to)),
            }
        }
    }
}

/// The frames of a robot run's replay page (`plot::replay`): one per stride of the time limit
/// over `plot::replay::MAX_FRAMES`, and one after each change of mode (a transition, a slide's
/// start or end; as many again at most), and the CoG's path (`plot::stream::PathBuffer`).
pub struct ReplayTracks<'p> {
    plant: &'p RobotPlant,
    stride_s: f64,
    next_s: f64,
    after_transition: bool,
    transition_frames: usize,
    /// The last transition: its edge, by index of `Model::edges`, from, to.
    last_edge: Option<[usize; 3]>,
    pub frames: Vec<ReplayFrame>,
    pub path: PathBuffer,
    /// The names recorded besides (`hexa run --record`), their columns, and their values at
    /// each frame, frame after frame.
    recorded: Vec<(Probe, usize)>,
    recorded_columns: Vec<String>,
    pub signals: Vec<f64>,
}

impl<'p> ReplayTracks<'p> {
    /// For a run of at most `until_s` seconds.
    pub fn new(plant: &'p RobotPlant, until_s: f64) -> ReplayTracks<'p> {
        ReplayTracks {
            plant,
            stride_s: until_s / MAX_FRAMES as f64,
            next_s: 0.0,
            after_transition: false,
            transition_frames: 0,
            last_edge: None,
            frames: Vec::new(),
            path: PathBuffer::default(),
            recorded: Vec::new(),
            recorded_columns: Vec::new(),
            signals: Vec::new(),
        }
    }

    /// The same frames with the names `recorded` (each as given, and what it is) at each, for
    /// the page's plots under its timeline.
    pub fn recording(mut self, model: &Model, recorded: &[(String, Probe)]) -> ReplayTracks<'p> {
        self.recorded = probes(model, recorded);
        self.recorded_columns = recorded
            .iter()
            .flat_map(|(name, p)| p.columns(model, name))
            .collect();
        self
    }

    /// At the run's end, before drawing: the path reduced once more (`PathBuffer::finish`).
    pub fn finish(&mut self) {
        self.path.finish();
    }

    /// The page's content: the frames, the path, the world and the automaton's graph.
    pub fn page(
        &self,
        title: String,
        model: &hexa_core::sema::model::Model,
        plant: &RobotPlant,
        scenario: &crate::world::scenario::Scenario,
        (safety_radius_m, safety_label): (f64, String),
    ) -> ReplayPage {
        let graph = hexa_core::graph::BehaviourGraph::new(model);
        let mut edges: Vec<(usize, usize)> = graph
            .graph
            .edge_indices()
            .filter_map(|e| graph.graph.edge_endpoints(e))
            .map(|(a, b)| (a.index(), b.index()))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        // Each edge of the file on the page's edge that draws it (an `any` edge on each other
        // behaviour's), and what the page says of it.
        let name = |b: BehaviourId| model.behaviours[b.index()].name.as_str();
        let guard_of = |e: &hexa_core::sema::model::EdgeInfo| match &e.guard.kind {
            hexa_core::sema::model::TExprKind::Guard(g) => model.guards[g.index()].name.clone(),
            _ => model.expr_text(&e.guard),
        };
        let mut edge_guards = vec![Vec::<String>::new(); edges.len()];
        let mut edge_texts = Vec::with_capacity(model.edges.len());
        for e in &model.edges {
            let sources: Vec<usize> = match e.source {
                hexa_core::sema::model::Source::Behaviour(b) => vec![b.index()],
                hexa_core::sema::model::Source::Any => (0..model.behaviours.len())
                    .filter(|&b| b != e.target.index())
                    .collect(),
            };
            let guard = guard_of(e);
            for a in sources {
                if let Ok(k) = edges.binary_search(&(a, e.target.index())) {
                    if !edge_guards[k].contains(&guard) {
                        edge_guards[k].push(guard.clone());
                    }
                }
            }
            let from = match e.source {
                hexa_core::sema::model::Source::Behaviour(b) => name(b),
                hexa_core::sema::model::Source::Any => "any",
            };
            edge_texts.push(format!("{from} -> {} when {guard}", name(e.target)));
        }
        // The sliding modes renumbered after the behaviours, alike in the path and the frames.
        let mut path = self.path.path().clone();
        let mut frame_modes: Vec<usize> = self.frames.iter().map(|f| f.mode).collect();
        let modes = hexa_exec::modes(model, &mut [&mut path.behaviour, &mut frame_modes]);
        let mut frames = self.frames.clone();
        for (f, m) in frames.iter_mut().zip(frame_modes) {
            f.mode = m;
        }
        ReplayPage {
            title,
            behaviours: model.behaviours.iter().map(|b| b.name.clone()).collect(),
            mode_behaviours: modes
                .iter()
                .map(|(m, _)| m.behaviours().map(|b| b.index()).collect())
                .collect(),
            modes: modes.into_iter().map(|(_, name)| name).collect(),
            initial: model.initial.index(),
            edges,
            obstacles_global: scenario.obstacle_points(),
            safety_radius_m,
            safety_label,
            start_global: [scenario.robot.start.x, scenario.robot.start.y],
            goal_global: plant.goal_global,
            hips_body: plant
                .robot
                .legs()
                .iter()
                .map(|l| [l.hip_body.x, l.hip_body.y])
                .collect(),
            path,
            frames,
            edge_guards: edge_guards.into_iter().map(|g| g.join(", ")).collect(),
            edge_texts,
            sensor_range_m: plant.sensor.spec().range,
            signal_names: self.recorded_columns.clone(),
            signals: self.signals.clone(),
        }
    }
}

impl Observer<PlantState> for ReplayTracks<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let st = r.plant;
        let pose = st.robot.pose;
        // The mode: the behaviour, or the pair a|b while sliding (`exec::modes`).
        let b = r.mode();
        self.path.push([pose.x_m, pose.y_m], b);
        let due = r.t_s >= self.next_s;
        let after = self.after_transition && self.transition_frames < MAX_FRAMES;
        self.after_transition = false;
        if !(due || after) {
            return;
        }
        if after && !due {
            self.transition_frames += 1;
        }
        if due {
            self.next_s = ((r.t_s / self.stride_s).floor() + 1.0) * self.stride_s;
        }
        let mut feet_global = [[0.0; 2]; 6];
        for (dst, f) in feet_global.iter_mut().zip(&st.robot.feet_global) {
            *dst = [f.x, f.y];
        }
        let mut contacts = [false; 6];
        contacts.copy_from_slice(&st.robot.contacts[..6]);
        let nearest = st.sensor.nearest_global();
        let cog = [pose.x_m, pose.y_m];
        let range = st.sensor.spec().range;
        let in_range = nearest.is_some_and(|p| (p[0] - cog[0]).hypot(p[1] - cog[1]) <= range);
        for &(p, w) in &self.recorded {
            self.signals.extend(probe_columns(r.probe(p), w));
        }
        self.frames.push(ReplayFrame {
            nearest_global: nearest,
            nearest_in_range: in_range,
            edge: self.last_edge,
            t_s: r.t_s,
            mode: b,
            pose: [pose.x_m, pose.y_m, pose.theta_rad],
            reference_global: self.plant.reference_global(st),
            feet_global,
            contacts,
            margin_m: st.robot.stability_margin_m,
            v_mps: st.v_mps,
            omega_radps: st.omega_radps,
        });
    }

    fn event(&mut self, e: &Event) {
        // A frame after each change of mode: a transition, a slide's start or end.
        if let Event::Transition(_) | Event::SlideStart { .. } | Event::SlideEnd(_) = e {
            self.after_transition = true;
        }
        if let Event::Transition(tr) = e {
            self.last_edge = Some([tr.edge.index(), tr.from.index(), tr.to.index()]);
        }
    }
}

/// A recorded name's columns at a record: its value's numbers (a bool 0 or 1), or NaN for each
/// of its `width` columns where it has no finite value.
fn probe_columns(value: Option<Value>, width: usize) -> Vec<f64> {
    match value {
        Some(Value::Real(x)) => vec![x],
        Some(Value::Vec2([x, y])) => vec![x, y],
        Some(Value::Bool(b)) => vec![f64::from(u8::from(b))],
        None => vec![f64::NAN; width],
    }
}

/// The probes of `recorded`, each with its number of columns.
fn probes(model: &Model, recorded: &[(String, Probe)]) -> Vec<(Probe, usize)> {
    recorded
        .iter()
        .map(|(name, p)| (*p, p.columns(model, name).len()))
        .collect()
}
