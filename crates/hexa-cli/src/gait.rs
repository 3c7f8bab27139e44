//! `hexa gait tripod|diagonal|wave`: the 12-slot schedule of Fig. 4 as a table, and as an SVG file.

use super::{eoutln, out, outln, AfterWork, Exit};
use clap::Args;
use hexa_robot::gait::schedule_table;
use hexa_robot::{Gait, GaitPreset, Robot, RobotConfig};
use hexa_sim::plot::gait_schedule_svg;
use std::path::PathBuf;

/// The gait schedule of Fig. 4.
#[derive(Args)]
#[command(
    after_help = "Example:\n  hexa gait tripod\n  hexa gait wave --svg wave.svg\n  hexa gait diagonal --duty 0.75"
)]
pub struct GaitArgs {
    /// The gait preset.
    #[arg(value_parser = preset())]
    gait: GaitPreset,
    /// Duty factor eta, 1/2 <= eta <= 5/6, instead of the preset's.
    #[arg(long, value_name = "ETA", allow_negative_numbers = true)]
    duty: Option<f64>,
    /// Also write the schedule as an SVG diagram to FILE.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// A preset by name, with its duty factor in the help.
fn preset() -> impl clap::builder::TypedValueParser<Value = GaitPreset> {
    let names = GaitPreset::ALL.map(|p| {
        clap::builder::PossibleValue::new(p.name()).help(format!("eta = {:.4}", p.duty()))
    });
    clap::builder::TypedValueParser::map(
        clap::builder::PossibleValuesParser::new(names),
        |name: String| GaitPreset::from_name(&name).unwrap_or(GaitPreset::Tripod),
    )
}

/// Runs `hexa gait`.
pub fn run(args: GaitArgs) -> anyhow::Result<Exit> {
    let preset = args.gait;
    let duty = args.duty.unwrap_or(preset.duty());
    let gait = Gait::new(duty)?;
    out!("{}", schedule_table(&gait))?;
    // What this gait allows the robot of Table 1 (T = 1 s), as `Robot::limit` enforces it.
    let robot = Robot::new(RobotConfig {
        duty_factor: duty,
        ..RobotConfig::default()
    })?;
    outln!(
        "Table 1, T = {} s: workspace radius {:.4} m, stride <= {:.4} m, v <= {:.4} m/s, omega <= {:.4} rad/s",
        robot.cycle_time_s(),
        robot.workspace_radius_m(),
        robot.stride_max_m(),
        robot.max_speed_mps(),
        robot.max_omega_radps()
    )?;
    // The table is printed: an SVG that cannot be written is an error after the work.
    if let Some(path) = args.svg {
        super::output::write_whole(&path, gait_schedule_svg(&gait).as_bytes(), false)
            .map_err(|e| AfterWork::wrap(e, "the schedule is printed; no SVG was written"))?;
        eoutln!("wrote {}", path.display()).map_err(|e| {
            let kept = format!("the schedule is printed and `{}` written", path.display());
            AfterWork::wrap(e.into(), kept)
        })?;
    }
    Ok(Exit::Clean)
}
