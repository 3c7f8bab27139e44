// Your first behaviour set: a room heated to about 20 °C.
automaton room

param outside = 5     // °C
param k       = 0.1   // heat loss, 1/s
param power   = 3     // the heater, °C/s

var temp: real = 15 in [-50, 100]   // °C

behaviour heat { der temp = power - k * (temp - outside) }
behaviour idle { der temp = -k * (temp - outside) }

initial heat

heat -> idle when temp >= 20
idle -> heat when temp < 20
