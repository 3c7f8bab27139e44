"""Decides hexa's polynomial dead-edge, shadowing and overlap queries with z3, and compares.

Reads the JSON file `tests/it/z3.rs` writes: a list of queries, each the ranges of its
variables (`[lo, hi]`, closed), a formula over them (nested lists: `["var", "x"]`,
`["num", 0.5]`, `["+", a, b]`, `["-", a, b]`, `["*", a, b]`, `["neg", a]`, `["<", a, b]`,
`["<=", a, b]`, `[">", a, b]`, `[">=", a, b]`, `["and", a, b]`, `["or", a, b]`, `["not", a]`),
hexa's answer (`proved`: the formula has no solution; `witnessed`: it has, at `witness` where
given; `undecided`) and the witness. Numbers are the doubles hexa parsed, taken exactly as
rationals. Prints the counts; exits 1 on a disagreement (proved but z3 finds a solution, or
witnessed but z3 proves there is none, or a witness that z3 finds unsat).
"""

import json
import sys
from fractions import Fraction

import z3


def expr(e, env):
    op = e[0]
    if op == "var":
        return env[e[1]]
    if op == "num":
        f = Fraction(e[1])
        return z3.RealVal(f"{f.numerator}/{f.denominator}")
    if op == "neg":
        return -expr(e[1], env)
    if op == "not":
        return z3.Not(expr(e[1], env))
    a, b = expr(e[1], env), expr(e[2], env)
    return {
        "+": lambda: a + b,
        "-": lambda: a - b,
        "*": lambda: a * b,
        "<": lambda: a < b,
        "<=": lambda: a <= b,
        ">": lambda: a > b,
        ">=": lambda: a >= b,
        "and": lambda: z3.And(a, b),
        "or": lambda: z3.Or(a, b),
    }[op]()


def exact(e, values):
    """The formula at a point, in rationals."""
    op = e[0]
    if op == "var":
        return values[e[1]]
    if op == "num":
        return Fraction(e[1])
    if op == "neg":
        return -exact(e[1], values)
    if op == "not":
        return not exact(e[1], values)
    a, b = exact(e[1], values), exact(e[2], values)
    return {
        "+": lambda: a + b,
        "-": lambda: a - b,
        "*": lambda: a * b,
        "<": lambda: a < b,
        "<=": lambda: a <= b,
        ">": lambda: a > b,
        ">=": lambda: a >= b,
        "and": lambda: a and b,
        "or": lambda: a or b,
    }[op]()


def main():
    queries = json.load(open(sys.argv[1]))
    counts = {}
    bad = []
    for q in queries:
        env = {n: z3.Real(n) for n in q["ranges"]}
        s = z3.Solver()
        s.set("timeout", 5000)
        for n, (lo, hi) in q["ranges"].items():
            s.add(env[n] >= expr(["num", lo], env), env[n] <= expr(["num", hi], env))
        s.add(expr(q["formula"], env))
        r = s.check()
        z = str(r)
        hexa = q["hexa"]
        key = f"{q['kind']} {hexa} / z3 {z}"
        if hexa == "witnessed" and q.get("witness") is not None:
            w = {n: Fraction(v) for n, v in q["witness"].items()}
            inside = all(Fraction(lo) <= w[n] <= Fraction(hi) for n, (lo, hi) in q["ranges"].items())
            if not (inside and exact(q["formula"], w)):
                key += " (witness holds only in floating point)"
                if z == "unsat":
                    bad.append((q, "the witness does not satisfy the formula in rationals"))
        counts[key] = counts.get(key, 0) + 1
        if (hexa, z) in [("proved", "sat"), ("witnessed", "unsat")]:
            bad.append((q, f"hexa {hexa}, z3 {z}" + (f" at {s.model()}" if z == "sat" else "")))
    print(f"z3 {z3.get_version_string()}: {len(queries)} queries")
    for k in sorted(counts):
        print(f"  {counts[k]:5} {k}")
    for q, why in bad:
        print(f"DISAGREEMENT in {q['file']} ({q['kind']} {q['what']}): {why}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
