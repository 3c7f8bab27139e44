//! The hexapod's ports: the table `RobotPlant` declares, the one `hexa check`, `hexa run` and the
//! editor check robot automata against (`docs/language.md` "Ports" documents it, and a unit test
//! of the editor holds each row to it), and the ids the plant senses and is advanced by.
//!
//! For the checker, `robot.reference` is the integral of `robot.reference_velocity` (the unicycle
//! transform of Eq. 27 makes the reference point follow the commanded velocity); every other
//! input is held along a flow, as the checker has always modelled the robot (the sensor's
//! ports, `sensor.blocked` and the tangents among them, change only as the robot moves to
//! where other points are in range, which a flow's proof does not follow; so do the map's,
//! `map.waypoint` and `map.unreachable`, which change as the robot's memory grows or its cell
//! changes).

use hexa_core::ports::{PortDecl, PortId, PortTable};
use hexa_syntax::ast::Type;
use std::sync::{Arc, LazyLock};

/// The ids of the table's ports, in its order.
pub const REFERENCE: PortId = PortId::new(0);
pub const POSITION: PortId = PortId::new(1);
pub const HEADING: PortId = PortId::new(2);
pub const GOAL: PortId = PortId::new(3);
pub const DETECTED: PortId = PortId::new(4);
pub const OBSTACLE: PortId = PortId::new(5);
pub const NEAREST: PortId = PortId::new(6);
pub const GOAL_CLEARANCE: PortId = PortId::new(7);
pub const REPULSION: PortId = PortId::new(8);
pub const REFERENCE_VELOCITY: PortId = PortId::new(9);
pub const BLOCKED: PortId = PortId::new(10);
pub const TANGENT_LEFT: PortId = PortId::new(11);
pub const TANGENT_RIGHT: PortId = PortId::new(12);
pub const WAYPOINT: PortId = PortId::new(13);
pub const UNREACHABLE: PortId = PortId::new(14);

static HEXAPOD: LazyLock<Arc<PortTable>> = LazyLock::new(|| {
    let (vec2, real) = (Type::Vec2, Type::Real);
    let pi = std::f64::consts::PI;
    let ports = vec![
        PortDecl::input("robot.reference", vec2)
            .unit("m, global")
            .meaning("the reference point: a point the distance L (the robot's `reference_offset`) ahead of the centre of gravity along the heading (the paper's Eq. 24)")
            .integral_of("robot.reference_velocity"),
        PortDecl::input("robot.position", vec2)
            .unit("m, global")
            .meaning("the robot's centre of gravity")
            .held(),
        PortDecl::input("robot.heading", real)
            .unit("rad")
            .meaning("the heading θ, measured from the global Y axis, counter-clockwise: the robot faces (−sin θ, cos θ)")
            .sample(-pi, pi)
            .held(),
        PortDecl::input("scenario.goal", vec2)
            .unit("m, global")
            .meaning("the goal of the scenario")
            .held(),
        PortDecl::input("sensor.detected", Type::Bool)
            .meaning("whether some obstacle point lies within the sensor's range (m, inclusive) of the centre of gravity")
            .held(),
        PortDecl::input("sensor.obstacle", vec2)
            .unit("m, global")
            .meaning("the equivalent obstacle point of the points in range (the scenario's sensor model: the nearest one, or a weighted sum that favours near points ahead); when none is in range, the last such point (obstacles do not move); before the first detection, a point 1 km behind the robot")
            .held(),
        PortDecl::input("sensor.nearest", vec2)
            .unit("m, global")
            .meaning("the nearest point in range, with the same rule when none is")
            .held(),
        PortDecl::input("sensor.goal_clearance", real)
            .unit("m")
            .meaning("how far the straight way from the reference point toward the goal stays from the points in range: the least distance of a point in range from the segment from X̃ toward the goal, of length min(distance to the goal, the sensor's range), capped at the range; the range when nothing is in range. In [0, range]; never more than the distance from X̃ to the nearest point in range, so `clearance > d` also says no point in range is within d of X̃")
            // A distance: at least 0 (the range, a scenario's, is not the automaton's to know).
            .domain(0.0, f64::MAX)
            .held(),
        PortDecl::input("sensor.repulsion", vec2)
            .unit("m⁻³, global")
            .meaning("the sum over the points in range of Khatib's repulsion, the negative gradient of Σ ½ (1/ρ − 1/ρ₀)²: Σ k(ρᵢ) (X̃ − pᵢ)/|X̃ − pᵢ| with k(ρ) = (1/ρ − 1/ρ₀)/ρ² for ρ < ρ₀, else 0; ρᵢ = max(|X̃ − pᵢ|, 10⁻³ m), ρ₀ the sensor's `influence` (default 0.3 m); a point at X̃ itself adds nothing. `[0, 0]` when no point is within ρ₀")
            .held(),
        PortDecl::output("robot.reference_velocity", vec2)
            .unit("m/s, global")
            .meaning("the commanded velocity of the reference point; zero when no behaviour sets it"),
        PortDecl::input("sensor.blocked", Type::Bool)
            .meaning("whether the straight way from X̃ toward the goal (the segment of `sensor.goal_clearance`) passes closer than the sensor's `block` distance b (m, default 0.15, the robot's clearance) to a point in range: the robot cannot walk straight on")
            .held(),
        PortDecl::input("sensor.tangent_left", vec2)
            .unit("m, global")
            .meaning("when `sensor.blocked`, the left end of the boundary that blocks the way (TangentBug's endpoint): of the points in range joined to the point nearest the way by steps shorter than 2b, the one farthest counter-clockwise seen from X̃ (bearings within half a turn of the nearest point's; of points at one bearing, the nearer); the goal when the way is not blocked")
            .held(),
        PortDecl::input("sensor.tangent_right", vec2)
            .unit("m, global")
            .meaning("the same boundary's right end: its point farthest clockwise seen from X̃; the goal when the way is not blocked")
            .held(),
        PortDecl::input("map.waypoint", vec2)
            .unit("m, global")
            .meaning("the next waypoint of a free-space replanner over the robot's memory: an occupancy grid (cells of the sensor's `cell`, default 0.25 m) of what the sensor has seen this run, a cell occupied where a point was seen, free where the whole cell was in range and empty, else unknown. It is the goal when the straight segment from X̃ to it crosses no blocked cell (occupied, or its centre nearer than b to a point seen); otherwise the centre of the farthest of the next 32 cells that a straight segment from X̃ reaches so along a shortest 8-connected way from X̃'s cell to the goal's, unknown cells taken as free; X̃ itself when `map.unreachable`")
            .held(),
        PortDecl::input("map.unreachable", Type::Bool)
            .meaning("whether no 8-connected way joins X̃'s cell to the goal's over the memory's grid even with unknown cells taken as free: what has been seen walls the goal off")
            .held(),
    ];
    Arc::new(PortTable::new("the hexapod", ports).expect("the hexapod's table is valid"))
});

/// The hexapod's table.
pub fn hexapod() -> &'static Arc<PortTable> {
    &HEXAPOD
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ids_name_the_ports_of_the_table() {
        let t = hexapod();
        for (id, name) in [
            (REFERENCE, "robot.reference"),
            (POSITION, "robot.position"),
            (HEADING, "robot.heading"),
            (GOAL, "scenario.goal"),
            (DETECTED, "sensor.detected"),
            (OBSTACLE, "sensor.obstacle"),
            (NEAREST, "sensor.nearest"),
            (GOAL_CLEARANCE, "sensor.goal_clearance"),
            (REPULSION, "sensor.repulsion"),
            (REFERENCE_VELOCITY, "robot.reference_velocity"),
            (BLOCKED, "sensor.blocked"),
            (TANGENT_LEFT, "sensor.tangent_left"),
            (TANGENT_RIGHT, "sensor.tangent_right"),
            (WAYPOINT, "map.waypoint"),
            (UNREACHABLE, "map.unreachable"),
        ] {
            assert_eq!(t.id(name), Some(id), "{name}");
        }
        assert_eq!(t.len(), 15);
        assert_eq!(
            t.rate(REFERENCE),
            hexa_core::ports::Rate::Output(REFERENCE_VELOCITY)
        );
        assert!((0..15)
            .map(PortId::new)
            .filter(|&p| p != REFERENCE && p != REFERENCE_VELOCITY)
            .all(|p| t.rate(p) == hexa_core::ports::Rate::Zero));
    }
}
