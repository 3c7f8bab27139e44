// port: ports exist, carry their type, and are read or written as their direction says.
automaton wired

input v: vec2 from robot.reference_velocity
input h: vec2 from robot.heading
input q: vec2 from robot.nowhere
output o: vec2 to sensor.obstacle

behaviour m { o = v + h + q }
initial m
