"""Projected wall time of the paper's twelve jets at d0 = 0.2 mm (issue 8), from the measured jet
throughput (BM_StepJet: particle-steps/s of the paper's jet grown to ~49k particles).

Per case (1 s of jet, 150 mm domain, the scenes studies/scenes/jet-steady.toml and jet-pulsating.toml):
  particles in the domain  N = u pi R^2 t_res / d0^3,  t_res from  L = u t + g t^2 / 2 (free fall
                           from the exit at the mean velocity u), plus the nozzle's pi R^2 l_n / d0^3;
                           while the domain fills (the first t_res) half of it on average;
  time step                dt = min(cfl d0 / v_max, capillary, viscous), v_max = sqrt((u + A)^2 + 2 g L)
                           (the solver's limits: solver.cpp, surface_tension.cpp, viscosity.cpp);
  wall time                N_mean (T / dt) / (particle-steps/s).
Checked against a measured run (0.8.0, the coarse pulsating scene: d0 = 0.3 mm, 80 mm domain,
0.5 s, 2 threads): the model gives 1.09e8 particle-steps, the run took 1.22e8 (2,298 s at 53k/s).
Usage: project_sweep.py bench_solver.json"""
import json
import math
import sys

G, D0, R, NOZZLE, DOMAIN, END, CFL, CAP = 9.81, 0.2e-3, 1.5e-3, 4e-3, 0.15, 1.0, 0.2, 0.5
STEADY = dict(rho=999.4, nu=1.207e-6, gamma=73.77e-3)     # water at 13 C
PULSATING = dict(rho=999.7, nu=1.315e-6, gamma=74.20e-3)  # water at 10 C
CASES = [(f"steady {u} m/s", u, 0.0, STEADY) for u in (0.2, 0.3, 0.38, 0.52, 0.61, 0.71, 1.08, 1.28, 1.7)]
CASES += [(f"pulsating A = {a} m/s", 0.39, a, PULSATING) for a in (0.05, 0.1, 0.2)]


def particle_steps(u, amplitude, fluid, d0=D0, domain=DOMAIN, end=END):
    area = math.pi * R * R
    t_res = (-u + math.sqrt(u * u + 2 * G * domain)) / G
    n_domain = u * area * t_res / d0 ** 3
    n_mean = area * NOZZLE / d0 ** 3 + n_domain * (1 - 0.5 * min(t_res, end) / end)
    v_max = math.sqrt((u + amplitude) ** 2 + 2 * G * domain)
    dt = min(CFL * d0 / v_max,
             CAP * math.sqrt(fluid["rho"] * d0 ** 3 / (2 * math.pi * fluid["gamma"])),
             0.125 * d0 * d0 / fluid["nu"])
    return n_mean, end / dt, n_mean * end / dt


def main(path):
    rows = [b for b in json.load(open(path))["benchmarks"]
            if b["name"].startswith("BM_StepJet/") and b.get("aggregate_name", "median") == "median"]
    rate = {b["name"].split("/")[1]: b["particle_steps_per_s"] for b in rows}
    _, _, check = particle_steps(0.39, 0.1, PULSATING, d0=0.3e-3, domain=0.08, end=0.5)
    print(f"Projected, the paper's twelve jets at d0 = 0.2 mm, 1 s each, from BM_StepJet "
          f"({rate.get('1', 0):.3g} particle-steps/s on 1 thread, {rate.get('2', 0):.3g} on 2); "
          f"model check: {check:.3g} particle-steps for the coarse pulsating run, 1.22e8 measured.\n")
    print("| case | mean particles | steps | particle-steps | wall, 2 threads |")
    print("| --- | --- | --- | --- | --- |")
    hours = []
    for name, u, amplitude, fluid in CASES:
        n, steps, ps = particle_steps(u, amplitude, fluid)
        hours.append(ps / rate["2"] / 3600)
        print(f"| {name} | {n:,.0f} | {steps:,.0f} | {ps:.3g} | {hours[-1]:.1f} h |")
    total = sum(hours)
    print(f"\nThe sweep: {total:.0f} h on this machine (2 threads, one case after the other); "
          f"the goal is one night (8 h): {total / 8:.1f} times too slow here. On a cluster, one "
          f"case per 2-core node: the longest case, {max(hours):.1f} h.")


if __name__ == "__main__":
    main(sys.argv[1])
