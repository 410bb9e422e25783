#!/usr/bin/env python3
"""Series thresholds of gic::lie::series (design aid; needs mpmath, not part of CI).

For each coefficient f with Taylor coefficients a_k in t = theta^2 and a closed
form whose numerator is a sum of terms t_i, the closed form's relative error is
modelled as 2u*kappa(theta), kappa = sum|t_i| / |sum t_i|, u = 2^-53, and the
n-term series' truncation as |a_n| theta^(2n) / |f| (Leibniz bound; the script
checks the terms decrease from k = n on).  The threshold is the crossing.

    python3 proofs-notes/thresholds.py
"""
from mpmath import mp, mpf, sin, cos, factorial, fabs

mp.dps = 50
u = mpf(2) ** -53

COEFS = {
    # name: (n, kappa(theta), f(theta), a(k))
    "sinc": (3, lambda th: mpf(1), lambda th: sin(th) / th,
             lambda k: mpf(-1) ** k / factorial(2 * k + 1)),
    "one_minus_cos": (3, lambda th: mpf(1), lambda th: (1 - cos(th)) / th ** 2,
                      lambda k: mpf(-1) ** k / factorial(2 * k + 2)),
    "theta_minus_sin": (11, lambda th: (th + fabs(sin(th))) / (th - sin(th)),
                        lambda th: (th - sin(th)) / th ** 3,
                        lambda k: mpf(-1) ** k / factorial(2 * k + 3)),
    "psi": (12, lambda th: (2 * sin(th / 2) + th * fabs(cos(th / 2)))
            / fabs(2 * sin(th / 2) - th * cos(th / 2)),
            lambda th: (2 * (1 - cos(th)) - th * sin(th)) / th ** 4,
            lambda k: mpf(-1) ** k * 2 * (k + 1) / factorial(2 * k + 4)),
    "phi": (15, lambda th: (2 * sin(th / 2) ** 2 + (th / 2) * fabs(sin(th / 2) * cos(th / 2)) + (th / 2) ** 2)
            / fabs(2 * sin(th / 2) ** 2 - (th / 2) * sin(th / 2) * cos(th / 2) - (th / 2) ** 2),
            lambda th: (1 - cos(th) - th / 4 * sin(th) - th ** 2 / 4) / th ** 6,
            lambda k: mpf(-1) ** (k + 1) * (k + 1) / (2 * factorial(2 * k + 6))),
}

print("| coefficient | n | theta* | kappa(theta*) | error at theta* |")
print("|---|---|---|---|---|")
for name, (n, kap, f, a) in COEFS.items():
    trunc = lambda th: fabs(a(n) * th ** (2 * n) / f(th))
    g = lambda th: 2 * u * kap(th) - trunc(th)
    lo, hi = mpf("1e-9"), mpf("6.2")
    for _ in range(200):
        mid = (lo * hi) ** 0.5
        if g(mid) > 0:
            lo = mid
        else:
            hi = mid
    th = lo
    # Leibniz: |a_{k+1}| th^2 < |a_k| for all k >= n.
    assert all(fabs(a(k + 1)) * th ** 2 < fabs(a(k)) for k in range(n, n + 40)), name
    print(f"| {name} | {n} | {float(th):.3g} | {float(kap(th)):.2f} | {float(2 * kap(th)):.2f} u |")

# log_scale: 2 atan2(s, w)/s = (2/w)(1 - r^2/3 + r^4/5 - ...), r = s/w, kappa = 1.
r = (10 * u) ** 0.25
print(f"| log_scale (r = s/w) | 2 | {float(r):.3g} | 1 | 2 u |")
