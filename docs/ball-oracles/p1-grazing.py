# Independent location of the grazing where the period-1 orbit of the
# bouncing ball (one impact per cycle) becomes physical at small e: the
# closed-form orbit cos(theta*) = pi (1 - e)/((1 + e) Gamma),
# w* = 2 pi e/((1 + e) Gamma) (module docs of ball::impact), whose flight's
# gap, written from the ball's and the plate's positions, touches zero at a
# minimum m inside the cycle: G(m) = G'(m) = 0, G''(m) > 0. Newton in
# (m, Gamma), 50 digits. Prints Gamma_g for each e.
import sys
import mpmath as mp
mp.mp.dps = 50

def orbit(e, g):
    th = mp.acos(mp.pi * (1 - e) / ((1 + e) * g))
    return th, 2 * mp.pi * e / ((1 + e) * g)

def conditions(e, m, g):
    th, w = orbit(e, g)
    G = mp.sin(th) + (mp.cos(th) + w) * m - m * m / (2 * g) - mp.sin(th + m)
    dG = mp.cos(th) + w - m / g - mp.cos(th + m)
    return G, dG

def grazing(e, m, g):
    for _ in range(60):
        f = conditions(e, m, g)
        h = mp.mpf(10) ** -25
        J = mp.matrix(2, 2)
        for j, (dm, dg) in enumerate([(h, 0), (0, h)]):
            fp = conditions(e, m + dm, g + dg)
            for i in range(2):
                J[i, j] = (fp[i] - f[i]) / h
        d = mp.lu_solve(J, -mp.matrix(f))
        m, g = m + d[0], g + d[1]
        if mp.norm(d) < mp.mpf(10) ** -40: break
    th, _ = orbit(e, g)
    return m, g, mp.sin(th + m) - 1 / g

for es, m0, g0 in [('0.01', '0.3', '3.093'), ('0.001', '0.11', '3.2289'), ('0.0001', '0.035', '3.27')]:
    e = mp.mpf(es)
    m, g, curv = grazing(e, mp.mpf(m0), mp.mpf(g0))
    print(f"e = {es}: Gamma_g = {mp.nstr(g, 20)}, tangency {mp.nstr(m, 12)} rad after launch, G'' = {mp.nstr(curv, 6)}")
