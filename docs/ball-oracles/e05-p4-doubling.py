# Independent location of the P4 -> P8 period doubling of the e = 0.5 ball:
# the 4-flight impact map in 40-digit arithmetic, its fixed point by Newton,
# its Jacobian by central differences, and det(M + I) = 0 solved in Gamma.
import mpmath as mp
mp.mp.dps = 40
E = mp.mpf('0.5')
TAU = 2 * mp.pi
# the orbit at Gamma = 1.695 from shaken (launch phase, launch speed, flight periods)
orb = [(0.080750088598, 1.321055779397, 1.1875412044564075),
       (1.259106228929, 1.195479912149, 0.8651831779491788),
       (0.412027153459, 1.310652783614, 1.1580843643743959),
       (1.405300508991, 1.115336840222, 0.7891912532200184)]
taus = [mp.mpf(p) * TAU for _, _, p in orb]
def flight(th, w, g, t):
    for _ in range(60):
        F = mp.sin(th) + (mp.cos(th) + w) * t - t * t / (2 * g) - mp.sin(th + t)
        D = mp.cos(th) + w - t / g - mp.cos(th + t)
        dt = F / D
        t -= dt
        if abs(dt) < mp.mpf(10) ** -36: break
    u = mp.cos(th + t) - (mp.cos(th) + w - t / g)
    return th + t, E * u, t
def pmap(x, g):
    th, w = x
    for k in range(4):
        th, w, t = flight(th, w, g, taus[k])
        taus[k] = t
    return [th - 4 * TAU, w]
def fixed(g, x):
    for _ in range(50):
        y = pmap(x, g)
        J = jac(x, g)
        r = mp.matrix([y[0] - x[0], y[1] - x[1]])
        A = J - mp.eye(2)
        d = mp.lu_solve(A, -r)
        x = [x[0] + d[0], x[1] + d[1]]
        if mp.norm(d) < mp.mpf(10) ** -32: break
    return x
def jac(x, g, h=mp.mpf(10) ** -15):
    J = mp.matrix(2, 2)
    for j in range(2):
        xp = list(x); xm = list(x)
        xp[j] += h; xm[j] -= h
        yp = pmap(xp, g); ym = pmap(xm, g)
        for i in range(2):
            J[i, j] = (yp[i] - ym[i]) / (2 * h)
    return J
x = [mp.mpf(orb[0][0]), mp.mpf(orb[0][1])]
def h(g):
    global x
    x = fixed(g, x)
    J = jac(x, g)
    return mp.det(J + mp.eye(2)), J
g0, g1 = mp.mpf('1.695'), mp.mpf('1.6967')
f0, _ = h(g0); f1, _ = h(g1)
for _ in range(30):
    g2 = g1 - f1 * (g1 - g0) / (f1 - f0)
    g0, f0 = g1, f1
    g1 = g2
    f1, J = h(g1)
    if abs(g1 - g0) < mp.mpf(10) ** -25: break
ev = mp.eig(J)[0]
print("Gamma_pd =", mp.nstr(g1, 20))
print("multipliers:", [mp.nstr(v, 12) for v in ev], " det =", mp.nstr(mp.det(J), 12), "(e^8 =", mp.nstr(E ** 8, 12), ")")
print("orbit: theta0 =", mp.nstr(x[0], 15), " w0 =", mp.nstr(x[1], 15), " flights/periods:", [mp.nstr(t / TAU, 12) for t in taus])
