//! Embedding hexa: two plants written here, each declaring ports of its own, each with its own
//! automaton, checked and run through the library's public API only.
//!
//! - A differential drive: its outputs are its two wheel speeds (m/s), its inputs its own pose
//!   and a goal. The pose moves through the heading, non-linearly in the wheel speeds, so its
//!   table declares no motion of the pose along a flow ([`Motion::Undeclared`]) and the checker
//!   is honest about it: what it proves holds for every rate of the pose, and a search whose
//!   answer depends on one stays open. Its automaton turns toward the goal, drives there
//!   steering, and stops.
//! - A point mass: its position is the integral of the velocity it is sent, and its table says
//!   so ([`Motion::Integral`]): the checker moves the position along each flow by the velocity
//!   the behaviour sends. Its automaton patrols a post: inside the radius it steers out,
//!   outside in, both along the tangent, so the two flows push onto the circle. The checker
//!   finds the chattering there (a sliding point, confirmed by a run), and the executor's
//!   sliding mode follows the circle.
//!
//! `cargo run --example diff_drive`

use hexa::exec::{
    ChatterOptions, End, Event, Executor, Inputs, Observer, Options, Outputs, Plant, PlantError,
    Record, Summary,
};
use hexa::{compile, CheckOptions, CheckReport, CompileOptions, Model};
use hexa::{PortDecl, PortId, PortTable, Type, Value};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// A command that is not finite: a plant's own error, through `PlantError::plant`.
#[derive(Debug, Clone, PartialEq)]
struct NotFinite {
    /// The port it was sent to.
    port: &'static str,
    value: [f64; 2],
}

impl std::fmt::Display for NotFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let [x, y] = self.value;
        write!(
            f,
            "`{}` was sent [{x}, {y}], which is not finite",
            self.port
        )
    }
}

impl std::error::Error for NotFinite {}

/// Both plants keep to a square arena this far from the origin on each axis, m: the domain of
/// their positions, which the checker proves over.
const ARENA_M: f64 = 100.0;

// ---- the differential drive --------------------------------------------------------------------

/// The drive's ports, by their places in its table (`drive_ports`).
const DRIVE_POSITION: PortId = PortId::new(0);
const DRIVE_HEADING: PortId = PortId::new(1);
const DRIVE_GOAL: PortId = PortId::new(2);
const DRIVE_WHEELS: PortId = PortId::new(3);

/// The drive's table: the pose's motion is not declared (the heading turns the wheel speeds'
/// mean into the position's rate); the goal is held.
fn drive_ports() -> PortTable {
    let ports = vec![
        PortDecl::input("drive.position", Type::Vec2)
            .unit("m")
            .meaning("the midpoint of the axle")
            .domain(-ARENA_M, ARENA_M),
        PortDecl::input("drive.heading", Type::Real)
            .unit("rad")
            .meaning(
                "the direction the drive faces, from the X axis, counter-clockwise, in [−π, π]",
            )
            .domain(-PI, PI),
        PortDecl::input("drive.goal", Type::Vec2)
            .unit("m")
            .meaning("where the drive is sent")
            .domain(-ARENA_M, ARENA_M)
            .held(),
        PortDecl::output("drive.wheels", Type::Vec2)
            .unit("m/s")
            .meaning("the speeds of the left and the right wheel"),
    ];
    PortTable::new("the differential drive", ports).expect("the drive's table is valid")
}

/// A two-wheeled base: its track (the distance between its wheels), its fastest wheel, and
/// where it is sent.
struct DiffDrive {
    ports: Arc<PortTable>,
    track_m: f64,
    max_wheel_mps: f64,
    goal: [f64; 2],
}

/// The drive at one instant: plain `Copy` data, as the executor requires.
#[derive(Debug, Clone, Copy)]
struct Pose {
    x_m: f64,
    y_m: f64,
    /// From the X axis, counter-clockwise, rad.
    theta_rad: f64,
}

impl Plant for DiffDrive {
    type State = Pose;

    fn ports(&self) -> &PortTable {
        &self.ports
    }

    fn sense(&self, s: &mut Pose, inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        inputs.fill(|port| match port {
            DRIVE_POSITION => Some(Value::Vec2([s.x_m, s.y_m])),
            // Within [−π, π], the domain the table declares.
            DRIVE_HEADING => Some(Value::Real((s.theta_rad + PI).rem_euclid(TAU) - PI)),
            DRIVE_GOAL => Some(Value::Vec2(self.goal)),
            _ => None,
        })
    }

    fn name(&self) -> &str {
        "the differential drive"
    }

    fn position(&self, s: &Pose) -> Option<[f64; 2]> {
        Some([s.x_m, s.y_m])
    }

    fn advance(&self, s: &Pose, dt_s: f64, outputs: &Outputs<'_>) -> Result<Pose, PlantError> {
        let wheels = outputs.vec2(DRIVE_WHEELS).unwrap_or([0.0, 0.0]);
        if !wheels.iter().all(|w| w.is_finite()) {
            return Err(PlantError::plant(NotFinite {
                port: "drive.wheels",
                value: wheels,
            }));
        }
        let [left, right] = wheels.map(|w| w.clamp(-self.max_wheel_mps, self.max_wheel_mps));
        let v = 0.5 * (left + right);
        let omega = (right - left) / self.track_m;
        // The exact arc under (v, ω) held over the step.
        let theta = s.theta_rad + omega * dt_s;
        let (x, y) = if (omega * dt_s).abs() < 1e-9 {
            let mid = s.theta_rad + 0.5 * omega * dt_s;
            (s.x_m + v * dt_s * mid.cos(), s.y_m + v * dt_s * mid.sin())
        } else {
            let r = v / omega;
            (
                s.x_m + r * (theta.sin() - s.theta_rad.sin()),
                s.y_m - r * (theta.cos() - s.theta_rad.cos()),
            )
        };
        Ok(Pose {
            x_m: x,
            y_m: y,
            theta_rad: theta,
        })
    }
}

/// Turns in place toward the goal until it faces it (the cosine of the heading error above
/// 0.99), drives there steering by the error's sine, turns again where the cosine falls below
/// 0.9, and stops within `arrive` of the goal.
const GOTO: &str = "automaton goto
param speed = 0.2
param spin = 0.1
param steer = 0.2
param arrive = 0.05
input p: vec2 from drive.position
input heading: real from drive.heading
input goal: vec2 from drive.goal
output wheels: vec2 to drive.wheels = [0, 0]
let to_goal = (goal - p) / max(dist(p, goal), arrive)
let facing = [cos(heading), sin(heading)]
// The cosine and the sine of the heading error.
let ahead = dot(facing, to_goal)
let left = cross(facing, to_goal)
behaviour turn { wheels = if left >= 0 then [-spin, spin] else [spin, -spin] }
behaviour drive { wheels = [speed - steer * left, speed + steer * left] }
behaviour arrived { }
initial turn
any -> arrived when dist(p, goal) < arrive
turn -> drive when ahead > 0.99
drive -> turn when ahead < 0.9
";

// ---- the point mass ----------------------------------------------------------------------------

const MASS_POSITION: PortId = PortId::new(0);
const MASS_POST: PortId = PortId::new(1);
const MASS_VELOCITY: PortId = PortId::new(2);

/// The mass's table: its position the integral of its velocity, the post held.
fn mass_ports() -> PortTable {
    let ports = vec![
        PortDecl::input("mass.position", Type::Vec2)
            .unit("m")
            .meaning("where the mass is")
            .domain(-ARENA_M, ARENA_M)
            .integral_of("mass.velocity"),
        PortDecl::input("mass.post", Type::Vec2)
            .unit("m")
            .meaning("the post it patrols")
            .domain(-ARENA_M, ARENA_M)
            .held(),
        PortDecl::output("mass.velocity", Type::Vec2)
            .unit("m/s")
            .meaning("its velocity"),
    ];
    PortTable::new("the point mass", ports).expect("the mass's table is valid")
}

/// A mass that moves at the velocity it is sent, around a post.
struct Mass {
    ports: Arc<PortTable>,
    post: [f64; 2],
}

impl Plant for Mass {
    /// The position, m.
    type State = [f64; 2];

    fn ports(&self) -> &PortTable {
        &self.ports
    }

    fn sense(&self, p: &mut [f64; 2], inputs: &mut Inputs<'_>) -> Result<(), PlantError> {
        inputs.fill(|port| match port {
            MASS_POSITION => Some(Value::Vec2(*p)),
            MASS_POST => Some(Value::Vec2(self.post)),
            _ => None,
        })
    }

    fn name(&self) -> &str {
        "the point mass"
    }

    fn position(&self, p: &[f64; 2]) -> Option<[f64; 2]> {
        Some(*p)
    }

    fn advance(&self, p: &[f64; 2], dt_s: f64, o: &Outputs<'_>) -> Result<[f64; 2], PlantError> {
        let v = o.vec2(MASS_VELOCITY).unwrap_or([0.0, 0.0]);
        if !v.iter().all(|x| x.is_finite()) {
            return Err(PlantError::plant(NotFinite {
                port: "mass.velocity",
                value: v,
            }));
        }
        Ok([p[0] + dt_s * v[0], p[1] + dt_s * v[1]])
    }
}

/// Inside the radius `r` it steers outward, outside inward, both at `v` along the tangent as
/// well: the flows push onto the circle from both sides.
const PATROL: &str = "automaton patrol
param v = 0.5
param r = 1
input p: vec2 from mass.position
input post: vec2 from mass.post
output u: vec2 to mass.velocity
// The unit vector from the post (shortened within 1 cm of it) and the tangent.
let out = (p - post) / max(dist(p, post), 0.01)
let along = rotate(out, pi / 2)
behaviour inward { u = v * (along - out) }
behaviour outward { u = v * (along + out) }
initial inward
inward -> outward when dist(p, post) < r
outward -> inward when dist(p, post) > r
";

// ---- checking and running ----------------------------------------------------------------------

/// Loads `src` against `ports` and runs the checker on it; prints what either found.
fn check(
    name: &str,
    src: &str,
    ports: &Arc<PortTable>,
    print: bool,
) -> Result<(Model, CheckReport), Box<dyn std::error::Error>> {
    let loaded = hexa::load_with(src, &[], ports);
    let Some(model) = loaded.model.clone().filter(|_| !loaded.has_errors()) else {
        let text = hexa::diag::render_human(&loaded.diagnostics, name, src, false);
        return Err(format!("`{name}` has errors; it cannot run:\n{text}").into());
    };
    let report = hexa::analyse(&model, &CheckOptions::default());
    if print {
        let all: Vec<_> = loaded
            .diagnostics
            .iter()
            .chain(&report.diagnostics)
            .cloned()
            .collect();
        print!("{}", hexa::diag::render_human(&all, name, src, false));
        for s in &report.searches {
            println!("{s}");
        }
    }
    Ok((model, report))
}

/// Keeps the plant's positions (where its state `S` is: `at`) and the modes entered.
struct Watch<S> {
    print: bool,
    model: Model,
    at: fn(&S) -> [f64; 2],
    path: Vec<[f64; 2]>,
    entered: Vec<String>,
}

impl<S> Observer<S> for Watch<S> {
    fn record(&mut self, r: &Record<'_, S>) {
        self.path.push((self.at)(r.plant));
    }

    fn event(&mut self, e: &Event) {
        let name = |b| self.model.behaviour_name(b).to_string();
        match e {
            Event::Transition(t) => {
                self.entered.push(name(t.to));
                if self.print {
                    println!("{:8.3} s  {}", t.t_s, self.model.edge_label(t.edge));
                }
            }
            Event::SlideStart {
                t_s,
                behaviours: [a, b],
                ..
            } => {
                let mode = format!("{}|{}", name(*a), name(*b));
                if self.print {
                    println!("{t_s:8.3} s  slides as {mode}");
                }
                self.entered.push(mode);
            }
            _ => {}
        }
    }
}

/// What a run did.
struct Ran {
    summary: Summary,
    /// The plant's positions, one per recorded step.
    path: Vec<[f64; 2]>,
    /// The modes in the order they were entered.
    entered: Vec<String>,
    /// What the checker said.
    report: CheckReport,
}

/// The drive from the origin, facing +X, to (1, 1).
fn drive_to_goal(print: bool) -> Result<Ran, Box<dyn std::error::Error>> {
    let ports = Arc::new(drive_ports());
    let (model, report) = check("goto", GOTO, &ports, print)?;
    let code = compile(&model, CompileOptions::default());
    let plant = DiffDrive {
        ports,
        track_m: 0.2,
        max_wheel_mps: 0.3,
        goal: [1.0, 1.0],
    };
    let start = Pose {
        x_m: 0.0,
        y_m: 0.0,
        theta_rad: 0.0,
    };
    let mut watch = Watch {
        print,
        model: model.clone(),
        at: |s: &Pose| [s.x_m, s.y_m],
        path: Vec::new(),
        entered: vec![model.behaviour_name(code.initial()).to_string()],
    };
    let options = Options {
        until_s: 60.0,
        ..Options::default()
    };
    let summary = Executor::new(&model, &code, &plant, start, options)?.run(&mut watch);
    Ok(Ran {
        summary,
        path: watch.path,
        entered: watch.entered,
        report,
    })
}

/// The mass from 3 m south of the post, patrolling it for 40 s, sliding where it chatters.
fn patrol_post(print: bool) -> Result<Ran, Box<dyn std::error::Error>> {
    let ports = Arc::new(mass_ports());
    let (model, report) = check("patrol", PATROL, &ports, print)?;
    let code = compile(&model, CompileOptions::default());
    let plant = Mass {
        ports,
        post: [0.0, 0.0],
    };
    let mut watch = Watch {
        print,
        model: model.clone(),
        at: |p: &[f64; 2]| *p,
        path: Vec::new(),
        entered: vec![model.behaviour_name(code.initial()).to_string()],
    };
    let options = Options {
        until_s: 40.0,
        chatter: ChatterOptions {
            slide: true,
            ..ChatterOptions::default()
        },
        ..Options::default()
    };
    let summary = Executor::new(&model, &code, &plant, [0.0, -3.0], options)?.run(&mut watch);
    Ok(Ran {
        summary,
        path: watch.path,
        entered: watch.entered,
        report,
    })
}

/// What the checker said and how the run ended, in words.
fn ending(model: &str, ran: &Ran) -> String {
    let open = ran
        .report
        .searches
        .iter()
        .filter(|s| !s.standing.is_decided());
    let end = match &ran.summary.end {
        End::AtRest(_) => "came to rest".to_string(),
        End::TimeLimit => "reached its time limit".to_string(),
        other => format!("{other:?}"),
    };
    let last = ran.path.last().copied().unwrap_or_default();
    format!(
        "{model}: {} findings, {} searches left open; the run {end} at t = {:.2} s after {} steps, at [{:.3}, {:.3}] m, by {}",
        ran.report.diagnostics.len(),
        open.count(),
        ran.summary.t_end_s,
        ran.summary.steps,
        last[0],
        last[1],
        ran.entered.join(" → ")
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("== the differential drive");
    let drive = drive_to_goal(true)?;
    println!("{}", ending("goto", &drive));
    println!("== the point mass");
    let patrol = patrol_post(true)?;
    println!("{}", ending("patrol", &patrol));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use hexa::diag::{Code, Standing};

    fn standings(report: &CheckReport, code: Code) -> Vec<Standing> {
        report
            .searches
            .iter()
            .filter(|s| s.code == code)
            .map(|s| s.standing)
            .collect()
    }

    /// The ids the plants read and write by are their tables' places.
    #[test]
    fn the_plants_ids_are_their_tables_places() {
        let t = drive_ports();
        for (id, name) in [
            (DRIVE_POSITION, "drive.position"),
            (DRIVE_HEADING, "drive.heading"),
            (DRIVE_GOAL, "drive.goal"),
            (DRIVE_WHEELS, "drive.wheels"),
        ] {
            assert_eq!(t.id(name), Some(id), "{name}");
        }
        let t = mass_ports();
        for (id, name) in [
            (MASS_POSITION, "mass.position"),
            (MASS_POST, "mass.post"),
            (MASS_VELOCITY, "mass.velocity"),
        ] {
            assert_eq!(t.id(name), Some(id), "{name}");
        }
    }

    /// The drive: no finding; the pair `turn` ⇄ `drive` proved not to chatter (its guards are
    /// 0.4 rad apart, whatever the pose's rate); the Zeno question of the cycle left open, and
    /// saying why (a run would hold the pose, whose motion the drive does not declare). It
    /// arrives.
    #[test]
    fn the_drive_is_checked_honestly_and_arrives() {
        let ran = drive_to_goal(false).unwrap();
        assert!(
            ran.report.diagnostics.is_empty(),
            "{:#?}",
            ran.report.diagnostics
        );
        assert_eq!(standings(&ran.report, Code::Chattering), [Standing::Proved]);
        let zeno: Vec<_> = ran
            .report
            .searches
            .iter()
            .filter(|s| s.code == Code::Zeno)
            .collect();
        assert!(
            zeno.iter().any(|s| s.standing == Standing::Undecided
                && s.subject
                    .contains("whose motion the differential drive does not declare")),
            "{zeno:#?}"
        );
        assert!(
            matches!(ran.summary.end, End::AtRest(_)),
            "{:?}",
            ran.summary.end
        );
        assert_eq!(ran.entered, ["turn", "drive", "arrived"]);
        let p = *ran.path.last().unwrap();
        assert!((p[0] - 1.0).hypot(p[1] - 1.0) < 0.05, "{p:?}");
    }

    /// The mass: the chattering on the circle witnessed (the integral of the velocity makes
    /// both flows push onto it) and confirmed by the checker's run; the executor slides along
    /// the circle, within 1 mm of it after the approach, at the tangent speed v = 0.5 m/s.
    #[test]
    fn the_mass_chatters_where_the_checker_says_and_slides_around_the_post() {
        let ran = patrol_post(false).unwrap();
        let chattering: Vec<_> = ran
            .report
            .diagnostics
            .iter()
            .filter(|d| d.code == Code::Chattering)
            .collect();
        assert_eq!(chattering.len(), 1, "{:#?}", ran.report.diagnostics);
        assert_eq!(chattering[0].standing, Some(Standing::Witnessed));
        assert!(
            matches!(
                &chattering[0].witnesses[0].run,
                Some(hexa::diag::finding::Confirmation::Run(r)) if r.confirmed
            ),
            "{:?}",
            chattering[0].witnesses[0].run
        );
        assert_eq!(ran.summary.end, End::TimeLimit);
        assert_eq!(ran.entered, ["inward", "inward|outward"]);
        assert_eq!(ran.summary.slides.len(), 1, "{:?}", ran.summary.slides);
        let start = ran.summary.slides[0].t_start_s;
        let on: Vec<[f64; 2]> = ran
            .path
            .iter()
            .enumerate()
            .filter(|(k, _)| *k as f64 * 0.01 > start + 0.01)
            .map(|(_, p)| *p)
            .collect();
        assert!(on.len() > 1000);
        for p in &on {
            assert!((p[0].hypot(p[1]) - 1.0).abs() < 1e-3, "{p:?}");
        }
        // Along the circle at v: the arc between two rows 1 s apart is 0.5 m.
        let (a, b) = (on[0], on[100]);
        let turned = (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1]);
        assert!((turned - 0.5).abs() < 1e-3, "{turned}");
    }
}
