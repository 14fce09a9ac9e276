"""Google Benchmark JSON -> the markdown table of README "Performance" (medians when repeated)."""
import json
import sys

rows = []
context = None
for path in sys.argv[1:]:
    data = json.load(open(path))
    context = context or data["context"]
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        rows.append(b)

print(f"Machine: {context.get('host_name', '?')}, {context.get('num_cpus')} CPUs at "
      f"{context.get('mhz_per_cpu')} MHz, {context.get('date', '')[:10]}; medians of "
      f"{rows[0].get('repetitions', 1) if rows else 1} runs.\n")
print("| benchmark | threads | particles | wall per call | per particle | particle-steps/s | bytes/particle | largest stages (ns per particle-step) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for b in rows:
    name = b["run_name"].split("/")[0] if "run_name" in b else b["name"].split("/")[0]
    threads = b["name"].split("/")[1] if "/" in b["name"] and b["name"].split("/")[1].isdigit() else "1"
    if name == "BM_StepCollisionScaling":  # its argument is the size; it runs on one thread
        threads = "1"
    unit = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b.get("time_unit", "ns")]
    wall = b["real_time"] * unit
    n = b.get("particles", 0)
    per = f"{1e9 * wall / n:.0f} ns" if n else ""
    pss = f"{b['particle_steps_per_s']:.3g}" if "particle_steps_per_s" in b else ""
    bpp = f"{b['bytes_per_particle']:.0f}" if "bytes_per_particle" in b else ""
    stages = sorted(((k[3:], v) for k, v in b.items() if k.startswith("ns_") and k != "ns_per_particle"),
                    key=lambda kv: -kv[1])[:5]
    stage_text = ", ".join(f"{k} {v:.0f}" for k, v in stages)
    print(f"| {name} | {threads} | {n:,.0f} | {1e3 * wall:.2f} ms | {per} | {pss} | {bpp} | {stage_text} |")

scaling = [b for b in rows if b["name"].startswith("BM_StepCollisionScaling")]
if scaling:
    cost = [(b["particles"], 1e9 / b["particle_steps_per_s"]) for b in scaling]
    lo, hi = min(c for _, c in cost), max(c for _, c in cost)
    print("\nScaling, collision scene, 1 thread, one run each: ns per particle-step " +
          ", ".join(f"{n:,.0f} particles {c:,.0f}" for n, c in cost) +
          " (surface band: " + ", ".join(f"{100 * b.get('surface_band_share', 0):.0f} %" for b in scaling) + " of the particles)" +
          f"; largest / smallest {hi / lo:.2f} (target: within 1.25).")
