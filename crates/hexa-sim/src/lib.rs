//! `sim`: a robot run. Couples a compiled automaton to the hexapod (`robot`) in a world of
//! obstacles (`world`) as the executor's `Plant`.
//!
//! Each step: sense (the reference point X̃ of Eq. 24, the CoG, θ, the goal, the sensor ports),
//! step the automaton, turn its reference velocity dX̃ into (v, ω) by Eq. 27 (corrected order,
//! docs/paper.md), limit (v, ω) to what the gait allows, step the hexapod. No I/O.
//!
//! `stats` gathers what a robot run did (its statistics, and the paths and series of its
//! plots) as observers of the run.

pub mod config;
pub mod plot;
pub mod ports;
pub mod stats;
pub mod study;
pub mod world;

use crate::world::map::ObstacleMap;
use crate::world::memory::{Memory, MemoryError};
use crate::world::noise::NoiseSettings;
use crate::world::scenario::Scenario;
use crate::world::sensor::{Query, Sensor};
use crate::world::tangent;
use hexa_core::ports::PortTable;
use hexa_core::sema::model::Value;
use hexa_exec::{fmt_real, Inputs, Outputs, Plant, PlantError};
use hexa_robot::{unicycle, Pose, Robot, RobotConfig, RobotError, RobotState};
use nalgebra::Vector2;

/// The robot, its world and the goal.
pub struct RobotPlant {
    pub robot: Robot,
    pub map: ObstacleMap,
    pub goal_global: [f64; 2],
    /// The noise on what the robot perceives (`world::noise`): the scenario's, which a caller
    /// (a study, `hexa run --noise-seed`) may replace before the run.
    pub noise: NoiseSettings,
    sensor: Sensor,
    /// The robot's memory of what it has sensed (`world::memory`), for an automaton that reads
    /// a `map.` port: made at the run's first sensing, forgotten by [`RobotPlant::initial_state`].
    /// Not in the `Copy` state: it is the run's, grown by every sensing in order (one run at a
    /// time per plant).
    memory: std::sync::Mutex<Option<Memory>>,
}

/// The plant's state: the hexapod's, the sensor's memory, and the last command after limiting.
#[derive(Debug, Clone, Copy)]
pub struct PlantState {
    pub robot: RobotState,
    pub sensor: Sensor,
    /// The (v, ω) sent to the hexapod during the step that ended here, m/s and rad/s.
    pub v_mps: f64,
    pub omega_radps: f64,
    /// Whether the limiter changed the command.
    pub limited: bool,
    /// How many times the plant has been advanced: the noise's draws of a sensing are keyed by
    /// it (`world::noise`).
    pub tick: u64,
}

impl RobotPlant {
    /// Builds the robot and the map a scenario describes.
    pub fn from_scenario(s: &Scenario) -> Result<RobotPlant, RobotError> {
        let mut config = RobotConfig::default();
        let g = &mut config.geometry;
        let r = &s.robot;
        for (dst, src) in [
            (&mut g.a_m, r.a),
            (&mut g.b_m, r.b),
            (&mut g.h_m, r.h),
            (&mut g.l1_m, r.l1),
            (&mut g.l2_m, r.l2),
            (&mut g.l3_m, r.l3),
            (&mut g.d_m, r.d),
        ] {
            if let Some(v) = src {
                *dst = v;
            }
        }
        config.duty_factor = r.gait.duty();
        config.cycle_time_s = r.cycle_time;
        config.reference_offset_m = r.reference_offset;
        if let Some(h) = r.step_height {
            config.step_height_m = h;
        }
        Ok(RobotPlant {
            robot: Robot::new(config)?,
            map: ObstacleMap::from_scenario(s),
            goal_global: s.goal_global,
            noise: s.noise,
            sensor: Sensor::new(s.sensor),
            memory: std::sync::Mutex::new(None),
        })
    }

    /// The state at the scenario's start pose, feet at their home footholds. The robot's
    /// memory of a run before is forgotten.
    pub fn initial_state(&self, s: &Scenario) -> Result<PlantState, RobotError> {
        *self.memory_lock() = None;
        let p = s.robot.start;
        Ok(PlantState {
            robot: self.robot.initial_state(Pose::new(p.x, p.y, p.theta))?,
            sensor: self.sensor,
            v_mps: 0.0,
            omega_radps: 0.0,
            limited: false,
            tick: 0,
        })
    }

    fn memory_lock(&self) -> std::sync::MutexGuard<'_, Option<Memory>> {
        // A panic while it was held leaves a memory as good as any: marks are whole cells.
        self.memory.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The robot's memory of this run so far (`None` before a sensing that kept one), given to
    /// `f`.
    pub fn with_memory<T>(&self, f: impl FnOnce(Option<&Memory>) -> T) -> T {
        f(self.memory_lock().as_ref())
    }

    /// The reference point X̃ (Eq. 24), global frame, m.
    pub fn reference_global(&self, state: &PlantState) -> [f64; 2] {
        let r = self.robot.reference_point(&state.robot);
        [r.x, r.y]
    }
}

impl Plant for RobotPlant {
    type State = PlantState;

    /// The hexapod's table ([`ports::hexapod`]).
    fn ports(&self) -> &PortTable {
        ports::hexapod()
    }

    /// The hexapod's ports (`ports`): the reference point X̃, the CoG, θ, the goal, and the sensor's
    /// ports (its range around the CoG, the points in range ranked and measured from X̃, the
    /// clearance toward the goal: `world::sensor`), under the plant's noise (`world::noise`).
    /// The sensor is read at every call, whether the automaton reads its ports or not (its memory
    /// is part of the state). For an automaton that reads `map.waypoint` or `map.unreachable`,
    /// every call marks the robot's memory with what the sensor saw and plans from X̃ as read
    /// (`world::memory`).
    fn sense(&self, state: &mut PlantState, inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        let pose = state.robot.pose;
        let cog = [pose.x_m, pose.y_m];
        let reference = self.reference_global(state);
        let query = Query {
            cog_global: cog,
            heading_rad: pose.theta_rad,
            focus_global: reference,
            toward_global: self.goal_global,
        };
        SEEN.with_borrow_mut(|seen| {
            // The points in range as seen, kept for the tangents.
            seen.points.clear();
            let (r, offset) = match self.noise.draws(state.tick) {
                None => {
                    let r = state.sensor.sense_noisy(&self.map, &query, |p| {
                        seen.points.push(p);
                        Some(p)
                    });
                    (r, [0.0, 0.0])
                }
                Some(mut draws) => {
                    let offset = draws.reference_offset();
                    let r = state.sensor.sense_noisy(&self.map, &query, |p| {
                        let s = draws.point(p);
                        seen.points.extend(s);
                        s
                    });
                    (r, offset)
                }
            };
            let read = |p: [f64; 2]| [p[0] + offset[0], p[1] + offset[1]];
            // Found only when the automaton reads one of its ports.
            let mut tangents = None;
            let spec = *state.sensor.spec();
            let Seen { points, scratch } = seen;
            // The memory, kept only for an automaton that reads it; the plan is from X̃ as the
            // automaton reads it.
            let mut memory = None;
            if inputs.reads(ports::WAYPOINT) || inputs.reads(ports::UNREACHABLE) {
                let mut guard = self.memory_lock();
                if guard.is_none() {
                    let made = Memory::new(
                        self.map.points(),
                        reference,
                        self.goal_global,
                        spec.cell,
                        spec.range,
                        spec.block,
                    )
                    .map_err(|e| PlantError::plant(RobotPlantError::Memory(e)))?;
                    *guard = Some(made);
                }
                let m = guard.as_mut().expect("made above");
                m.mark(cog, spec.range, points);
                memory = Some(m.plan(read(reference)));
            }
            inputs.fill(|port| {
                let mut tangent = || {
                    *tangents.get_or_insert_with(|| {
                        tangent::tangents(
                            points,
                            reference,
                            self.goal_global,
                            spec.range,
                            spec.block,
                            scratch,
                        )
                    })
                };
                Some(match port {
                    ports::REFERENCE => Value::Vec2(read(reference)),
                    ports::POSITION => Value::Vec2(read(cog)),
                    ports::HEADING => Value::Real(pose.theta_rad),
                    ports::GOAL => Value::Vec2(self.goal_global),
                    ports::DETECTED => Value::Bool(r.detected),
                    ports::OBSTACLE => Value::Vec2(r.obstacle_global),
                    ports::NEAREST => Value::Vec2(r.nearest_global),
                    ports::GOAL_CLEARANCE => Value::Real(r.goal_clearance_m),
                    ports::REPULSION => Value::Vec2(r.repulsion),
                    ports::BLOCKED => Value::Bool(tangent().blocked),
                    ports::TANGENT_LEFT => Value::Vec2(tangent().left_global),
                    ports::TANGENT_RIGHT => Value::Vec2(tangent().right_global),
                    ports::WAYPOINT => Value::Vec2(memory?.waypoint_global),
                    ports::UNREACHABLE => Value::Bool(memory?.unreachable),
                    _ => return None,
                })
            })
        })
    }

    fn name(&self) -> &str {
        "the robot model"
    }

    /// The reference point X̃: a robot that makes progress moves it.
    fn position(&self, state: &PlantState) -> Option<[f64; 2]> {
        Some(self.reference_global(state))
    }

    /// `robot.reference_velocity` (zero when the automaton sends none) through Eq. 27 and the
    /// gait's bounds to the hexapod's stepper.
    fn advance(
        &self,
        state: &PlantState,
        dt_s: f64,
        outputs: &Outputs<'_>,
    ) -> Result<PlantState, PlantError> {
        let mut next = *state;
        self.advance_into(state, dt_s, outputs, &mut next)?;
        Ok(next)
    }

    /// [`Plant::advance`] in place: the hexapod's state (about a kilobyte) is written into
    /// `next` by the stepper, not copied.
    fn advance_into(
        &self,
        state: &PlantState,
        dt_s: f64,
        outputs: &Outputs<'_>,
        next: &mut PlantState,
    ) -> Result<(), PlantError> {
        let [vx, vy] = outputs
            .vec2(ports::REFERENCE_VELOCITY)
            .unwrap_or([0.0, 0.0]);
        let theta = state.robot.pose.theta_rad;
        // Eq. 27 (corrected order), then the gait's bounds on (v, ω). A command so large that
        // Eq. 27 overflows would be a standstill to the limiter: it is an error instead.
        let (v, omega) = unicycle::unicycle_from_reference_turned(
            state.robot.heading_sin_cos,
            self.robot.reference_offset_m(),
            Vector2::new(vx, vy),
        );
        if !(v.is_finite() && omega.is_finite()) {
            return Err(PlantError::plant(RobotPlantError::Command {
                reference_velocity_mps: [vx, vy],
                heading_rad: theta,
                v_mps: v,
                omega_radps: omega,
            }));
        }
        // Limited once: the stepper takes the limited command as it is.
        let lim = self.robot.limit(v, omega);
        self.robot
            .step_limited_into(&state.robot, dt_s, lim, &mut next.robot)
            .map_err(|e| PlantError::plant(RobotPlantError::Robot(e)))?;
        next.sensor = state.sensor;
        next.v_mps = lim.v_mps;
        next.omega_radps = lim.omega_radps;
        next.limited = lim.limited;
        next.tick = state.tick.wrapping_add(1);
        Ok(())
    }
}

/// The points in range of one sensing and the tangents' buffers: per thread, reused, so that a
/// step allocates nothing once they have grown.
#[derive(Default)]
struct Seen {
    points: Vec<[f64; 2]>,
    scratch: tangent::Scratch,
}

thread_local! {
    static SEEN: std::cell::RefCell<Seen> = std::cell::RefCell::new(Seen::default());
}

/// Why the robot plant refused a step: its own errors, which the executor carries as
/// [`PlantError::Plant`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotPlantError {
    /// The commanded reference velocity is not a finite vector, or the robot's unicycle transform
    /// (Eq. 27) turns it into a (v, ω) that is not finite.
    #[error(
        "Eq. 27 turns the commanded reference velocity [{}, {}] m/s at θ = {} rad into v = {} m/s, ω = {} rad/s, which is not a finite command",
        fmt_real(reference_velocity_mps[0]), fmt_real(reference_velocity_mps[1]),
        fmt_real(*heading_rad), fmt_real(*v_mps), fmt_real(*omega_radps)
    )]
    Command {
        reference_velocity_mps: [f64; 2],
        heading_rad: f64,
        v_mps: f64,
        omega_radps: f64,
    },
    /// The hexapod model refused the step.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The robot's memory cannot be kept for this world (`world::memory`).
    #[error(transparent)]
    Memory(#[from] MemoryError),
}

/// Why a robot run could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StartError {
    #[error("the robot of scenario `{scenario}`: {source}")]
    Robot {
        scenario: String,
        source: RobotError,
    },
    #[error("dt = {dt_s} s is longer than the gait allows ({max_s} s, half its shorter phase)")]
    Step { dt_s: f64, max_s: f64 },
    /// The run's options are outside their ranges.
    #[error(transparent)]
    Options(#[from] hexa_exec::OptionError),
    /// The automaton was checked against another port table than the hexapod's.
    #[error(transparent)]
    Ports(#[from] hexa_exec::PortsMismatch),
}

impl From<hexa_exec::SetupError> for StartError {
    fn from(e: hexa_exec::SetupError) -> StartError {
        match e {
            hexa_exec::SetupError::Options(e) => StartError::Options(e),
            hexa_exec::SetupError::Ports(e) => StartError::Ports(e),
        }
    }
}

/// Builds the plant a scenario describes and its state at the start pose, checking that `dt_s`
/// suits the gait.
pub fn prepare(scenario: &Scenario, dt_s: f64) -> Result<(RobotPlant, PlantState), StartError> {
    let robot_err = |source| StartError::Robot {
        scenario: scenario.name.clone(),
        source,
    };
    let plant = RobotPlant::from_scenario(scenario).map_err(robot_err)?;
    if dt_s > plant.robot.max_dt_s() {
        return Err(StartError::Step {
            dt_s,
            max_s: plant.robot.max_dt_s(),
        });
    }
    let state = plant.initial_state(scenario).map_err(robot_err)?;
    Ok((plant, state))
}

/// Runs a compiled robot automaton on a scenario: builds the plant, starts at the scenario's pose
/// and runs to the end, handing rows and events to `obs`.
pub fn run_scenario(
    model: &hexa_core::sema::model::Model,
    code: &hexa_core::ir::Compiled,
    scenario: &Scenario,
    options: hexa_exec::Options,
    obs: &mut impl hexa_exec::Observer<PlantState>,
) -> Result<(RobotPlant, hexa_exec::Summary), StartError> {
    let (plant, state) = prepare(scenario, options.dt_s)?;
    let summary = {
        let ex = hexa_exec::Executor::new(model, code, &plant, state, options)?;
        ex.run(obs)
    };
    Ok((plant, summary))
}

/// A robot run's trace columns (`exec::trace`): the reference point, the CoG and heading, the
/// (v, ω) sent, the commanded reference-point velocity, for each leg the foot (global frame),
/// contact (1 in stance) and joint angles, and the static stability margin.
impl hexa_exec::trace::Columns<PlantState> for RobotPlant {
    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = [
            "ref_x_m",
            "ref_y_m",
            "cog_x_m",
            "cog_y_m",
            "theta_rad",
            "v_mps",
            "omega_radps",
            "ref_vx_mps",
            "ref_vy_mps",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for leg in 1..=6 {
            for c in [
                "foot_x_m",
                "foot_y_m",
                "foot_z_m",
                "contact",
                "alpha_rad",
                "beta_rad",
                "gamma_rad",
            ] {
                names.push(format!("leg{leg}_{c}"));
            }
        }
        names.push("margin_m".into());
        names
    }

    fn values(&self, r: &hexa_exec::Record<'_, PlantState>, out: &mut Vec<f64>) {
        let st = r.plant;
        let pose = st.robot.pose;
        let reference = self.reference_global(st);
        let velocity = r
            .outputs()
            .vec2(ports::REFERENCE_VELOCITY)
            .unwrap_or([0.0, 0.0]);
        out.extend([
            reference[0],
            reference[1],
            pose.x_m,
            pose.y_m,
            pose.theta_rad,
            st.v_mps,
            st.omega_radps,
            velocity[0],
            velocity[1],
        ]);
        for leg in 0..6 {
            let f = st.robot.feet_global[leg];
            let q = st.robot.joint_angles[leg].rad();
            let contact = if st.robot.contacts[leg] { 1.0 } else { 0.0 };
            out.extend([f.x, f.y, f.z, contact, q.x, q.y, q.z]);
        }
        out.push(st.robot.stability_margin_m);
    }
}
