//! What a robot run did, gathered row by row as the run goes: observers of the robot plant's
//! runs, no I/O. [`StatsObserver`] keeps the run's statistics ([`Stats`]: path length, closest
//! approach, stability margin, fastest joint, limited steps, distance to the goal), as `hexa run`
//! reports them and a study would tabulate them; [`Tracks`] keeps the paths and time series the
//! plots draw, only those asked for (a long run does not grow what is not drawn).

use super::{PlantState, RobotPlant};
use crate::exec::{Event, Observer, Record};
use crate::plot::BehaviourPath;
use crate::sema::model::BehaviourId;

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
}

impl Default for Stats {
    fn default() -> Stats {
        Stats {
            path_length_m: 0.0,
            closest_reference_m: f64::INFINITY,
            closest_cog_m: f64::INFINITY,
            lowest_margin_m: f64::INFINITY,
            fastest_joint: None,
            limited_steps: 0,
            goal_distance_m: None,
        }
    }
}

/// Gathers a robot run's [`Stats`].
pub struct StatsObserver<'p> {
    plant: &'p RobotPlant,
    last_cog: Option<[f64; 2]>,
    pub stats: Stats,
}

impl<'p> StatsObserver<'p> {
    pub fn new(plant: &'p RobotPlant) -> StatsObserver<'p> {
        StatsObserver {
            plant,
            last_cog: None,
            stats: Stats::default(),
        }
    }
}

impl Observer<PlantState> for StatsObserver<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let st = r.plant;
        let pose = st.robot.pose;
        let cog = [pose.x_m, pose.y_m];
        let reference = self.plant.reference_global(st);
        let s = &mut self.stats;
        if let Some(last) = self.last_cog {
            s.path_length_m += (cog[0] - last[0]).hypot(cog[1] - last[1]);
        }
        self.last_cog = Some(cog);
        if let Some(d) = self.plant.map.nearest_distance(reference) {
            s.closest_reference_m = s.closest_reference_m.min(d);
        }
        if let Some(d) = self.plant.map.nearest_distance(cog) {
            s.closest_cog_m = s.closest_cog_m.min(d);
        }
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
    }
}

/// The reference point's distance to the goal, m.
fn goal_distance(plant: &RobotPlant, reference: [f64; 2]) -> f64 {
    let g = plant.goal_global;
    (g[0] - reference[0]).hypot(g[1] - reference[1])
}

/// A transition, where the reference point was when it fired.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitionMark {
    /// The reference point, global frame, m.
    pub reference_global: [f64; 2],
    pub from: BehaviourId,
    pub to: BehaviourId,
}

/// The paths and time series of a robot run, for its plots.
pub struct Tracks<'p> {
    plant: &'p RobotPlant,
    /// Keep the paths and the transitions (the trajectory plot).
    paths: bool,
    /// Keep the time series (the series plot).
    series: bool,
    /// The CoG's and the reference point's paths, with the behaviour at each row.
    pub cog: BehaviourPath,
    pub reference: BehaviourPath,
    pub transitions: Vec<TransitionMark>,
    /// Time, s; v, m/s; ω, rad/s; the reference point's distance to the goal, m.
    pub time_s: Vec<f64>,
    pub v_mps: Vec<f64>,
    pub omega_radps: Vec<f64>,
    pub goal_distance_m: Vec<f64>,
    last_reference: [f64; 2],
}

impl<'p> Tracks<'p> {
    /// Keeps the paths if `paths`, the time series if `series`.
    pub fn new(plant: &'p RobotPlant, paths: bool, series: bool) -> Tracks<'p> {
        Tracks {
            plant,
            paths,
            series,
            cog: BehaviourPath::default(),
            reference: BehaviourPath::default(),
            transitions: Vec::new(),
            time_s: Vec::new(),
            v_mps: Vec::new(),
            omega_radps: Vec::new(),
            goal_distance_m: Vec::new(),
            last_reference: [0.0; 2],
        }
    }
}

impl Observer<PlantState> for Tracks<'_> {
    fn record(&mut self, r: &Record<'_, PlantState>) {
        let st = r.plant;
        let reference = self.plant.reference_global(st);
        self.last_reference = reference;
        let b = r.mode();
        if self.paths {
            let pose = st.robot.pose;
            self.cog.points_global.push([pose.x_m, pose.y_m]);
            self.cog.behaviour.push(b);
            self.reference.points_global.push(reference);
            self.reference.behaviour.push(b);
        }
        if self.series {
            self.time_s.push(r.t_s);
            self.v_mps.push(st.v_mps);
            self.omega_radps.push(st.omega_radps);
            self.goal_distance_m
                .push(goal_distance(self.plant, reference));
        }
    }

    fn event(&mut self, e: &Event) {
        if let (true, Event::Transition(tr)) = (self.paths, e) {
            self.transitions.push(TransitionMark {
                reference_global: self.last_reference,
                from: tr.from,
                to: tr.to,
            });
        }
    }
}
