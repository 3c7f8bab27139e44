//! The world the robot walks in: scenario files (`scenario`), the obstacle points and their
//! spatial index (`map`), the range sensor with its small memory (`sensor`) and the ends of the
//! boundary that blocks the way to the goal (`tangent`), the robot's memory of what it has
//! sensed and the free-space replanner over it (`memory`), and the seeded
//! noise on what the robot perceives (`noise`); worlds made for studies: generated
//! (`generate`), imported from the Moving AI benchmarks (`movingai`), and the occupancy grid
//! that gives a world's optimal path length (`grid`); a world moved and turned (`transform`).
//!
//! **Invariant:** no I/O here; the CLI reads the files and hands their text in.

pub mod generate;
pub mod grid;
pub mod map;
pub mod memory;
pub mod movingai;
pub mod noise;
pub mod scenario;
pub mod sensor;
pub mod tangent;
pub mod transform;

pub use map::ObstacleMap;
pub use noise::{NoiseError, NoiseSettings};
pub use scenario::{
    Gait, ParamValue, Places, Pose, RobotSpec, Scenario, ScenarioError, ScenarioErrorKind,
    SensorModel, SensorSpec, Wall,
};
pub use sensor::{Query, Reading, Sensor, FAR_DISTANCE};
