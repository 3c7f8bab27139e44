// Your first behaviour set, fixed: a band of 2 °C between switching on and off.
automaton room

param outside = 5     // °C
param k       = 0.1   // heat loss, 1/s
param power   = 3     // the heater, °C/s

var temp: real = 15 in [-50, 100]   // °C

behaviour heat { der temp = power - k * (temp - outside) }
behaviour idle { der temp = -k * (temp - outside) }

initial heat

heat -> idle when temp >= 21
idle -> heat when temp <= 19
