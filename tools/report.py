#!/usr/bin/python3
"""Figures and tables of jetsph studies, made from the results database (issue 9).

    report.py [--results DIR] STUDY...        (what `jetsweep report STUDY` runs)

For each study it reads DIR/STUDY/study.sqlite (and, for H(t) and the side view, the case folders
the database names) and writes into DIR/STUDY/:
  * every study: cases.csv (one row per case: parameters, state, wall seconds, main metrics);
  * steady jets (pulsation_amplitude = 0): steady.csv and steady.png, L/d against Re with the
    95 % confidence interval of the mean as error bars (none below two events), the experiment's regime boundaries (Re = 1200, 2600, 3200,
    Takashima et al. Fig. 4), Weber's linear theory L/d = C (sqrt(We) + 3 We/Re) for C = 12 and 14,
    and Grant & Middleman's L/d = 19.5 [sqrt(We) (1 + 3 Oh)]^0.85;
  * pulsating jets: pulsating.csv and pulsating.png, H(t) against t/T per amplitude, with the
    dominant frequency and the peak-to-peak in the legend;
  * drops and columns (accuracy studies): accuracy.csv and accuracy.png, the error against the
    reference (drop: oscillation_period against Rayleigh's period; column: growth_rate against
    the inviscid dispersion relation; jet: pinch_off_length_mean against the run with the
    smallest particles of the same numerics) over wall seconds, log-log, a panel per scene, a
    curve per numerical setting (tolerance, time.cfl, capillary_factor) over the particle sizes,
    the Pareto front of each pressure method (no other run of it both cheaper and more accurate) as
    a black line (solid: position, dotted: pressure), and the fronts
    of accuracy-VERSION.csv files beside it (the study as an earlier version ran it) dashed;
  * noise-floor studies (scenes at rest, unperturbed columns): noise-floor.csv, each noise metric
    of each case against its target (the targets of the quiet-method work, docs/validation.md),
    also printed as a table;
  * disturbance studies (jets of one mean velocity forced at Rayleigh's fastest wavelength at three
    or more amplitudes): disturbance.csv and disturbance.png, L against the relative amplitude A/U
    with the 95 % intervals, the line fitted to the forced cases (those whose interval lies below
    the unforced jet's), spatial linear theory's slope -U/omega, and the noise floor: the amplitude
    at which the fitted line reaches the unforced L, also printed;
  * jets: profiles.csv and profiles.png, the attached column along z after the start-up: the
    varicose disturbance A(z) with its fitted exponential and the r.m.s. axis offset;
  * side.png when a case wrote frames (output.frame_interval > 0): particles at six times seen
    from the side, like Fig. 3 of the paper (the jet case with frames and the most particles).
Plots need python3-matplotlib (and python3-h5py for the side view), both Debian packages.
"""
import argparse
import csv
import json
import math
import os
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def connect(results, study):
    path = os.path.join(results, study, "study.sqlite")
    if not os.path.exists(path):
        sys.exit(f"report: {path}: no database (run the study first: jetsweep run STUDY.toml)")
    return sqlite3.connect(f"file:{path}?mode=ro", uri=True)


def cases(db):
    """Every in-study case: its parameters (resolved scene keys) and its metrics, as dicts."""
    out = []
    for cid, label, state, folder in db.execute(
            "SELECT id, label, state, folder FROM cases WHERE in_study = 1 ORDER BY rowid"):
        params = {k: (r if r is not None else v) for k, v, r in
                  db.execute("SELECT key, value, real FROM params WHERE case_id = ?", (cid,))}
        metrics = {}
        for name, value, text in db.execute("SELECT name, value, text FROM metrics WHERE case_id = ?", (cid,)):
            metrics[name] = value if value is not None else text
        out.append({"id": cid, "label": label, "state": state, "folder": folder, "p": params, "m": metrics})
    return out


def kind(c):
    return str(c["p"].get("scene.kind", "")).strip('"')


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    print(f"report: {path}")


def num(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def cases_csv(out, cs):
    header = ["case", "label", "state", "kind", "particles_diameter", "tolerance", "wall_seconds",
              "fluid_particles_initial", "reynolds", "pinch_off_length_mean", "pinch_off_count",
              "oscillation_period", "growth_rate"]
    rows = [[c["id"], c["label"], c["state"], kind(c), c["p"].get("particles.diameter"),
             c["p"].get("incompressibility.tolerance"), c["m"].get("wall_seconds"),
             c["m"].get("fluid_particles_initial"), c["m"].get("reynolds"), c["m"].get("pinch_off_length_mean"),
             c["m"].get("pinch_off_count"), c["m"].get("oscillation_period"), c["m"].get("growth_rate")] for c in cs]
    write_csv(os.path.join(out, "cases.csv"), header, rows)


def steady(out, jets):
    rows = []
    for c in jets:
        m, p = c["m"], c["p"]
        d = num(p.get("jet.nozzle_diameter"))
        n = int(num(m.get("pinch_off_count")) or 0)
        L = num(m.get("pinch_off_length_mean")) if n > 0 else None
        s = num(m.get("pinch_off_length_std")) if n > 1 else None
        lo, hi = num(m.get("pinch_off_length_ci95_low")), num(m.get("pinch_off_length_ci95_high"))
        rows.append([num(m.get("reynolds")), num(m.get("weber")), num(m.get("ohnesorge")), num(p.get("jet.mean_velocity")),
                     d, L / d if L else None, s / d if s else None, n, num(m.get("breakup_constant")) if n else None,
                     num(m.get("grant_middleman_length")) / d if d else None, num(p.get("particles.diameter")), c["id"],
                     lo / d if lo is not None and n > 1 else None, hi / d if hi is not None and n > 1 else None])
    rows.sort(key=lambda r: r[0] or 0)
    write_csv(os.path.join(out, "steady.csv"),
              ["reynolds", "weber", "ohnesorge", "mean_velocity", "nozzle_diameter", "L_over_d", "L_over_d_std",
               "pinch_off_count", "breakup_constant", "grant_middleman_L_over_d", "particles_diameter", "case",
               "L_over_d_ci95_low", "L_over_d_ci95_high"], rows)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    pts = [r for r in rows if r[5] is not None]
    ax.errorbar([r[0] for r in pts], [r[5] for r in pts],
                yerr=[[r[5] - r[12] if r[12] is not None else 0 for r in pts],
                      [r[13] - r[5] if r[13] is not None else 0 for r in pts]], fmt="o", capsize=3,
                label="jetsph: mean of the pinch-off events, 95 % interval of the mean")
    # Theory curves along Re for the fluid and nozzle of these cases: U = Re nu / d.
    ref = next((c for c in jets if num(c["m"].get("weber"))), None)
    if ref and rows:
        d = num(ref["p"].get("jet.nozzle_diameter"))
        nu = num(ref["p"].get("fluid.kinematic_viscosity"))
        rho = num(ref["p"].get("fluid.density"))
        gamma = num(ref["p"].get("fluid.surface_tension"))
        res = [r[0] for r in rows if r[0]]
        lo, hi = 0.8 * min(res), 1.25 * max(res)
        grid = [lo * (hi / lo) ** (k / 100) for k in range(101)]
        oh = nu * rho / math.sqrt(rho * gamma * d)
        we = [rho * (re * nu / d) ** 2 * d / gamma for re in grid]
        for C, style in ((12, "--"), (14, ":")):
            ax.plot(grid, [C * (math.sqrt(w) + 3 * w / re) for w, re in zip(we, grid)], "k" + style,
                    label=f"Weber's linear theory, C = {C}")
        ax.plot(grid, [19.5 * (math.sqrt(w) * (1 + 3 * oh)) ** 0.85 for w in we], "g-.", label="Grant & Middleman")
    for re in (1200, 2600, 3200):
        ax.axvline(re, color="0.6", lw=0.8)
    ax.set_xlabel("Re = ū d / ν")
    ax.set_ylabel("pinch-off length L / d")
    d0 = sorted({r[10] for r in rows if r[10]})
    ax.set_title("steady jets" + (f", d0 = {', '.join(f'{x * 1e3:g}' for x in d0)} mm" if d0 else "") +
                 " (grey: the experiment's regime boundaries)", fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    save(fig, os.path.join(out, "steady.png"))


def profiles(out, jets):
    """profiles.csv and profiles.png: each jet's column along z after the start-up (column_profile.hpp):
    the varicose disturbance A(z) (standard deviation of the slice radius over the observations) in
    nozzle radii, log scale, with its fitted exponential, and the r.m.s. axis offset in nozzle diameters."""
    rows, cases_with = [], []
    for c in jets:
        text = c["m"].get("column_profile")
        if not isinstance(text, str):
            continue
        prof = json.loads(text)
        if not prof.get("z"):
            continue
        cases_with.append((c, prof))
        for k, z in enumerate(prof["z"]):
            rows.append([c["id"], z, prof["radius_mean"][k], prof["radius_std"][k], prof["axis_rms"][k],
                         prof["samples"][k]])
    if not cases_with:
        return
    write_csv(os.path.join(out, "profiles.csv"), ["case", "z", "radius_mean", "radius_std", "axis_rms", "samples"], rows)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for c, prof in sorted(cases_with, key=lambda cp: num(cp[0]["p"].get("jet.mean_velocity")) or 0):
        d = num(c["p"].get("jet.nozzle_diameter"))
        R = d / 2
        label = f"ū {num(c['p'].get('jet.mean_velocity')):g} m/s"
        amp = num(c["p"].get("jet.pulsation_amplitude"))
        if amp:
            label += f", A {amp:g}"
        z = [zz / d for zz in prof["z"]]
        line = ax1.semilogy(z, [a / R if a > 0 else float("nan") for a in prof["radius_std"]], "-", lw=1, label=label)
        k, d0 = num(c["m"].get("column_growth_rate_spatial")), num(c["m"].get("disturbance_at_exit"))
        obs = num(c["m"].get("column_profile_observations")) or 0
        fitted = [zz for zz, n in zip(z, prof["samples"]) if n >= 0.9 * obs]  # the slices of the fit
        if k is not None and d0 and fitted:
            ax1.semilogy(fitted, [d0 * math.exp(k * zz * d) / R for zz in fitted], ":", color=line[0].get_color(), lw=1.5)
        ax2.plot(z, [a / d for a in prof["axis_rms"]], "-", lw=1, label=label)
    ax1.set_xlabel("distance below the exit z / d")
    ax1.set_ylabel("varicose disturbance A(z) / R")
    ax1.set_title("radius fluctuation along the column (dotted: the fit δ0 exp(kz))", fontsize=9)
    ax2.set_xlabel("distance below the exit z / d")
    ax2.set_ylabel("r.m.s. axis offset / d")
    ax2.set_title("bending: a jet without a gas has no unstable sinuous mode", fontsize=9)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    save(fig, os.path.join(out, "profiles.png"))


def series(folder):
    path = os.path.join(folder, "series.csv")
    if not os.path.exists(path):
        return [], []
    t, H = [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            try:
                t.append(float(row["t"]))
                H.append(float(row["column_length"]))
            except (KeyError, ValueError):
                pass
    return t, H


def pulsating(out, jets):
    rows = []
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for c in sorted(jets, key=lambda c: num(c["p"].get("jet.pulsation_amplitude")) or 0):
        A = num(c["p"].get("jet.pulsation_amplitude"))
        T = num(c["p"].get("jet.pulsation_period"))
        f = num(c["m"].get("column_length_frequency"))
        p2p = num(c["m"].get("column_length_peak_to_peak"))
        rows.append([A, T, f, p2p, num(c["m"].get("column_length_mean")), num(c["m"].get("pinch_off_count")), c["id"]])
        t, H = series(c["folder"])
        if t and T:
            ax.plot([x / T for x in t], [h * 1e3 for h in H],
                    label=f"A = {A:g} m/s: f = {f or 0:.3g} Hz, peak-to-peak {1e3 * (p2p or 0):.3g} mm")
    write_csv(os.path.join(out, "pulsating.csv"),
              ["pulsation_amplitude", "pulsation_period", "column_length_frequency", "column_length_peak_to_peak",
               "column_length_mean", "pinch_off_count", "case"], rows)
    ax.set_xlabel("t / T")
    ax.set_ylabel("column length H [mm]")
    ax.set_title("pulsating jets: the liquid attached to the nozzle", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, os.path.join(out, "pulsating.png"))


def is_disturbance_study(jets):
    """Jets of one mean velocity, pulsating at Rayleigh's fastest wavelength 2 pi R / 0.697 (within
    2 %), at three or more amplitudes."""
    forced = []
    for c in jets:
        U, T, A = (num(c["p"].get(k)) for k in ("jet.mean_velocity", "jet.pulsation_period", "jet.pulsation_amplitude"))
        d = num(c["p"].get("jet.nozzle_diameter"))
        if U and T and d and A and abs(U * T / (math.pi * d / 0.697) - 1) < 0.02:
            forced.append(c)
    return len({num(c["p"].get("jet.pulsation_amplitude")) for c in forced}) >= 3 and \
        len({num(c["p"].get("jet.mean_velocity")) for c in jets}) == 1


def disturbance(out, jets):
    """L against ln(A/U): the fitted slope against -U/omega, and the noise floor."""
    rows = []
    for c in jets:
        m, p = c["m"], c["p"]
        n = int(num(m.get("pinch_off_count")) or 0)
        U = num(p.get("jet.mean_velocity"))
        A = num(p.get("jet.pulsation_amplitude")) or 0.0
        ref = num(m.get("column_growth_rate_spatial_reference"))  # omega / U
        rows.append({"A": A, "eps": A / U, "L": num(m.get("pinch_off_length_mean")) if n else None, "n": n,
                     "lo": num(m.get("pinch_off_length_ci95_low")), "hi": num(m.get("pinch_off_length_ci95_high")),
                     "slope_theory": -1 / ref if ref else None, "axis": num(m.get("axis_deviation_rms")),
                     "delta0": num(m.get("disturbance_at_exit_relative")), "case": c["id"]})
    rows.sort(key=lambda r: r["A"])
    free = next((r for r in rows if r["A"] == 0 and r["L"]), None)
    forced = [r for r in rows if r["A"] > 0 and r["L"]]
    if free:  # forced: its interval (or, without one, its mean) below the unforced jet's interval
        floor_L = free["lo"] if free["lo"] is not None else free["L"]
        forced = [r for r in forced if (r["hi"] if r["hi"] is not None else r["L"]) < floor_L]
    slope = intercept = noise_floor = None
    if len(forced) >= 2:
        x = [math.log(r["eps"]) for r in forced]
        y = [r["L"] for r in forced]
        mx, my = sum(x) / len(x), sum(y) / len(y)
        sxx = sum((a - mx) ** 2 for a in x)
        slope = sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx if sxx > 0 else None
        intercept = my - slope * mx if slope is not None else None
        if free and slope:
            noise_floor = math.exp((free["L"] - intercept) / slope)
    theory = next((r["slope_theory"] for r in rows if r["slope_theory"]), None)
    write_csv(os.path.join(out, "disturbance.csv"),
              ["pulsation_amplitude", "relative_amplitude", "pinch_off_count", "pinch_off_length_mean",
               "pinch_off_length_ci95_low", "pinch_off_length_ci95_high", "forced", "axis_deviation_rms",
               "disturbance_at_exit_relative", "case"],
              [[r["A"], r["eps"], r["n"], r["L"], r["lo"], r["hi"], r in forced, r["axis"], r["delta0"], r["case"]]
               for r in rows])
    fmt_mm = lambda v: f"{1e3 * v:.1f} mm" if v is not None else "-"  # noqa: E731
    print(f"disturbance: slope of L against ln(A/U) over {len(forced)} forced cases: "
          f"{fmt_mm(slope)} (spatial linear theory -U/omega: {fmt_mm(theory)}"
          + (f", ratio {slope / theory:.2f}" if slope and theory else "") + "); noise floor: "
          + (f"A/U = {noise_floor:.3g}" if noise_floor else "not found (needs the unforced jet and two forced cases)"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    pts = [r for r in rows if r["A"] > 0 and r["L"]]
    ax.errorbar([r["eps"] for r in pts], [1e3 * r["L"] for r in pts],
                yerr=[[1e3 * (r["L"] - r["lo"]) if r["lo"] is not None else 0 for r in pts],
                      [1e3 * (r["hi"] - r["L"]) if r["hi"] is not None else 0 for r in pts]],
                fmt="o", capsize=3, label="forced jets: L, 95 % interval of the mean")
    if free:
        ax.axhspan(1e3 * (free["lo"] or free["L"]), 1e3 * (free["hi"] or free["L"]), color="0.85",
                   label=f"unforced jet: L = {1e3 * free['L']:.1f} mm")
    if pts:
        grid = [min(r["eps"] for r in pts) * (max(r["eps"] for r in pts) / min(r["eps"] for r in pts)) ** (k / 50)
                for k in range(51)]
        if slope is not None:
            ax.plot(grid, [1e3 * (slope * math.log(e) + intercept) for e in grid], "b-",
                    label=f"fit to the forced jets: {1e3 * slope:.1f} mm per e-fold")
        if theory and forced:
            top = max(forced, key=lambda r: r["eps"])
            ax.plot(grid, [1e3 * (top["L"] + theory * math.log(e / top["eps"])) for e in grid], "k--",
                    label=f"linear theory: -U/omega = {1e3 * theory:.1f} mm per e-fold")
    if noise_floor:
        ax.axvline(noise_floor, color="r", lw=0.8, label=f"noise floor A/U = {noise_floor:.2g}")
    ax.set_xscale("log")
    ax.set_xlabel("modulation amplitude A / U (fastest wavelength)")
    ax.set_ylabel("pinch-off length L [mm]")
    ax.set_title("controlled disturbance: pinch-off length against the forcing", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    save(fig, os.path.join(out, "disturbance.png"))


NUMERICS = ("incompressibility.tolerance", "time.cfl", "effects.surface_tension.capillary_factor")


def pressure_method(c):
    """incompressibility.method of a case ("position" where an older version did not record it)."""
    return str(c["p"].get("incompressibility.method", "position")).strip("'\"")


def method_and_arrangement(c):
    """The pressure method, with "/relaxed" where the case started from the relaxed arrangement."""
    relaxed = str(c["p"].get("particles.arrangement", "lattice")).strip("'\"") == "relaxed"
    return pressure_method(c) + ("/relaxed" if relaxed else "")


def method(c):
    """The method's options a case was run with: "paper", or the ones that differ from it."""
    p = c["p"]
    parts = [] if pressure_method(c) == "position" else [f"{pressure_method(c)} method"]
    if str(p.get("incompressibility.velocity_update", "displacement")).strip("'\"") != "displacement":
        parts.append("predicted v")
    pairs = num(p.get("effects.surface_tension.plane_pairs"))
    if pairs is not None and pairs != 2:
        parts.append(f"{pairs:g} plane pair" + ("s" if pairs != 1 else ""))
    return ", ".join(parts) if parts else "paper"


def numerics(c):
    """The numerical settings a case was run with (tolerance, CFL number, capillary factor, method)."""
    return tuple(num(c["p"].get(k)) for k in NUMERICS) + (method(c),)


def pareto(points):
    """(wall, error) points: the cheaper-first front, each point more accurate than every cheaper one."""
    front, best = [], math.inf
    for w, e in sorted(points):
        if e < best:
            front.append((w, e))
            best = e
    return front


def accuracy(out, cs):
    """Error of each case against its reference, with its wall seconds; a panel per scene."""
    rows = []
    jets = [c for c in cs if kind(c) == "jet"]
    for c in cs:
        m, p, k = c["m"], c["p"], kind(c)
        err = None
        if k == "drop" and num(m.get("oscillation_period")) and num(m.get("rayleigh_period")):
            err = abs(num(m["oscillation_period"]) / num(m["rayleigh_period"]) - 1)
        elif k == "column" and num(m.get("growth_rate")) and num(m.get("growth_rate_reference")):
            err = abs(num(m["growth_rate"]) / num(m["growth_rate_reference"]) - 1)
        elif k == "jet":
            same = [j for j in jets if numerics(j) == numerics(c) and num(j["m"].get("pinch_off_count"))]
            finest = min(same, key=lambda j: num(j["p"].get("particles.diameter")), default=None)
            L = num(m.get("pinch_off_length_mean")) if num(m.get("pinch_off_count")) else None
            if finest and finest is not c and L:
                err = abs(L / num(finest["m"]["pinch_off_length_mean"]) - 1)
        rows.append([k, num(p.get("particles.diameter"))] + list(numerics(c)) +
                    [num(m.get("wall_seconds")), err, num(m.get("fluid_particles_initial")),
                     num(m.get("satellite_count")), c["id"]])
    write_csv(os.path.join(out, "accuracy.csv"),
              ["scene", "particles_diameter", "tolerance", "cfl", "capillary_factor", "method", "wall_seconds",
               "relative_error", "fluid_particles", "satellite_count", "case"], rows)
    # Reference fronts: accuracy-VERSION.csv beside it (the same study run by an earlier version).
    references = {}
    for name in sorted(os.listdir(out)):
        if name.startswith("accuracy-") and name.endswith(".csv"):
            with open(os.path.join(out, name)) as f:
                references[name[len("accuracy-"):-4]] = list(csv.DictReader(f))
    titles = {"drop": "drop: period vs Rayleigh", "column": "column: growth vs dispersion relation",
              "jet": "jet: L vs the finest run of its numerics"}
    present = [k for k in titles if any(r[0] == k and r[6] and r[7] for r in rows)]
    fig, axes = plt.subplots(1, max(1, len(present)), figsize=(5 * max(1, len(present)), 4.6), squeeze=False)
    settings = sorted({tuple(r[2:6]) for r in rows}, key=lambda t: (t[3] != "paper",) + tuple(x if x is not None else -1 for x in t[:3]) + (t[3],))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, k in zip(axes[0], present):
        pts = [r for r in rows if r[0] == k and r[6] and r[7] and r[7] > 0]
        for n, setting in enumerate(settings):
            mine = sorted([r for r in pts if tuple(r[2:6]) == setting], key=lambda r: r[1] or 0, reverse=True)
            if not mine:
                continue
            tol, cfl, cap, how = setting
            ax.loglog([r[6] for r in mine], [r[7] for r in mine], "o-" if how == "paper" else "s--", ms=4, lw=0.6,
                      alpha=0.7, color=colours[n % len(colours)],
                      label=(f"tol {100 * tol:g} %, cfl {cfl:g}, cap {cap:g}" + ("" if how == "paper" else f", {how}"))
                      if None not in setting else None)
        # One front per pressure method: "paper" (the position method's options) or "pressure method, ...".
        families = sorted({r[5].split(",")[0] for r in pts if r[5]}, key=lambda f: f != "paper")
        for f, family in enumerate(families):
            front = pareto([(r[6], r[7]) for r in pts if r[5] and r[5].split(",")[0] == family])
            ax.loglog([w for w, _ in front], [e for _, e in front], "-" if f == 0 else ":", color="black", lw=2,
                      alpha=0.5, label="Pareto front" + ("" if len(families) == 1 else
                                                         f", {'position' if family == 'paper' else 'pressure'} method"))
        for version, ref in references.items():
            ref_pts = [(num(r["wall_seconds"]), num(r["relative_error"])) for r in ref if r["scene"] == k]
            ref_front = pareto([(w, e) for w, e in ref_pts if w and e and e > 0])
            if ref_front:
                ax.loglog([w for w, _ in ref_front], [e for _, e in ref_front], "--", color="grey", lw=2,
                          label=f"Pareto front, jetsph {version}")
        ax.set_title(titles[k], fontsize=9)
        ax.set_xlabel("wall seconds (2-core machine, one case per core)")
        ax.grid(alpha=0.3, which="both")
    # One legend for the panels, below them: inside, it covered the curves.
    handles = {}
    for ax in axes[0]:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    fig.legend(list(handles.values()), list(handles.keys()), loc="upper center", bbox_to_anchor=(0.5, 0.02), ncol=3,
               fontsize=7, frameon=False)
    axes[0][0].set_ylabel("relative error")
    fig.suptitle("what accuracy costs: each curve one numerical setting over the particle sizes", fontsize=10)
    fig.tight_layout()
    save(fig, os.path.join(out, "accuracy.png"), tight=False)  # the box takes the legend below the panels


def noise_rows(c):
    """(metric, value, target text, met) of one case of a noise-floor study."""
    m, p, k = c["m"], c["p"], kind(c)
    d0 = num(p.get("particles.diameter"))
    rows = []

    def row(name, value, limit, upper=True):
        if value is None:
            return
        met = value <= limit if upper else value >= limit
        rows.append((name, value, ("<= " if upper else ">= ") + f"{limit:g}", met))

    if k == "drop" and num(p.get("drop.amplitude")) == 0:
        row("spurious_speed_late", num(m.get("spurious_speed_late")), 0.01)
        row("spurious_speed_rms_late", num(m.get("spurious_speed_rms_late")), 0.01)
        err = num(m.get("laplace_pressure_error_end"))
        row("|laplace_pressure_error_end|", abs(err) if err is not None else None, 0.03)
        rows.append(("curvature_error_rms", num(m.get("curvature_error_rms")), "", None))
    elif k == "drop":
        per, ref = num(m.get("oscillation_period")), num(m.get("rayleigh_period"))
        row("|period / Rayleigh - 1|", abs(per / ref - 1) if per and ref else None, 0.03)
        dec, lamb = num(m.get("amplitude_decay_rate")), num(m.get("lamb_decay_rate"))
        row("|decay / Lamb - 1|", abs(dec / lamb - 1) if dec and lamb else None, 0.3)
    elif k == "tank":  # with dt capped (time.max_dt), within 2 x the target
        capped = num(p.get("time.max_dt")) not in (None, 1.0)  # 1 s: the schema's default, no cap
        row("residual_speed_late" + (" (dt capped)" if capped else ""), num(m.get("residual_speed_late")),
            0.2 if capped else 0.1)
        settle = num(m.get("surface_settling"))
        row("|surface_settling|", abs(settle) if settle is not None else None, 0.1)
    elif k == "column" and num(p.get("column.amplitude")) == 0:
        wt = num(m.get("breakup_omega_t"))
        if wt is None and num(m.get("growth_rate_reference")):  # no breakup: at least the run's length
            wt = num(m["growth_rate_reference"]) * num(m.get("simulated_time"))
            rows.append(("breakup_omega_t (no breakup by)", wt, ">= 12", wt >= 12))
        else:
            row("breakup_omega_t", wt, 12, upper=False)
        rows.append(("curvature_error_rms", num(m.get("curvature_error_rms")), "", None))
    elif k == "column":
        g, ref = num(m.get("growth_rate")), num(m.get("growth_rate_reference"))
        ratio = num(p.get("column.radius")) / d0 if d0 else 0
        row("|growth / Rayleigh - 1|", abs(g / ref - 1) if g is not None and ref else None,
            0.2 if ratio < 4.5 else 0.1)
    return rows


def noise_floor(out, cs):
    """noise-floor.csv: every noise metric of every case against its target."""
    rows = []
    for c in cs:
        p, k = c["p"], kind(c)
        d0 = num(p.get("particles.diameter"))
        size = num(p.get("drop.radius") or p.get("column.radius") or p.get("tank.height"))
        for name, value, target, met in noise_rows(c):
            rows.append([method_and_arrangement(c), k, round(size / d0, 2) if size and d0 else None,
                         num(p.get("incompressibility.tolerance")), name, value, target,
                         "" if met is None else ("yes" if met else "no"), num(c["m"].get("wall_seconds")), c["id"]])
    rows.sort(key=lambda r: (r[0] != "position", r[0]))  # stable: each method's cases in the study's order
    write_csv(os.path.join(out, "noise-floor.csv"),
              ["method", "scene", "size_in_d0", "tolerance", "metric", "value", "target", "met", "wall_seconds",
               "case"], rows)
    width = max([8] + [len(r[0]) for r in rows])
    print(f"{'method':{width}} {'scene':8} {'size/d0':>7} {'tol':>6}  {'metric':34} {'value':>9}  {'target':>8}  met")
    for r in rows:
        value = f"{r[5]:.4g}" if r[5] is not None else "-"
        print(f"{r[0]:{width}} {r[1]:8} {r[2] if r[2] is not None else '':>7} {r[3] if r[3] is not None else '':>6}  "
              f"{r[4]:34} {value:>9}  {r[6]:>8}  {r[7]}")
    for name in sorted({r[0] for r in rows}, key=lambda n: (n != "position", n)):
        mine = [r for r in rows if r[0] == name and r[7]]
        print(f"{name}: {sum(r[7] == 'yes' for r in mine)} of {len(mine)} targets met")


def is_noise_case(c):
    m, p = c["m"], c["p"]
    return kind(c) == "tank" or (kind(c) in ("drop", "column") and
                                 num(p.get("drop.amplitude", p.get("column.amplitude"))) == 0)


def side_view(out, cs):
    try:
        import h5py
    except ImportError:
        print("report: no python3-h5py: side view skipped")
        return
    with_frames = []
    for c in cs:
        frames = os.path.join(c["folder"], "frames")
        if os.path.isdir(frames) and any(f.startswith("frame_") for f in os.listdir(frames)):
            with_frames.append(c)
    if not with_frames:
        return
    # The case that broke most often (the most to see), then the one with the most particles.
    c = max(with_frames, key=lambda c: (num(c["m"].get("pinch_off_count")) or 0,
                                        num(c["m"].get("fluid_particles_initial")) or 0))
    frames = sorted(f for f in os.listdir(os.path.join(c["folder"], "frames")) if f.startswith("frame_"))
    pick = [frames[round(k * (len(frames) - 1) / 5)] for k in range(6)] if len(frames) >= 6 else frames
    # Equal axes (lengths in mm both ways), the particles coloured by their speed on one scale.
    fig, axes = plt.subplots(1, len(pick), figsize=(2.3 * len(pick) + 1.8, 8.5), sharex=True, sharey=True)
    if len(pick) == 1:
        axes = [axes]
    walls = None
    wall_file = os.path.join(c["folder"], "frames", "walls.h5")
    if os.path.exists(wall_file):
        with h5py.File(wall_file, "r") as f:
            walls = f["position"][:] if "position" in f else None
    shown = []
    for name in pick:
        with h5py.File(os.path.join(c["folder"], "frames", name), "r") as f:
            v = f["velocity"][:]
            shown.append((f["position"][:], (v ** 2).sum(axis=1) ** 0.5 if len(v) else v, float(f.attrs["time"])))
    vmax = max([float(s.max()) for _, s, _ in shown if len(s)] + [1e-9])
    reach = max([float(abs(x[:, 0]).max()) * 1e3 for x, _, _ in shown if len(x)] + [3.0])
    dots = None
    for ax, (x, speed, t) in zip(axes, shown):
        if walls is not None:
            ax.scatter(walls[:, 0] * 1e3, walls[:, 2] * 1e3, s=1.0, c="0.65", linewidths=0)
        dots = ax.scatter(x[:, 0] * 1e3, x[:, 2] * 1e3, s=1.2, c=speed, cmap="viridis", vmin=0, vmax=vmax,
                          linewidths=0)
        ax.set_title(f"t = {t * 1e3:.0f} ms", fontsize=9)
        ax.set_xlabel("x [mm]", fontsize=9)
    for ax in axes:
        ax.set_xlim(-1.1 * reach, 1.1 * reach)
        ax.set_aspect("equal")
    axes[0].set_ylabel("z [mm] (nozzle exit at 0)")
    if dots is not None:
        fig.colorbar(dots, ax=list(axes), shrink=0.6, pad=0.02).set_label("speed [m/s]")
    fig.suptitle(f"side view of case {c['label']}", fontsize=10)
    save(fig, os.path.join(out, "side.png"), tight=False)


def save(fig, path, tight=True):
    if tight:
        fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight" if not tight else None)
    plt.close(fig)
    print(f"report: {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="results")
    ap.add_argument("studies", nargs="+")
    a = ap.parse_args()
    for study in a.studies:
        db = connect(a.results, study)
        cs = cases(db)
        out = os.path.join(a.results, study)
        done = [c for c in cs if c["state"] == "done"]
        cases_csv(out, cs)
        jets = [c for c in done if kind(c) == "jet"]
        others = [c for c in done if kind(c) in ("drop", "column")]
        if any(is_noise_case(c) for c in done):
            noise_floor(out, done)
        elif others:
            accuracy(out, done)
        elif jets:
            steady_jets = [c for c in jets if not num(c["p"].get("jet.pulsation_amplitude"))]
            pulsing = [c for c in jets if num(c["p"].get("jet.pulsation_amplitude"))]
            profiles(out, jets)
            if is_disturbance_study(jets):
                disturbance(out, jets)
            elif steady_jets:
                steady(out, steady_jets)
            if pulsing and not is_disturbance_study(jets):
                pulsating(out, pulsing)
        side_view(out, done)
        print(f"report: study {study}: {len(done)} of {len(cs)} cases done")


if __name__ == "__main__":
    main()
