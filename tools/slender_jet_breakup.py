#!/usr/bin/env python3
"""Breakup time of a periodic liquid column from the one-dimensional slender-jet equations.

Eggers & Dupont (1994, J. Fluid Mech. 262:205), with the full curvature, in units of R and the
capillary time sqrt(rho R^3 / gamma):
    d(h^2)/dt + d(u h^2)/dz = 0
    du/dt + u du/dz = -d(kappa)/dz + 3 Oh d(h^2 du/dz)/dz / h^2
    kappa = 1 / (h sqrt(1 + h_z^2)) - h_zz / (1 + h_z^2)^(3/2)
periodic over one wavelength 2 pi / x, from rest in h = 1 + eps cos(x z) (volume kept), spectral
derivatives, classical Runge-Kutta with a step limited by the capillary waves of the thinnest
neck. Prints the time at which min h falls to each threshold, and the same scaled by the ratio of
the model's linear growth rate, sqrt(x^2 (1 - x^2) / 2), to Rayleigh's, so that a 3D column's
reference has the exact linear phase.

    python3 tools/slender_jet_breakup.py --x 0.6981 --eps 0.05 --oh 0.003
"""
import argparse
import math

import numpy as np


def rayleigh_rate(x):
    # omega^2 = x I1(x)/I0(x) (1 - x^2), I_n by their series (numpy has no Bessel I1)
    def bessel_i(n, v):
        return sum((v / 2) ** (2 * k + n) / (math.factorial(k) * math.factorial(k + n)) for k in range(30))
    return math.sqrt(x * bessel_i(1, x) / bessel_i(0, x) * (1 - x * x))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--x", type=float, default=0.6981, help="kR")
    p.add_argument("--eps", type=float, default=0.05, help="initial relative amplitude")
    p.add_argument("--oh", type=float, default=0.003, help="Ohnesorge number mu / sqrt(rho gamma R)")
    p.add_argument("--points", type=int, default=256)
    p.add_argument("--thresholds", type=float, nargs="+", default=[0.5, 0.2, 0.05])
    a = p.parse_args()
    n, x = a.points, a.x
    length = 2 * math.pi / x
    dz = length / n
    k = 2 * math.pi * np.fft.rfftfreq(n, d=dz)

    def d1(f):
        return np.fft.irfft(1j * k * np.fft.rfft(f), n)

    def d2(f):
        return np.fft.irfft(-(k ** 2) * np.fft.rfft(f), n)

    def rhs(h, u):
        hz, hzz = d1(h), d2(h)
        kappa = 1 / (h * np.sqrt(1 + hz ** 2)) - hzz / (1 + hz ** 2) ** 1.5
        h2 = h * h
        dh = -d1(u * h2) / (2 * h)
        du = -u * d1(u) - d1(kappa) + 3 * a.oh * d1(h2 * d1(u)) / h2
        return dh, du

    z = np.arange(n) * dz
    h = 1 + a.eps * np.cos(x * z)
    h /= math.sqrt(np.mean(h * h))
    u = np.zeros(n)
    t, pending = 0.0, sorted(a.thresholds, reverse=True)
    scale = math.sqrt(x * x * (1 - x * x) / 2) / rayleigh_rate(x)
    print(f"x = {x}, eps = {a.eps}, Oh = {a.oh}, {n} points; model rate {math.sqrt(x*x*(1-x*x)/2):.4f}, "
          f"Rayleigh's {rayleigh_rate(x):.4f}")
    while pending and t < 100:
        dt = 0.25 * dz ** 2 * min(1.0, 4 * h.min())  # RK4 holds |omega dt| < 2.8; omega = k^2 / sqrt 2
        k1 = rhs(h, u)
        k2 = rhs(h + 0.5 * dt * k1[0], u + 0.5 * dt * k1[1])
        k3 = rhs(h + 0.5 * dt * k2[0], u + 0.5 * dt * k2[1])
        k4 = rhs(h + dt * k3[0], u + dt * k3[1])
        h = h + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        u = u + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += dt
        while pending and h.min() <= pending[0]:
            print(f"min h = {pending[0]}: t = {t:.4f}, scaled to Rayleigh's rate {t * scale:.4f} capillary times")
            pending.pop(0)


if __name__ == "__main__":
    main()
