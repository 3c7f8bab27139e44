//! `hexa leg fk|ik|jacobian`: one leg's forward and inverse kinematics and Jacobian, in the leg frame
//! of Eq. 2, or in the body frame with `--leg N`. Lengths default to Table 1.

use super::{eoutln, out, outln, Exit};
use clap::{Args, Subcommand};
use hexa_robot::jacobian::{jacobian, jacobian_det, singularity_distance, SingularityDistance};
use hexa_robot::kinematics::{fk_leg, ik_leg};
use hexa_robot::{Geometry, JointLimits, LegDims, LegModel};
use nalgebra::Vector3;
use serde::Serialize;

/// Forward and inverse kinematics and the Jacobian of one leg.
#[derive(Args)]
#[command(
    after_help = "Frames: the leg frame of Eq. 2 (origin at the hip, y outward, z up), or with --leg N\nthe body frame (origin at the CoG, y forward, x right). Legs: 1 front-left, 2 front-right,\n3 middle-right, 4 middle-left, 5 rear-left, 6 rear-right.\n\nExample:\n  hexa leg fk --angles 0,0.63,2.11\n  hexa leg ik --foot 0,0.05,-0.07 --lengths 0,0.05,0.1 --json\n  hexa leg jacobian --angles 0.1,0.6,2.1"
)]
pub struct LegArgs {
    #[command(subcommand)]
    command: LegCommand,
}

/// Options shared by the leg subcommands.
#[derive(Args)]
struct Common {
    /// Link lengths l1,l2,l3 in m (default Table 1: 0,0.05,0.1).
    #[arg(long, value_name = "L1,L2,L3", value_parser = triple, allow_hyphen_values = true)]
    lengths: Option<[f64; 3]>,
    /// Work in the body frame of leg N (1-6) instead of the leg frame.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(1..=6),
          allow_negative_numbers = true)]
    leg: Option<u8>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum LegCommand {
    /// The foot position (m) from the joint angles (rad), Eq. 2.
    #[command(
        after_help = "Example:\n  hexa leg fk --angles 0,0.63,2.11\n  hexa leg fk --angles 0.2,0.5,2 --leg 3 --json"
    )]
    Fk {
        /// Joint angles alpha,beta,gamma in rad.
        #[arg(long, value_name = "A,B,G", value_parser = triple, allow_hyphen_values = true)]
        angles: [f64; 3],
        #[command(flatten)]
        common: Common,
    },
    /// The joint angles (rad) that put the foot at a point (m), Eq. 3-10; exits 1 if unreachable.
    #[command(
        after_help = "Example:\n  hexa leg ik --foot 0,0.05,-0.07\n  hexa leg ik --foot 0.08,0.1,-0.07 --leg 2 --json"
    )]
    Ik {
        /// Foot position x,y,z in m.
        #[arg(long, value_name = "X,Y,Z", value_parser = triple, allow_hyphen_values = true)]
        foot: [f64; 3],
        /// Ignore the joint limits (reach only).
        #[arg(long)]
        no_limits: bool,
        #[command(flatten)]
        common: Common,
    },
    /// The Jacobian dX/dq (m/rad) of Eq. 2 at the joint angles, with its determinant.
    #[command(after_help = "Example:\n  hexa leg jacobian --angles 0.1,0.6,2.1 --json")]
    Jacobian {
        /// Joint angles alpha,beta,gamma in rad.
        #[arg(long, value_name = "A,B,G", value_parser = triple, allow_hyphen_values = true)]
        angles: [f64; 3],
        #[command(flatten)]
        common: Common,
    },
}

/// `hexa leg fk --json`: the foot, m, in the leg frame (`leg` null) or the body frame of a leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FootJson {
    pub frame: &'static str,
    pub leg: Option<u8>,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

/// `hexa leg ik --json`: the joint angles, rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AnglesJson {
    pub frame: &'static str,
    pub leg: Option<u8>,
    pub alpha_rad: f64,
    pub beta_rad: f64,
    pub gamma_rad: f64,
}

/// `hexa leg jacobian --json`: dX/dq by rows, m/rad, its determinant and the distance to the
/// singularities of Eq. 13.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JacobianJson {
    pub frame: &'static str,
    pub leg: Option<u8>,
    pub jacobian: Vec<[f64; 3]>,
    pub det: f64,
    pub singularity: SingularityDistance,
}

/// Parses "a,b,c" into three finite numbers.
fn triple(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected three comma-separated numbers, got {s:?}"));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p.trim().parse::<f64>().map_err(|e| format!("{p:?}: {e}"))?;
        if !o.is_finite() {
            return Err(format!("{p:?} is not finite"));
        }
    }
    Ok(out)
}

/// The lengths and, with `--leg`, the resolved leg of Table 1 with those lengths.
fn setup(common: &Common) -> anyhow::Result<(LegDims, Option<LegModel>)> {
    let t = LegDims::TABLE_1;
    let [l1_m, l2_m, l3_m] = common.lengths.unwrap_or([t.l1_m, t.l2_m, t.l3_m]);
    let geometry = Geometry {
        l1_m,
        l2_m,
        l3_m,
        ..Geometry::TABLE_1
    };
    // Validates the lengths (and, for the body frame, resolves the hips).
    let legs = geometry.validate_with(&JointLimits::NONE)?;
    let dims = LegDims { l1_m, l2_m, l3_m };
    Ok((dims, common.leg.map(|n| legs[n as usize - 1])))
}

fn frame(leg: &Option<LegModel>) -> &'static str {
    if leg.is_some() {
        "body"
    } else {
        "leg"
    }
}

/// Runs `hexa leg`.
pub fn run(args: LegArgs) -> anyhow::Result<Exit> {
    match args.command {
        LegCommand::Fk { angles, common } => {
            let (dims, leg) = setup(&common)?;
            let foot_leg = fk_leg(&dims, &Vector3::from(angles));
            let foot = leg.map_or(foot_leg, |l| l.to_body(&foot_leg));
            if common.json {
                let v = FootJson {
                    frame: frame(&leg),
                    leg: common.leg,
                    x_m: foot.x,
                    y_m: foot.y,
                    z_m: foot.z,
                };
                out!("{}", hexa_diag::json::line(&v))?;
            } else {
                outln!(
                    "foot ({} frame{}): x = {:.9} m, y = {:.9} m, z = {:.9} m",
                    frame(&leg),
                    common.leg.map(|n| format!(", leg {n}")).unwrap_or_default(),
                    foot.x,
                    foot.y,
                    foot.z
                )?;
            }
            Ok(Exit::Clean)
        }
        LegCommand::Ik {
            foot,
            no_limits,
            common,
        } => {
            let (dims, leg) = setup(&common)?;
            let foot = Vector3::from(foot);
            let foot_leg = leg.map_or(foot, |l| l.to_leg(&foot));
            let limits = if no_limits {
                JointLimits::NONE
            } else {
                JointLimits::default()
            };
            match ik_leg(&dims, &limits, &foot_leg) {
                Ok(q) => {
                    if common.json {
                        let v = AnglesJson {
                            frame: frame(&leg),
                            leg: common.leg,
                            alpha_rad: q[0],
                            beta_rad: q[1],
                            gamma_rad: q[2],
                        };
                        out!("{}", hexa_diag::json::line(&v))?;
                    } else {
                        outln!(
                            "alpha = {:.9} rad, beta = {:.9} rad, gamma = {:.9} rad",
                            q[0],
                            q[1],
                            q[2]
                        )?;
                    }
                    Ok(Exit::Clean)
                }
                Err(mut e) => {
                    e.leg = common.leg.map(usize::from);
                    eoutln!("unreachable: {e}")?;
                    Ok(Exit::Findings)
                }
            }
        }
        LegCommand::Jacobian { angles, common } => {
            let (dims, leg) = setup(&common)?;
            let q = Vector3::from(angles);
            let j_leg = jacobian(&dims, &q);
            // In the body frame the Jacobian is rotated with the leg frame.
            let j = leg.map_or(j_leg, |l| l.body_from_leg * j_leg);
            let det = jacobian_det(&dims, &q);
            let sing = singularity_distance(&dims, &q);
            if common.json {
                let rows: Vec<[f64; 3]> =
                    (0..3).map(|r| [j[(r, 0)], j[(r, 1)], j[(r, 2)]]).collect();
                let v = JacobianJson {
                    frame: frame(&leg),
                    leg: common.leg,
                    jacobian: rows,
                    det,
                    singularity: sing,
                };
                out!("{}", hexa_diag::json::line(&v))?;
            } else {
                outln!("J = dX/dq ({} frame), m/rad:", frame(&leg))?;
                for r in 0..3 {
                    outln!(
                        "  [{:>13.9} {:>13.9} {:>13.9}]",
                        j[(r, 0)],
                        j[(r, 1)],
                        j[(r, 2)]
                    )?;
                }
                outln!(
                    "det J = {det:.6e}; distance to singularity: |sin gamma| = {:.6}, radial = {:.6} m",
                    sing.sin_gamma, sing.radial_m
                )?;
            }
            Ok(Exit::Clean)
        }
    }
}
