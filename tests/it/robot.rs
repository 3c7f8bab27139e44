//! Tests of the hexapod kinematic backend (`hexa::robot`) and of `hexa leg` / `hexa gait`:
//! properties with explicit tolerances over bounded inputs, plus the CLI's outputs and exit codes.

use crate::cli::run as hexa;
use hexa::plot::gait_schedule_svg;
use hexa::robot::gait::SLOTS;
use hexa::robot::jacobian::{jacobian, jacobian_dot, joint_accelerations, joint_rates};
use hexa::robot::kinematics::{fk_leg, ik_leg};
use hexa::robot::trajectory::Quartic;
use hexa::robot::unicycle::{
    advance, reference_point, reference_velocity, support_foot_body, unicycle_from_reference,
};
use hexa::robot::*;
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

fn cfg() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        ..ProptestConfig::default()
    }
}

fn dims_strategy() -> impl Strategy<Value = LegDims> {
    (0.0..0.03f64, 0.03..0.15f64, 0.03..0.15f64).prop_map(|(l1_m, l2_m, l3_m)| LegDims {
        l1_m,
        l2_m,
        l3_m,
    })
}

fn robot_with(duty: f64) -> Robot {
    Robot::new(RobotConfig {
        duty_factor: duty,
        ..RobotConfig::default()
    })
    .unwrap()
}

proptest! {
    #![proptest_config(cfg())]

    /// FK∘IK is the identity within 1e-9 m over the reachable workspace (any l₁ ≥ 0, l₂, l₃).
    #[test]
    fn fk_of_ik_is_identity(dims in dims_strategy(), t in 0.01..0.99f64, elev in -1.5..1.5f64,
                            alpha in -3.0..3.0f64) {
        let (lo, hi) = ((dims.l2_m - dims.l3_m).abs(), dims.l2_m + dims.l3_m);
        let lp = lo + t * (hi - lo);
        // Knee-to-foot vector of length l′ at elevation `elev`, outside the coxa.
        let r = dims.l1_m + lp * elev.cos();
        prop_assume!(r > 1e-3);
        let foot = Vector3::new(r * alpha.sin(), r * alpha.cos(), lp * elev.sin());
        let q = ik_leg(&dims, &JointLimits::NONE, &foot).unwrap();
        prop_assert!((fk_leg(&dims, &q) - foot).norm() < 1e-9, "{:?}", fk_leg(&dims, &q) - foot);
    }

    /// IK∘FK is the identity within 1e-9 rad over joint space inside the default limits (on the
    /// knee-up branch the IK returns, with the foot off the hip axis: c > 1 mm).
    #[test]
    fn ik_of_fk_is_identity(dims in dims_strategy(), a in -1.3..1.3f64, b in -1.5..1.5f64,
                            g in 0.05..(PI - 0.05)) {
        let q = Vector3::new(a, b, g);
        prop_assume!(hexa::robot::kinematics::radial_reach_m(&dims, &q) > 1e-3);
        let back = ik_leg(&dims, &JointLimits::default(), &fk_leg(&dims, &q)).unwrap();
        prop_assert!((back - q).amax() < 1e-9, "{:?} vs {:?}", back, q);
    }

    /// The Jacobian derived from Eq. 2 matches central differences (relative error < 1e-6).
    #[test]
    fn jacobian_matches_central_differences(dims in dims_strategy(), a in -PI..PI, b in -PI..PI,
                                            g in -PI..PI) {
        let q = Vector3::new(a, b, g);
        let j = jacobian(&dims, &q);
        let h = 1e-6;
        let mut fd = nalgebra::Matrix3::zeros();
        for k in 0..3 {
            let mut dq = Vector3::zeros();
            dq[k] = h;
            fd.set_column(k, &((fk_leg(&dims, &(q + dq)) - fk_leg(&dims, &(q - dq))) / (2.0 * h)));
        }
        prop_assert!((j - fd).norm() / j.norm() < 1e-6, "{}", (j - fd).norm() / j.norm());
    }

    /// Eq. 11 (q̇ = J⁻¹Ẋ) and q̈ = J⁻¹(Ẍ − J̇q̇) match numerical derivatives of the IK along a smooth
    /// foot path (relative error < 1e-5 for rates, 1e-4 for accelerations).
    #[test]
    fn joint_rates_and_accelerations_match_numerical_derivatives(
        t in 0.0..2.0f64, ax in -0.03..0.03f64, az in -0.02..0.02f64, w in 0.5..4.0f64) {
        let dims = LegDims::TABLE_1;
        let limits = JointLimits::default();
        let path = |t: f64| Vector3::new(ax * (w * t).sin(), 0.05 + 0.01 * (w * t).cos(),
                                         -0.07 + az * (2.0 * w * t).sin());
        let vel = |t: f64| Vector3::new(ax * w * (w * t).cos(), -0.01 * w * (w * t).sin(),
                                        2.0 * az * w * (2.0 * w * t).cos());
        let acc = |t: f64| Vector3::new(-ax * w * w * (w * t).sin(), -0.01 * w * w * (w * t).cos(),
                                        -4.0 * az * w * w * (2.0 * w * t).sin());
        let q_at = |t: f64| ik_leg(&dims, &limits, &path(t)).unwrap();
        let h = 1e-5;
        let q = q_at(t);
        let qd = joint_rates(&dims, &q, &vel(t)).unwrap();
        let qd_fd = (q_at(t + h) - q_at(t - h)) / (2.0 * h);
        prop_assert!((qd - qd_fd).norm() <= 1e-5 * qd_fd.norm().max(1e-3), "{:?} {:?}", qd, qd_fd);
        let qdd = joint_accelerations(&dims, &q, &qd, &acc(t)).unwrap();
        let h2 = 1e-4;
        let qdd_fd = (q_at(t + h2) - 2.0 * q + q_at(t - h2)) / (h2 * h2);
        prop_assert!((qdd - qdd_fd).norm() <= 1e-4 * qdd_fd.norm().max(1e-2), "{:?} {:?}", qdd, qdd_fd);
        // J̇ itself against a central difference of J along q(t).
        let jd_fd = (jacobian(&dims, &q_at(t + h)) - jacobian(&dims, &q_at(t - h))) / (2.0 * h);
        let jd = jacobian_dot(&dims, &q, &qd);
        prop_assert!((jd - jd_fd).norm() <= 1e-5 * jd_fd.norm().max(1e-3));
    }

    /// The quartic of Eq. 23 meets its five conditions (1e-12 m, 1e-11 m/s).
    #[test]
    fn swing_quartic_meets_its_five_conditions(
        p0 in prop::array::uniform3(-1.0..1.0f64), v0 in prop::array::uniform3(-1.0..1.0f64),
        pm in prop::array::uniform3(-1.0..1.0f64), p1 in prop::array::uniform3(-1.0..1.0f64),
        v1 in prop::array::uniform3(-1.0..1.0f64), dur in 0.05..2.0f64) {
        let [p0, v0, pm, p1, v1] = [p0, v0, pm, p1, v1].map(Vector3::from);
        let q = Quartic::through(p0, v0, pm, p1, v1, dur);
        prop_assert!((q.position(0.0) - p0).norm() < 1e-12);
        prop_assert!((q.position(dur / 2.0) - pm).norm() < 1e-12);
        prop_assert!((q.position(dur) - p1).norm() < 1e-12);
        prop_assert!((q.velocity(0.0) - v0).norm() < 1e-11);
        prop_assert!((q.velocity(dur) - v1).norm() < 1e-11);
        // The velocity is the derivative of the position (central difference, 1e-6 m/s).
        let t = dur * 0.3;
        let h = 1e-6 * dur;
        let fd = (q.position(t + h) - q.position(t - h)) / (2.0 * h);
        prop_assert!((q.velocity(t) - fd).norm() < 1e-6);
    }

    /// The unicycle transform (Eq. 26) and its corrected inverse (Eq. 27) round-trip, for either
    /// sign of L (relative 1e-12).
    #[test]
    fn unicycle_round_trips(theta in -10.0..10.0f64, l in prop_oneof![-0.5..-0.01f64, 0.01..0.5f64],
                            v in -0.1..0.1f64, w in -2.0..2.0f64,
                            dref in prop::array::uniform2(-0.1..0.1f64)) {
        let d = reference_velocity(theta, l, v, w);
        let (v2, w2) = unicycle_from_reference(theta, l, d);
        prop_assert!((v2 - v).abs() < 1e-12 && (w2 - w).abs() < 1e-12 * (1.0 + 1.0 / l.abs()));
        let dref = Vector2::from(dref);
        let (v3, w3) = unicycle_from_reference(theta, l, dref);
        prop_assert!((reference_velocity(theta, l, v3, w3) - dref).norm() < 1e-12);
    }

    /// Stance feet stay put in the global frame (drift < 1e-9 m over a full stance), and in the body
    /// frame they move as Eq. 21 says; for random v, ω within the limits and every preset.
    #[test]
    fn stance_feet_do_not_move(preset in 0usize..3, vs in -1.0..1.0f64, ws in -1.0..1.0f64,
                               theta in -3.0..3.0f64) {
        let duty = [0.5, 2.0 / 3.0, 5.0 / 6.0][preset];
        let robot = robot_with(duty);
        let cmd = robot.limit(vs * robot.max_speed_mps(), ws * robot.max_omega_radps());
        let dt = 0.01;
        let mut s = robot.initial_state(Pose::new(0.3, -0.2, theta)).unwrap();
        let mut since = s.feet_global;
        let mut was = s.contacts;
        let h = robot.body_height_m();
        for _ in 0..(1.2 / dt) as usize {
            let n = robot.step(&s, dt, cmd.v_mps, cmd.omega_radps).unwrap();
            for i in 0..LEGS {
                if n.contacts[i] && !was[i] {
                    since[i] = n.feet_global[i];
                }
                if n.contacts[i] && was[i] {
                    prop_assert!((n.feet_global[i] - since[i]).norm() < 1e-9);
                    prop_assert!(n.feet_global[i].z.abs() < 1e-12);
                    let want = support_foot_body(&s.pose.to_body(&s.feet_global[i], h),
                                                 n.v_mps, n.omega_radps, dt);
                    let got = n.pose.to_body(&n.feet_global[i], h);
                    prop_assert!((got - Vector3::new(want.x, want.y, got.z)).norm() < 1e-12);
                }
            }
            was = n.contacts;
            s = n;
        }
    }
}

#[test]
fn every_slot_of_the_presets_has_6_eta_legs_in_support() {
    for preset in [GaitPreset::Tripod, GaitPreset::Diagonal, GaitPreset::Wave] {
        let gait = Gait::preset(preset);
        let want = (6.0 * preset.duty()).round() as usize;
        for (slot, row) in gait.schedule().iter().enumerate() {
            assert_eq!(
                row.iter().filter(|&&c| c).count(),
                want,
                "{preset:?} slot {slot}"
            );
            // Not only at the slot's middle: anywhere strictly inside it.
            for k in 1..10 {
                let t = (slot as f64 + k as f64 / 10.0) / SLOTS as f64;
                let n = (0..LEGS)
                    .filter(|&i| gait.phase(i, t, 1.0).is_support())
                    .count();
                assert_eq!(n, want, "{preset:?} t = {t}");
            }
        }
        // Each leg is in support for 12η slots.
        for leg in 0..LEGS {
            let n = gait.schedule().iter().filter(|row| row[leg]).count();
            assert_eq!(n, (12.0 * preset.duty()).round() as usize);
        }
    }
    // Between presets, each leg's support still lasts η of the cycle.
    let gait = Gait::new(0.6).unwrap();
    let n = (0..10_000)
        .filter(|k| gait.phase(2, *k as f64 / 10_000.0, 1.0).is_support())
        .count();
    assert!((n as f64 / 10_000.0 - 0.6).abs() < 2e-4);
}

#[test]
fn tripods_and_diagonal_pairs_leave_the_cog_inside() {
    // Standing at home, the support set of every slot of every preset has a positive margin.
    for preset in [GaitPreset::Tripod, GaitPreset::Diagonal, GaitPreset::Wave] {
        let robot = robot_with(preset.duty());
        for row in robot.gait().schedule() {
            let feet: Vec<Vector2<f64>> = (0..LEGS)
                .filter(|&i| row[i])
                .map(|i| robot.leg(i).home_body.xy())
                .collect();
            let m = hexa::robot::stability::stability_margin(Vector2::zeros(), &feet);
            assert!(m > 0.01, "{preset:?}: margin {m} m");
        }
    }
    // Any duty factor in the stable range: at every time the feet down keep the CoG inside.
    for e in 0..=40 {
        let duty = 0.5 + e as f64 / 40.0 * (1.0 / 3.0);
        let robot = robot_with(duty);
        for k in 0..480 {
            let t = k as f64 / 480.0;
            let feet: Vec<Vector2<f64>> = (0..LEGS)
                .filter(|&i| robot.gait().phase(i, t, 1.0).is_support())
                .map(|i| robot.leg(i).home_body.xy())
                .collect();
            let m = hexa::robot::stability::stability_margin(Vector2::zeros(), &feet);
            assert!(m > 0.01, "duty {duty}, t = {t}: margin {m} m");
        }
    }
}

#[test]
fn out_of_range_duty_factor_is_an_error_naming_the_range() {
    let e = Robot::new(RobotConfig {
        duty_factor: 0.4,
        ..RobotConfig::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("1/2 <= eta <= 5/6"), "{e}");
}

#[test]
fn reference_point_follows_its_commanded_velocity() {
    for l in [0.1, -0.1] {
        let robot = Robot::new(RobotConfig {
            reference_offset_m: l,
            duty_factor: 2.0 / 3.0,
            ..RobotConfig::default()
        })
        .unwrap();
        let dref = Vector2::new(0.012, -0.009); // 0.015 m/s, within the limits
        let dt = 0.01;
        let mut s = robot.initial_state(Pose::new(0.0, 0.0, 0.4)).unwrap();
        let start = robot.reference_point(&s);
        for k in 1..=600 {
            let cmd = robot.command_from_reference(s.pose.theta_rad, dref);
            assert!(!cmd.limited);
            s = robot.step(&s, dt, cmd.v_mps, cmd.omega_radps).unwrap();
            let t = k as f64 * dt;
            let want = start + dref * t;
            // Within a step (v, ω) are held while the heading turns, so the reference velocity turns
            // by up to ω dt: at most |dX̃| |ω| dt / 2 of drift per unit time, |ω| ≤ |dX̃| / |L|.
            let bound = 0.5 * dref.norm() * (dref.norm() / l.abs()) * dt * t + 1e-12;
            assert!(
                (robot.reference_point(&s) - want).norm() < bound,
                "L = {l}, t = {}: {}",
                s.time_s,
                (robot.reference_point(&s) - want).norm()
            );
        }
        assert!((reference_point(&s.pose, l) - robot.reference_point(&s)).norm() == 0.0);
    }
}

#[test]
fn stances_are_centred_on_home_and_the_walk_is_stable() {
    for duty in [0.5, 2.0 / 3.0, 5.0 / 6.0] {
        let robot = robot_with(duty);
        for (v, w) in [
            (0.8 * robot.max_speed_mps(), 0.0),
            (0.4 * robot.max_speed_mps(), 0.4 * robot.max_omega_radps()),
            (0.0, -0.8 * robot.max_omega_radps()),
        ] {
            let dt = 1.0 / 240.0; // a twelfth of the cycle is 20 steps
            let mut s = robot.initial_state(Pose::new(0.2, 0.1, -0.3)).unwrap();
            let start = s.pose;
            let h = robot.body_height_m();
            let mut centred = 0;
            while s.time_s < 3.0 {
                s = robot.step(&s, dt, v, w).unwrap();
                assert!(s.stability_margin_m > 0.0, "t = {}", s.time_s);
                assert!(!s.limits.command);
                if s.time_s < 1.0 {
                    continue;
                }
                for i in 0..LEGS {
                    if let LegPhase::Support { progress } =
                        robot.gait().phase(i, s.time_s, robot.cycle_time_s())
                    {
                        // Mid-stance (steps land on it: every stance starts and ends on a slot edge).
                        if (progress - 0.5).abs() < 1e-6 {
                            let off = s.pose.to_body(&s.feet_global[i], h) - robot.leg(i).home_body;
                            assert!(off.norm() < 1e-9, "leg {}: {off:?}", i + 1);
                            centred += 1;
                        }
                    }
                }
            }
            assert!(centred >= 12, "{centred}");
            // It went where it was told: the arc of (v, ω) from the start.
            let want = advance(&start, v, w, s.time_s);
            assert!((s.pose.position() - want.position()).norm() < 1e-9);
            assert!((s.pose.theta_rad - want.theta_rad).abs() < 1e-9);
        }
    }
}

#[test]
fn joint_rates_of_the_stepper_match_differences_of_its_angles() {
    let robot = robot_with(2.0 / 3.0);
    let (v, w) = (0.7 * robot.max_speed_mps(), 0.3 * robot.max_omega_radps());
    let cmd = robot.limit(v, w);
    let dt = 1e-4;
    let mut states = vec![robot.initial_state(Pose::new(0.0, 0.0, 0.2)).unwrap()];
    while states.last().unwrap().time_s < 2.0 {
        let s = states.last().unwrap();
        states.push(robot.step(s, dt, cmd.v_mps, cmd.omega_radps).unwrap());
    }
    let mut checked = 0;
    // From k = 2: the first step changes the command from standing still, moving swing targets.
    for k in 2..states.len() - 1 {
        let (a, b, c) = (&states[k - 1], &states[k], &states[k + 1]);
        for i in 0..LEGS {
            // Skip the steps around a phase change (the rate jumps there).
            if a.contacts[i] != b.contacts[i] || b.contacts[i] != c.contacts[i] {
                continue;
            }
            let fd = (c.joints_rad()[i] - a.joints_rad()[i]) / (2.0 * dt);
            let err = (b.joint_rates_radps[i] - fd).norm();
            // Central differences err by h² q‴ / 6: a few 1e-6 rad/s at the swing's ends.
            assert!(
                err < 1e-5 * fd.norm() + 1e-5,
                "leg {} t {}: {err}",
                i + 1,
                b.time_s
            );
            checked += 1;
        }
    }
    assert!(checked > 100_000);
}

#[test]
fn changing_commands_stay_in_the_workspace() {
    // The limiter's stride bound (2/3 of the workspace radius) keeps every foot reachable even when
    // the command jumps between extremes, reversals included.
    for duty in [0.5, 2.0 / 3.0, 0.75, 5.0 / 6.0] {
        let robot = robot_with(duty);
        let mut s = robot.initial_state(Pose::default()).unwrap();
        let commands = [
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (1.0, 1.0),
            (-1.0, -1.0),
        ];
        let mut k = 0usize;
        while s.time_s < 12.0 {
            let (a, b) = commands[(k / 37) % commands.len()];
            let (v, w) = (
                a * robot.max_speed_mps() * 2.0,
                b * robot.max_omega_radps() * 2.0,
            );
            s = robot
                .step(&s, 0.01, v, w)
                .unwrap_or_else(|e| panic!("duty {duty}: {e}"));
            assert!(s.limits.command);
            assert!(s.joints_rad().iter().flatten().all(|q| q.is_finite()));
            k += 1;
        }
    }
}

#[test]
fn limiter_bounds_the_stride_and_keeps_the_curvature() {
    let robot = Robot::table_1();
    let l = robot.limit(1.0, 2.0);
    assert!(l.limited);
    assert!((l.omega_radps / l.v_mps - 2.0).abs() < 1e-12);
    let inside = robot.limit(0.5 * robot.max_speed_mps(), 0.0);
    assert!(!inside.limited && inside.v_mps == 0.5 * robot.max_speed_mps());
    let at = robot.limit(10.0, 0.0);
    assert!((at.v_mps * robot.support_time_s() - robot.stride_max_m()).abs() < 1e-12);
    let nan = robot.limit(f64::NAN, 0.0);
    assert!(nan.limited && nan.v_mps == 0.0);
    // Table 1 with a tripod at T = 1 s: a few cm/s, as the paper's v₀ = 0.05 m/s.
    assert!(
        robot.max_speed_mps() > 0.04 && robot.max_speed_mps() < 0.1,
        "{}",
        robot.max_speed_mps()
    );
}

#[test]
fn bad_inputs_are_errors_not_nans() {
    let robot = Robot::table_1();
    let s = robot.initial_state(Pose::default()).unwrap();
    assert!(matches!(
        robot.step(&s, 0.01, f64::NAN, 0.0),
        Err(RobotError::NonFinite { .. })
    ));
    assert!(matches!(
        robot.step(&s, 1.0, 0.0, 0.0),
        Err(RobotError::BadStep { .. })
    ));
    assert!(matches!(
        robot.step(&s, 0.0, 0.0, 0.0),
        Err(RobotError::BadStep { .. })
    ));
    let far = Vector3::new(0.0, 0.3, -0.07);
    let e = ik_leg(&LegDims::TABLE_1, &JointLimits::default(), &far).unwrap_err();
    assert!(matches!(e.reason, IkFailure::OutOfReach { .. }));
    let past = Vector3::new(0.08, 0.01, -0.07); // α ≈ 1.45 rad > 1.3
    let e = ik_leg(&LegDims::TABLE_1, &JointLimits::default(), &past).unwrap_err();
    assert!(
        matches!(
            e.reason,
            IkFailure::JointLimit {
                joint: Joint::Alpha,
                ..
            }
        ),
        "{e}"
    );
    // A stance that cannot be reached names the leg: a robot whose home is at the edge.
    let bad = Robot::new(RobotConfig {
        step_height_m: 0.2,
        ..RobotConfig::default()
    })
    .unwrap_err();
    assert!(bad.to_string().contains("leg 1"), "{bad}");
}

#[test]
fn geometry_deserialises_with_defaults_and_overrides() {
    let g: Geometry = toml::from_str("l2_m = 0.06\n[[legs]]\nleg = 2\nh_m = 0.08\n").unwrap();
    assert_eq!(g.l2_m, 0.06);
    assert_eq!(g.a_m, 0.06);
    g.validate().unwrap();
    let robot = Robot::new(RobotConfig {
        geometry: g,
        ..RobotConfig::default()
    })
    .unwrap();
    assert!((robot.leg(1).home_leg.z + 0.08).abs() < 1e-15);
    assert!((robot.leg(1).home_body.z + 0.07).abs() < 1e-15);
    let bad: Result<Geometry, _> = toml::from_str("l4_m = 0.1\n");
    assert!(bad.is_err());
}

#[test]
fn advance_is_exact_over_a_split_step() {
    let p = Pose::new(0.0, 0.0, 0.5);
    let once = advance(&p, 0.04, 0.3, 0.2);
    let twice = advance(&advance(&p, 0.04, 0.3, 0.1), 0.04, 0.3, 0.1);
    assert!((once.position() - twice.position()).norm() < 1e-15);
}

#[test]
fn cli_leg_fk_ik_round_trip_in_json() {
    let (code, out, _) = hexa(&["leg", "ik", "--foot", "0.02,0.06,-0.07", "--json"]);
    assert_eq!(code, 0, "{out}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let q: Vec<f64> = ["alpha_rad", "beta_rad", "gamma_rad"]
        .iter()
        .map(|k| v[k].as_f64().unwrap())
        .collect();
    let angles = format!("{},{},{}", q[0], q[1], q[2]);
    let (code, out, _) = hexa(&["leg", "fk", "--angles", &angles, "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let foot: Vec<f64> = ["x_m", "y_m", "z_m"]
        .iter()
        .map(|k| v[k].as_f64().unwrap())
        .collect();
    assert!((foot[0] - 0.02).abs() < 1e-9 && (foot[1] - 0.06).abs() < 1e-9);
    assert!((foot[2] + 0.07).abs() < 1e-9);
}

#[test]
fn cli_unreachable_target_exits_1_with_the_reason() {
    let (code, _, err) = hexa(&["leg", "ik", "--foot", "0,0.3,-0.07"]);
    assert_eq!(code, 1);
    assert!(err.contains("out of reach"), "{err}");
    let (code, _, _) = hexa(&["leg", "ik", "--foot", "0,0.3"]);
    assert_eq!(code, 2);
}

#[test]
fn cli_leg_fk_in_the_body_frame_and_jacobian() {
    let (code, out, _) = hexa(&["leg", "fk", "--angles", "0,0.6,2.1", "--leg", "2", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["frame"], "body");
    let x = v["x_m"].as_f64().unwrap();
    assert!(x > 0.03, "leg 2 is on the right: {x}"); // hip at +a/2
    let (code, out, _) = hexa(&["leg", "jacobian", "--angles", "0.1,0.6,2.1", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let j = jacobian(&LegDims::TABLE_1, &Vector3::new(0.1, 0.6, 2.1));
    assert!((v["jacobian"][2][1].as_f64().unwrap() - j[(2, 1)]).abs() < 1e-12);
}

#[test]
fn the_gait_schedule_svg_has_a_cell_per_leg_and_slot() {
    let svg = gait_schedule_svg(&Gait::preset(GaitPreset::Wave));
    assert_eq!(svg.matches("<rect x=").count(), 6 * SLOTS);
    assert_eq!(svg.matches("fill=\"black\"").count(), 5 * SLOTS);
}

#[test]
fn cli_gait_prints_fig_4_and_writes_svg() {
    let (code, out, _) = hexa(&["gait", "wave"]);
    assert_eq!(code, 0);
    assert!(
        out.lines()
            .any(|l| l.starts_with("sup") && l.matches('5').count() == 12),
        "{out}"
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tripod.svg");
    let (code, _, _) = hexa(&["gait", "tripod", "--svg", file.to_str().unwrap()]);
    assert_eq!(code, 0);
    let svg = std::fs::read_to_string(crate::at(&file)).unwrap();
    assert_eq!(svg, gait_schedule_svg(&Gait::preset(GaitPreset::Tripod)));
    let (code, _, err) = hexa(&["gait", "diagonal", "--duty", "0.9"]);
    assert_eq!(code, 2, "{err}");
}
