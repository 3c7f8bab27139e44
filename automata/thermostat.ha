// A heater with a hysteresis band: the textbook thermostat. It follows no figure of the paper; it
// is a closed automaton whose runs have exponential closed forms, for testing the executor:
// heating, x(t) = h - (h - x0) e^(-k t); cooling, x(t) = a + (x0 - a) e^(-k t).
automaton thermostat

param k  = 0.1  // heat-exchange rate, 1/s
param h  = 30   // the temperature the heater drives towards, °C
param a  = 10   // the ambient temperature, °C
param lo = 19   // switch the heater on at or below this, °C
param hi = 21   // switch it off at or above this, °C

require lo < hi, "the hysteresis band must not be empty"
require a < lo and hi < h, "the band must lie between the ambient and the heater's temperatures"

var x: real = 18  // temperature, °C

behaviour on  { der x = k * (h - x) }
behaviour off { der x = -k * (x - a) }

initial on

on  -> off when x >= hi
off -> on  when x <= lo
