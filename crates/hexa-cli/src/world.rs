//! `hexa world`: writes a generated world (`hexa_sim::world::generate`) or a Moving AI benchmark
//! problem (`hexa_sim::world::movingai`) as a scenario file, which `hexa run --scenario` reads.

use super::input::{Kind, MOVINGAI};
use super::{outln, AfterWork, Exit};
use anyhow::{anyhow, bail};
use clap::{Args, ValueEnum};
use hexa_sim::world::generate;
use hexa_sim::world::scenario::Scenario;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WorldKind {
    /// Rooms joined by doors.
    Rooms,
    /// Random point obstacles and short walls.
    Clutter,
    /// A perfect maze.
    Maze,
}

impl From<WorldKind> for generate::Kind {
    fn from(k: WorldKind) -> generate::Kind {
        match k {
            WorldKind::Rooms => generate::Kind::Rooms,
            WorldKind::Clutter => generate::Kind::Clutter,
            WorldKind::Maze => generate::Kind::Maze,
        }
    }
}

/// Write a world as a scenario file: generated (rooms, clutter, maze), or a problem of a Moving
/// AI benchmark map.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  hexa world --kind maze --seed 3 -o maze3.toml\n  hexa world --kind rooms --seed 1 --size 8 -o rooms1.toml\n  hexa world --import arena.map --scen arena.scen --row 4 --cell 0.25 -o arena4.toml\n  hexa run automata/navigation.ha --scenario maze3.toml\n\nThe same kind, seed and size give the same file. Start and goal are reachable (checked on the occupancy grid with the default clearance); the time limit is 60 s plus fifty times the time the optimal length takes at 0.05 m/s (docs/studies.md, \"The time limit\")."
)]
pub struct WorldArgs {
    /// The kind of world to generate.
    #[arg(
        long,
        value_enum,
        required_unless_present = "import",
        conflicts_with = "import"
    )]
    pub kind: Option<WorldKind>,
    /// The generator's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The side of the square world, m (default: rooms 6, clutter 4, maze 4).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub size: Option<f64>,
    /// A Moving AI `.map` file to import.
    #[arg(long, value_name = "FILE.map", requires = "scen")]
    pub import: Option<PathBuf>,
    /// The `.scen` file whose problem gives the start and the goal.
    #[arg(long, value_name = "FILE.scen", requires = "import")]
    pub scen: Option<PathBuf>,
    /// Which problem of the `.scen` file (0-based, the file's order).
    #[arg(long, default_value_t = 0)]
    pub row: usize,
    /// The side of a map cell, m.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.25,
        allow_negative_numbers = true
    )]
    pub cell: f64,
    /// The point spacing of the imported walls, m (default: a fifth of the cell, at most 0.05).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub spacing: Option<f64>,
    /// The scenario file to write (default, and `-`: stdout).
    #[arg(short = 'o', long = "out", value_name = "FILE.toml")]
    pub out: Option<PathBuf>,
}

/// Reads a text file of the kind `kind` (a Moving AI file, a study file), naming it in errors.
pub fn read(path: &Path, kind: &Kind) -> anyhow::Result<String> {
    super::input::read_text(path, kind).map_err(|e| anyhow!("{e}"))
}

/// A positive, finite length option.
fn positive(flag: &str, v: f64) -> anyhow::Result<f64> {
    Ok(hexa::studies::positive(flag, v)?)
}

use hexa::studies::default_spacing;

/// The world of problem `row` of a `.scen` file on its map, with its published optimal length
/// (m), both files read here (`hexa::studies::import`).
fn import(
    map_path: &Path,
    scen_path: &Path,
    row: usize,
    cell_m: f64,
    spacing: (f64, &str),
) -> anyhow::Result<(Scenario, f64)> {
    let map = read(map_path, &MOVINGAI)?;
    let scen = read(scen_path, &MOVINGAI)?;
    Ok(hexa::studies::import(
        (map_path, &map),
        (scen_path, &scen),
        row,
        cell_m,
        spacing,
    )?)
}

pub fn run(args: WorldArgs) -> anyhow::Result<Exit> {
    let (scenario, header) = match (&args.import, &args.scen, args.kind) {
        (Some(map), Some(scen), _) => {
            let cell = positive("--cell", args.cell)?;
            let spacing = positive("--spacing", args.spacing.unwrap_or(default_spacing(cell)))?;
            let (s, optimal) = import(map, scen, args.row, cell, (spacing, "--spacing"))?;
            let header = format!(
                "# hexa world --import {} --scen {} --row {} --cell {cell}\n# Published optimal length: {optimal} m.\n",
                map.display(),
                scen.display(),
                args.row
            );
            (s, header)
        }
        (_, _, Some(kind)) => {
            let kind = generate::Kind::from(kind);
            let size = args.size.unwrap_or(kind.default_size_m());
            let g = generate::generate(generate::Spec {
                kind,
                seed: args.seed,
                size_m: size,
            })
            .map_err(|e| anyhow!("--size: {e}"))?;
            let header = format!(
                "# hexa world --kind {} --seed {} --size {size}\n# Optimal length (clearance {} m, resolution {} m): {} m.\n",
                kind.name(),
                args.seed,
                hexa_sim::world::grid::DEFAULT_CLEARANCE_M,
                hexa_sim::world::grid::DEFAULT_RESOLUTION_M,
                g.optimal_m
            );
            (g.scenario, header)
        }
        _ => bail!("give --kind, or --import with --scen"),
    };
    let text = format!("{header}{}", scenario.to_toml());
    // The world is made: an error from here on is one after the work (exit 1).
    match &args.out {
        Some(path) => super::output::write_whole(path, text.as_bytes(), true)
            .map_err(|e| AfterWork::wrap(e, "nothing was written; give another -o"))?,
        None => outln!("{}", text.trim_end())?,
    }
    Ok(Exit::Clean)
}
