"""A plant written in Python: its ports, `initial`, `sense` and `advance`, run by the executor
(events located by flowing again from a step's start, so `advance` must be pure)."""

import math

import pytest

import hexa

SEEK = """automaton seek
param speed = 0.5
input p: vec2 from mass.position
input goal: vec2 from mass.goal
output u: vec2 to mass.velocity = [0, 0]
var travelled: real = 0
behaviour go { u = speed * (goal - p) / max(dist(p, goal), 0.01)
               der travelled = speed }
behaviour there { u = [0, 0] }
initial go
go -> there when dist(p, goal) < 0.05
"""


class PointMass:
    """A point that moves at the velocity it is sent, toward a goal it senses."""

    name = "the point mass"
    ports = [
        {"name": "mass.position", "type": "vec2", "direction": "in", "motion": "integral:mass.velocity", "unit": "m"},
        {"name": "mass.goal", "type": "vec2", "direction": "in", "motion": "held", "unit": "m"},
        {"name": "mass.velocity", "type": "vec2", "direction": "out", "unit": "m/s"},
    ]

    def __init__(self):
        self.advanced = 0

    def initial(self):
        return (0.0, 0.0)

    def sense(self, state):
        return {"mass.position": state, "mass.goal": (1.0, 0.0)}

    def advance(self, state, dt, outputs):
        self.advanced += 1
        u = outputs.get("mass.velocity", (0.0, 0.0))
        return (state[0] + dt * u[0], state[1] + dt * u[1])


def test_a_python_plant_runs_the_automaton():
    plant = PointMass()
    a = hexa.loads(SEEK, name="seek.ha", plant=plant)
    run = a.run(dt=0.01, until=3.0)
    switch = [e for e in run.events if e["event"] == "transition"]
    assert len(switch) == 1 and switch[0]["to"] == "there"
    # It reaches 0.05 m of the goal after 0.95 m at 0.5 m/s: 1.9 s, located within the step
    # (1e-9 s: the executor's event tolerance), and comes to rest there.
    assert switch[0]["t"] == pytest.approx(1.9, abs=1e-6)
    assert run.end == "at-rest"
    assert plant.advanced >= 190
    assert run.trace.keys() == ["t_s", "behaviour", "travelled"]
    travelled = run.trace["travelled"]
    assert travelled[-1] == pytest.approx(0.5 * switch[0]["t"], abs=1e-6)
    assert run.trace.behaviours()[0] == "go" and run.trace.behaviours()[-1] == "there"


class Broken(PointMass):
    def advance(self, state, dt, outputs):
        raise ValueError("the wheels came off")


def test_a_plants_exception_is_raised():
    a = hexa.loads(SEEK, name="seek.ha", plant=Broken())
    with pytest.raises(ValueError, match="wheels came off"):
        a.run(dt=0.01, until=1.0)


def test_an_automaton_of_other_ports_is_a_model_error():
    text = SEEK.replace("mass.goal", "mass.target")
    with pytest.raises(hexa.ModelError) as e:
        hexa.loads(text, name="seek.ha", plant=PointMass()).run(dt=0.01, until=1.0)
    assert "mass.target" in e.value.diagnostic


def test_bad_ports_are_refused():
    class NoType(PointMass):
        ports = [{"name": "mass.position", "direction": "in"}]

    with pytest.raises(ValueError, match="type"):
        hexa.loads(SEEK, plant=NoType()).run(dt=0.01, until=1.0)
