//! Benchmarks of the robot backend: one full robot step (gait, six foot trajectories, six IKs and
//! joint rates, stability margin) against the six leg IKs alone, so the overhead around the
//! kinematics is visible. Run with `cargo bench --bench robot`.

use divan::{black_box, Bencher};
use hexa::robot::kinematics::ik_leg;
use hexa::robot::{Pose, Robot, RobotConfig, LEGS};

fn main() {
    divan::main();
}

/// A robot walking on a curve, a few cycles in, so that feet are in every phase.
fn walking(duty: f64) -> (Robot, hexa::robot::RobotState, f64, f64) {
    let robot = Robot::new(RobotConfig {
        duty_factor: duty,
        ..RobotConfig::default()
    })
    .unwrap();
    let (v, w) = (0.6 * robot.max_speed_mps(), 0.2 * robot.max_omega_radps());
    let mut s = robot.initial_state(Pose::default()).unwrap();
    for _ in 0..237 {
        s = robot.step(&s, 0.01, v, w).unwrap();
    }
    (robot, s, v, w)
}

/// One robot step of 10 ms, repeated along the walk (the state carries over).
#[divan::bench(args = [0.5, 2.0 / 3.0, 5.0 / 6.0])]
fn robot_step(bencher: Bencher, duty: f64) {
    let (robot, start, v, w) = walking(duty);
    let mut s = start;
    bencher.bench_local(|| {
        s = robot
            .step(black_box(&s), 0.01, black_box(v), black_box(w))
            .unwrap();
        if s.time_s > 1000.0 {
            s = start;
        }
    });
}

/// The six leg IKs of the same walk's feet, alone.
#[divan::bench]
fn six_iks(bencher: Bencher) {
    let (robot, s, _, _) = walking(0.5);
    let h = robot.body_height_m();
    let targets: [_; LEGS] =
        std::array::from_fn(|i| robot.leg(i).to_leg(&s.pose.to_body(&s.feet_global[i], h)));
    let limits = robot.config().joint_limits;
    bencher.bench_local(|| {
        let mut acc = 0.0;
        for (i, t) in black_box(&targets).iter().enumerate() {
            acc += ik_leg(&robot.leg(i).dims, &limits, t).unwrap()[1];
        }
        acc
    });
}
