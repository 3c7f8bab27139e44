// syntax, type, unknown-name: a syntax error in one item leaves the type errors of the others
// reported; a name declared in the item that did not parse (`speed`) is not called unknown,
// nor is `slow` unused, since the lost item may read it; a misspelt name (`hieght`) is.
automaton one_typo

param slow = 0.5
var height: real = 1
var v: vec2 = [0, 0]

param speed = 2 * slow *

behaviour up {
    der height = v
    der v = [speed, 0]
}
behaviour down {
    der height = -hieght
}

initial up

up -> down when height
