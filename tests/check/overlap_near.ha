// Three positions in a box 20 km wide whose guards compare their distances with centimetres: a
// uniform sample of the box almost never lands where both hold, nor does the branch and bound
// reach such thin sets within the default budget; a sample that puts the points near each other
// at the scales the guards read does.
//
// Expected: `overlapping-edges` (witnessed at the default budget: near and nearer hold together
// when the goal is under 1 cm from p and the obstacle about 0.19 to 0.2 m from both).
automaton overlap_near

input p:        vec2 from robot.reference in [-1e4, 1e4]
input goal:     vec2 from scenario.goal in [-1e4, 1e4]
input obstacle: vec2 from sensor.obstacle in [-1e4, 1e4]

output velocity: vec2 to robot.reference_velocity

behaviour roam   { velocity = [0.01, 0] }
behaviour near   { velocity = [0, 0] }
behaviour nearer { velocity = [0, 0] }

initial roam

roam -> near   when norm(goal - p) < 0.02 and norm(obstacle - p) == 0.2 within 0.01
roam -> nearer when norm(goal - p) < 0.01 and norm(obstacle - goal) < 0.2
