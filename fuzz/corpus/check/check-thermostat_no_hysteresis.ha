// Must chatter: the same heater switching on one temperature, 20 °C, both ways.
automaton thermostat_no_hysteresis

param k  = 0.1
param h  = 30
param a  = 10

var x: real = 18 in [0, 40]

behaviour on  { der x = k * (h - x) }
behaviour off { der x = -k * (x - a) }

initial on

on  -> off when x >= 20
off -> on  when x < 20
