// port (negative): every port of `docs/language.md` bound the right way.
automaton all_ports

input p: vec2 from robot.reference
input c: vec2 from robot.position
input th: real from robot.heading
input g: vec2 from scenario.goal
input d: bool from sensor.detected
input o: vec2 from sensor.obstacle
input n: vec2 from sensor.nearest
output u: vec2 to robot.reference_velocity

behaviour m { u = p + c + g + o + n + th * [1, 0] }
behaviour stop { u = [0, 0] }
initial m
m -> stop when d
