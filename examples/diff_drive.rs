//! Embedding hexa: a plant written here, a differential-drive robot, driven by the paper's
//! navigation automaton (`automata/navigation.ha`) through the library's public API only.
//!
//! The robot is a unicycle (a two-wheeled base: forward speed v, turn rate ω) with the paper's
//! reference point X̃ a distance L ahead of its centre; a range sensor sees point obstacles
//! around the centre. The automaton reads `robot.reference`, `scenario.goal`, `sensor.obstacle`
//! and `sensor.detected` and sends `robot.reference_velocity`; the plant gives those ports by
//! name, and turns the velocity into (v, ω) so that X̃ follows it, within the base's limits. The
//! world is the paper's simulation I: two point obstacles between the start and the goal.
//!
//! `cargo run --example diff_drive [FILE.ha]`

use hexa::exec::{
    End, Event, Executor, Handle, Inputs, Observer, Options, Outputs, Plant, PlantError, Record,
};
use hexa::sim::ports::{self as hexapod, *};
use hexa::{compile, CompileOptions};
use hexa::{Model, PortTable, Value};

/// The base: its reference point offset, its limits, the obstacles and the goal.
struct DiffDrive {
    /// How far ahead of the centre the reference point X̃ is, m.
    reference_offset_m: f64,
    /// The fastest forward speed, m/s, and turn rate, rad/s.
    max_speed_mps: f64,
    max_turn_radps: f64,
    /// The sensor's range around the centre, m.
    sensor_range_m: f64,
    obstacles_global: Vec<[f64; 2]>,
    goal_global: [f64; 2],
}

/// The robot at one instant: plain `Copy` data, as the executor requires.
#[derive(Debug, Clone, Copy)]
struct Pose {
    /// The centre, global frame, m.
    x_m: f64,
    y_m: f64,
    /// The heading θ from the global Y axis, counter-clockwise, rad (hexa's convention).
    theta_rad: f64,
    /// The sensor's memory: the last obstacle point seen.
    last_seen: Option<[f64; 2]>,
}

impl DiffDrive {
    /// The unit vector of heading θ.
    fn ahead(theta: f64) -> [f64; 2] {
        [-theta.sin(), theta.cos()]
    }

    /// X̃ = centre + L · heading.
    fn reference(&self, s: &Pose) -> [f64; 2] {
        let [hx, hy] = DiffDrive::ahead(s.theta_rad);
        let l = self.reference_offset_m;
        [s.x_m + l * hx, s.y_m + l * hy]
    }

    /// The nearest obstacle point to X̃ among those within range of the centre.
    fn sense_obstacle(&self, s: &Pose, reference: [f64; 2]) -> Option<[f64; 2]> {
        let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        self.obstacles_global
            .iter()
            .filter(|o| dist(**o, [s.x_m, s.y_m]) <= self.sensor_range_m)
            .min_by(|a, b| dist(**a, reference).total_cmp(&dist(**b, reference)))
            .copied()
    }
}

/// The base's own error: a commanded velocity, m/s, that is not finite.
#[derive(Debug)]
struct NotFinite([f64; 2]);

impl std::fmt::Display for NotFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [x, y] = self.0;
        write!(f, "the commanded velocity [{x}, {y}] m/s is not finite")
    }
}

impl std::error::Error for NotFinite {}

impl Plant for DiffDrive {
    type State = Pose;

    fn ports(&self) -> &PortTable {
        hexapod::hexapod()
    }

    fn sense(&self, s: &mut Pose, inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        let reference = self.reference(s);
        let seen = self.sense_obstacle(s, reference);
        if seen.is_some() {
            s.last_seen = seen;
        }
        // Before the first detection, a point far behind the robot (as hexa's own sensor).
        let [hx, hy] = DiffDrive::ahead(s.theta_rad);
        let far = [s.x_m - 1e9 * hx, s.y_m - 1e9 * hy];
        inputs.fill(|port| match port {
            REFERENCE => Some(Value::Vec2(reference)),
            POSITION => Some(Value::Vec2([s.x_m, s.y_m])),
            HEADING => Some(Value::Real(s.theta_rad)),
            GOAL => Some(Value::Vec2(self.goal_global)),
            DETECTED => Some(Value::Bool(seen.is_some())),
            OBSTACLE | NEAREST => Some(Value::Vec2(s.last_seen.unwrap_or(far))),
            // This plant has no other port: an automaton that reads one does not run on it.
            _ => None,
        })
    }

    fn name(&self) -> &str {
        "the differential drive"
    }

    fn advance(&self, s: &Pose, dt_s: f64, outputs: &Outputs<'_>) -> Result<Pose, PlantError> {
        let [ux, uy] = outputs.vec2(REFERENCE_VELOCITY).unwrap_or([0.0, 0.0]);
        if !(ux.is_finite() && uy.is_finite()) {
            return Err(PlantError::plant(NotFinite([ux, uy])));
        }
        // X̃' = v · heading + L ω · heading rotated by +90°: solved for (v, ω), X̃ follows u.
        let (sin, cos) = s.theta_rad.sin_cos();
        let v = -ux * sin + uy * cos;
        let omega = (-ux * cos - uy * sin) / self.reference_offset_m;
        // Within the base's limits, scaled together so that the direction is kept.
        let scale = (v.abs() / self.max_speed_mps)
            .max(omega.abs() / self.max_turn_radps)
            .max(1.0);
        let (v, omega) = (v / scale, omega / scale);
        // The exact arc under (v, ω) held over the step.
        let theta = s.theta_rad + omega * dt_s;
        let (x, y) = if (omega * dt_s).abs() < 1e-9 {
            let mid = s.theta_rad + 0.5 * omega * dt_s;
            (s.x_m - v * dt_s * mid.sin(), s.y_m + v * dt_s * mid.cos())
        } else {
            let r = v / omega;
            (
                s.x_m + r * (theta.cos() - s.theta_rad.cos()),
                s.y_m + r * (theta.sin() - s.theta_rad.sin()),
            )
        };
        Ok(Pose {
            x_m: x,
            y_m: y,
            theta_rad: theta,
            last_seen: s.last_seen,
        })
    }
}

/// Prints each transition, keeps the sequence of behaviours, and keeps the reference point's closest approach to the sensed
/// obstacle (the automaton's inputs, read through handles found once) and the path length.
struct Watch<'m> {
    model: &'m Model,
    /// Print the transitions as they come.
    print: bool,
    reference: Handle,
    obstacle: Handle,
    closest_m: f64,
    path_m: f64,
    last: Option<[f64; 2]>,
    /// The behaviours in the order they were entered.
    sequence: Vec<String>,
}

impl Observer<Pose> for Watch<'_> {
    fn record(&mut self, r: &Record<'_, Pose>) {
        if let (Value::Vec2(p), Value::Vec2(o)) = (r.get(self.reference), r.get(self.obstacle)) {
            self.closest_m = self.closest_m.min((p[0] - o[0]).hypot(p[1] - o[1]));
        }
        let centre = [r.plant.x_m, r.plant.y_m];
        if let Some(last) = self.last {
            self.path_m += (centre[0] - last[0]).hypot(centre[1] - last[1]);
        }
        self.last = Some(centre);
    }

    fn event(&mut self, e: &Event) {
        if let Event::Transition(t) = e {
            self.sequence
                .push(self.model.behaviours[t.to.index()].name.clone());
            if self.print {
                println!("{:8.3} s  {}", t.t_s, self.model.edge_label(t.edge));
            }
        }
    }
}

/// The paper's simulation I: from the origin facing +Y to (0, 1.4), past two obstacles.
fn simulation_one() -> (DiffDrive, Pose) {
    let plant = DiffDrive {
        reference_offset_m: 0.1,
        max_speed_mps: 0.1,
        max_turn_radps: 1.0,
        sensor_range_m: 0.5,
        obstacles_global: vec![[0.05, 0.45], [-0.08, 1.0]],
        goal_global: [0.0, 1.4],
    };
    let start = Pose {
        x_m: 0.0,
        y_m: 0.0,
        theta_rad: 0.0,
        last_seen: None,
    };
    (plant, start)
}

/// What a run did: the executor's summary and what the observer saw.
struct Ran {
    /// How the run ended, in words.
    end: String,
    summary: hexa::exec::Summary,
    /// The behaviours in the order they were entered.
    sequence: Vec<String>,
    /// The centre's path, m.
    path_m: f64,
    /// The reference point's closest approach to the sensed obstacle point, m.
    closest_m: f64,
}

/// Loads, checks, compiles and runs the automaton `src` on the base in simulation I; prints the
/// transitions as they come if `print`.
fn run(name: &str, src: &str, print: bool) -> Result<Ran, Box<dyn std::error::Error>> {
    let loaded = hexa::load(src, &[]);
    eprint!(
        "{}",
        hexa::diag::render_human(&loaded.diagnostics, name, src, false)
    );
    let Some(model) = loaded.model.as_ref().filter(|_| !loaded.has_errors()) else {
        return Err(format!("`{name}` has errors; it cannot run").into());
    };
    let code = compile(model, CompileOptions::default());
    let (plant, start) = simulation_one();
    let handle =
        |n: &str| Handle::find(model, &code, n).ok_or(format!("`{name}` has no input `{n}`"));
    let mut watch = Watch {
        model,
        print,
        reference: handle("p")?,
        obstacle: handle("obstacle")?,
        closest_m: f64::INFINITY,
        path_m: 0.0,
        last: None,
        sequence: vec![model.behaviours[code.initial.index()].name.clone()],
    };
    let ex = Executor::new(model, &code, &plant, start, Options::default())?;
    let summary = ex.run(&mut watch);
    let end = match &summary.end {
        End::AtRest(b) => format!("arrived: at rest in `{}`", model.behaviours[b.index()].name),
        End::Error(e) => format!("error[{}]: {}", e.code(), e.message(model)),
        other => format!("{other:?}"),
    };
    Ok(Ran {
        end,
        summary,
        sequence: watch.sequence,
        path_m: watch.path_m,
        closest_m: watch.closest_m,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let ran = match std::env::args().nth(1) {
        Some(path) => {
            let src = std::fs::read_to_string(&path)?;
            run(&path, &src, true)?
        }
        None => run(
            "automata/navigation.ha",
            include_str!("../automata/navigation.ha"),
            true,
        )?,
    };
    println!(
        "{} at t = {:.2} s after {} steps: {}",
        ran.end,
        ran.summary.t_end_s,
        ran.summary.steps,
        ran.sequence.join(" → ")
    );
    println!(
        "path {:.3} m (centre); the reference point came within {:.3} m of an obstacle",
        ran.path_m, ran.closest_m
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    /// `cargo test` runs this (the example is a test target): the base arrives, by the paper's
    /// sequence of behaviours, without touching the safety circle (d_o = 0.2 m, less the fat
    /// guard's δ = 0.01 m).
    #[test]
    fn the_base_arrives_by_the_papers_sequence() {
        let super::Ran {
            summary,
            sequence,
            path_m,
            closest_m,
            ..
        } = super::run(
            "automata/navigation.ha",
            include_str!("../automata/navigation.ha"),
            false,
        )
        .unwrap();
        assert!(
            matches!(summary.end, hexa::exec::End::AtRest(_)),
            "{:?}",
            summary.end
        );
        assert_eq!(
            sequence,
            [
                "goal_attraction",
                "follow_cw",
                "goal_attraction",
                "follow_ccw",
                "goal_attraction",
                "arrived"
            ]
        );
        // At least the straight line from the reference point's start to the goal, 1.3 m.
        assert!(path_m > 1.3, "{path_m}");
        assert!(closest_m > 0.19, "{closest_m}");
    }
}
