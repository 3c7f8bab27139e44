// syntax: every error in the file is reported, each in the language of the file.
automaton broken

param when = 1
param ok = 2

var h: real = 1

behaviour fall {
    der h = -ok
}

initial fall

fall -> fall wen h < 0
fall -> fall when 0 < h < 1
fall -> fall when h < 1 within 0.1
fall -> fall when h < 0 and
fall -> fall when (h > 1
behaviour rise { der h = 1 } }
fall -> fall when (h > 1
initial fall
