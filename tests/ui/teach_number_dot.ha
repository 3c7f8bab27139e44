// A number does not end with `.`: the message says to write `2.0`.
automaton dot
var x: real = 0
behaviour b { der x = 2. }
initial b
