#!/usr/bin/env python3
"""Cantera reference for freepiston-kinetics: constant-volume ignition delays.

Reads a JSON list of cases on stdin, writes a JSON list of results on stdout. Each case:
  {"mechanism": path, "phase": name or null, "fuel": "H2:1", "oxidizer": "O2:1, N2:3.76",
   "phi": 1.0, "temperature": K, "pressure": Pa, "t_end": s, "rtol": 1e-9, "atol": 1e-15,
   "repeat": 1, "reactor": "const-v" (default) or "const-p"}
Each result: {"ignition_delay": s (time of the largest dT/dt, parabola through the three steps
around it, dT/dt from CVODES' interpolating polynomial), "final_temperature": K (at t_end),
"wall_time_steps": s (the step loop that finds the delay, best of `repeat`),
"wall_time_advance": s (a plain advance(t_end), best of `repeat`), "steps": n, "cantera": version}.
Exit code 3 if Cantera is not installed.
"""
import json
import sys
import time

try:
    import cantera as ct
except ImportError:
    print("cantera not installed", file=sys.stderr)
    sys.exit(3)


def reactor(case):
    gas = ct.Solution(case["mechanism"], case.get("phase") or "")
    gas.TP = case["temperature"], case["pressure"]
    gas.set_equivalence_ratio(case["phi"], case["fuel"], case["oxidizer"])
    cls = ct.IdealGasConstPressureReactor if case.get("reactor") == "const-p" else ct.IdealGasReactor
    try:
        r = cls(gas, clone=False)
    except TypeError:  # Cantera before 3.2 has no `clone`
        r = cls(gas)
    net = ct.ReactorNet([r])
    net.rtol = case.get("rtol", 1e-9)
    net.atol = case.get("atol", 1e-15)
    return gas, r, net


def parabola(p0, p1, p2):
    (t0, d0), (t1, d1), (t2, d2) = p0, p1, p2
    if t2 is None or not (t0 < t1 < t2):
        return t1
    a = ((d2 - d1) / (t2 - t1) - (d1 - d0) / (t1 - t0)) / (t2 - t0)
    if a >= 0:
        return t1
    b = (d1 - d0) / (t1 - t0) - a * (t1 + t0)
    return min(max(-b / (2 * a), t0), t2)


def run_steps(case):
    gas, r, net = reactor(case)
    it = r.component_index("temperature")
    t_end = case["t_end"]
    start = time.perf_counter()
    prev = (0.0, -1e300)
    best = [prev, prev, (None, None)]
    need_next = False
    steps = 0
    while net.time < t_end:
        net.step()
        steps += 1
        d = net.get_derivative(1)[it]
        t = net.time
        if need_next:
            best[2] = (t, d)
            need_next = False
        if d > best[1][1]:
            best = [prev, (t, d), (None, None)]
            need_next = True
        prev = (t, d)
    elapsed = time.perf_counter() - start
    # the last step may pass t_end: the state at t_end from a fresh advance
    return parabola(*best), steps, elapsed


def run_advance(case):
    gas, r, net = reactor(case)
    start = time.perf_counter()
    net.advance(case["t_end"])
    elapsed = time.perf_counter() - start
    return r.T, elapsed


def main():
    cases = json.load(sys.stdin)
    out = []
    for case in cases:
        repeat = max(1, int(case.get("repeat", 1)))
        best_steps = best_adv = float("inf")
        for _ in range(repeat):
            delay, steps, el = run_steps(case)
            best_steps = min(best_steps, el)
            t_final, el2 = run_advance(case)
            best_adv = min(best_adv, el2)
        out.append({
            "ignition_delay": delay,
            "final_temperature": t_final,
            "wall_time_steps": best_steps,
            "wall_time_advance": best_adv,
            "steps": steps,
            "cantera": ct.__version__,
        })
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
