"""Projected wall time of the paper's twelve jets at d0 = 0.2 mm, 1 s each (studies/scenes/jet-steady.toml
and jet-pulsating.toml), from measured steps per simulated second.

Per case:
  steps per simulated second   measured: the case run for MEASURE seconds of jet on 2 threads (its
                               time step is set by the capillary limit, or at 1.7 m/s by the shear of
                               the nozzle's Poiseuille profile, from the start: it does not change as the
                               jet develops); `jetsph check`'s model (cost_model.hpp) printed beside it;
  mean particles               the cost model's expected developed jet (jetsph check --json), checked
                               against the coarse jets' measured counts (solver/kinds/jet.cpp);
  wall time                    steps x mean particles / (BM_StepJet's particle-steps/s on 2 threads:
                               the paper's jet grown to ~49k particles).
The sweep on this machine is the sum (one case after the other); on twelve 2-core nodes
(`jetsweep submit`), the longest case.
Usage: project_sweep.py JETSPH bench_solver.json [--quick]   (--quick: 2 ms per case instead of 15)"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = os.path.join(ROOT, "studies", "scenes")
CASES = [(f"steady {u} m/s", "jet-steady.toml", [f"jet.mean_velocity={u}"])
         for u in (0.2, 0.3, 0.38, 0.52, 0.61, 0.71, 1.08, 1.28, 1.7)]
CASES += [(f"pulsating A = {a} m/s", "jet-pulsating.toml", [f"jet.pulsation_amplitude={a}"]) for a in (0.05, 0.1, 0.2)]
END = 1.0


def sets(overrides):
    return [x for o in overrides for x in ("--set", o)]


def expected(jetsph, scene, overrides):
    out = subprocess.run([jetsph, "check", scene, "--json", "--threads", "2"] + sets(overrides),
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["expected"]


def measured(jetsph, scene, overrides, seconds):
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([jetsph, "run", scene, "--out", out, "--threads", "2", "--quiet",
                        "--set", f"scene.end_time={seconds}", "--set", "output.checkpoint_at_end=false"]
                       + sets(overrides), check=True, capture_output=True)
        return json.load(open(os.path.join(out, "metrics.json")))


def main(jetsph, bench_json, quick):
    seconds = 0.002 if quick else 0.015
    rows = [b for b in json.load(open(bench_json))["benchmarks"]
            if b["name"].startswith("BM_StepJet/2") and b.get("aggregate_name", "median") == "median"]
    rate = rows[0]["particle_steps_per_s"]
    print(f"Projected, the paper's twelve jets at d0 = 0.2 mm, {END:g} s each: steps per simulated second "
          f"measured over the first {1e3 * seconds:g} ms of each case (2 threads), mean particles from the cost "
          f"model, {rate:.3g} particle-steps/s (BM_StepJet, 2 threads).\n")
    print("| case | steps per simulated s, measured (model) | binding | mean particles | particle-steps | wall, 2 threads |")
    print("| --- | --- | --- | --- | --- | --- |")
    hours = []
    for name, scene_file, overrides in CASES:
        scene = os.path.join(SCENES, scene_file)
        e = expected(jetsph, scene, overrides)
        m = measured(jetsph, scene, overrides, seconds)
        steps_per_second = m["steps"] / m["simulated_time"]
        binding = max(m["dt_binding"], key=m["dt_binding"].get)
        particle_steps = steps_per_second * END * e["particles_mean"]
        hours.append(particle_steps / rate / 3600)
        print(f"| {name} | {steps_per_second:,.0f} ({e['steps'] / END:,.0f}) | {binding} | "
              f"{e['particles_mean']:,.0f} | {particle_steps:.3g} | {hours[-1]:.1f} h |")
    print(f"\nThe sweep: {sum(hours):.1f} h on this machine (2 threads, one case after the other); on twelve "
          f"2-core nodes, one case each, the longest case: {max(hours):.1f} h.")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], "--quick" in sys.argv[3:])
