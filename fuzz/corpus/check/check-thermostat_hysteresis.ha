// Must not chatter: a heater with a hysteresis band [19, 21]. Every round dwells at least the
// band over the fastest cooling rate: a non-Zeno certificate.
automaton thermostat_hysteresis

param k  = 0.1
param h  = 30
param a  = 10

var x: real = 18 in [0, 40]

behaviour on  { der x = k * (h - x) }
behaviour off { der x = -k * (x - a) }

initial on

on  -> off when x >= 21
off -> on  when x <= 19
