"""CPU seconds per simulated second of the coarse jets (the measure of time-to-solution), next to
particle-steps per second: each scene run by `jetsph run` on 2 threads, its own metrics.
Usage: coarse_jets.py JETSPH [--quick]   (--quick: 0.02 s of each jet instead of the times below)"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = os.path.join(ROOT, "studies", "scenes")
# The coarse steady jet to its end time; the pulsating one for three forcing periods.
JETS = [("jet-steady-coarse.toml", None), ("jet-pulsating-coarse.toml", 0.15)]


def main(jetsph, quick):
    print("| scene | simulated | CPU s per simulated s | wall | particle-steps/s | steps | dt set by |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for scene, end in JETS:
        with tempfile.TemporaryDirectory() as out:
            extra = ["--set", f"scene.end_time={0.02 if quick else end}"] if quick or end else []
            subprocess.run([jetsph, "run", os.path.join(SCENES, scene), "--out", out, "--threads", "2", "--quiet",
                            "--set", "output.checkpoint_at_end=false"] + extra, check=True, capture_output=True)
            m = json.load(open(os.path.join(out, "metrics.json")))
        binding = ", ".join(f"{k} {v}" for k, v in sorted(m["dt_binding"].items(), key=lambda kv: -kv[1]))
        print(f"| {scene} | {m['simulated_time']:g} s | {m['cpu_seconds_per_simulated_second']:,.0f} | "
              f"{m['wall_seconds']:.1f} s | {m['particle_steps_per_second']:.3g} | {m['steps']} | {binding} |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], "--quick" in sys.argv[2:])
