# e = 0, near Gamma = 10.58974: where the P7 rest orbit (3 flights from rest)
# lands at the take-off phase, and whether the P7 relaunch orbit (3 flights)
# exists and is stable between the two rest_ends of the old table.
import mpmath as mp
mp.mp.dps = 40
TAU = 2 * mp.pi
guess = [3.206860616, 0.868300238, 2.924836044]
def land(th, g, t):
    for _ in range(80):
        F = mp.sin(th) + mp.cos(th) * t - t * t / (2 * g) - mp.sin(th + t)
        D = mp.cos(th) - t / g - mp.cos(th + t)
        dt = F / D; t -= dt
        if abs(dt) < mp.mpf(10) ** -35: break
    return t
def three(th, g):
    taus = []
    for k in range(3):
        t = land(th, g, mp.mpf(guess[k]) * TAU)
        taus.append(t); th = th + t
    return th, taus
def off_by(g):  # third landing minus theta_a, mod 2 pi
    ta = mp.asin(1 / g)
    th, _ = three(ta, g)
    return (th - ta) - 7 * TAU  # P7: 7 cycles
g0, g1 = mp.mpf('10.589742'), mp.mpf('10.589743')
f0, f1 = off_by(g0), off_by(g1)
for _ in range(40):
    g2 = g1 - f1 * (g1 - g0) / (f1 - f0); g0, f0, g1 = g1, f1, g2; f1 = off_by(g1)
    if abs(g1 - g0) < mp.mpf(10) ** -25: break
print("rest orbit lands at theta_a at Gamma =", mp.nstr(g1, 18))
for gs in ['10.5897430', '10.5897435', '10.5897440']:
    g = mp.mpf(gs); ta = mp.asin(1 / g); th = ta + mp.mpf('1e-6')
    for _ in range(60):   # Newton on the 3-flight map of launch phases
        e1, _ = three(th, g); r = e1 - 7 * TAU - th
        h = mp.mpf(10) ** -15
        d = (three(th + h, g)[0] - three(th - h, g)[0]) / (2 * h) - 1
        th -= r / d
        if abs(r) < mp.mpf(10) ** -30: break
    _, taus = three(th, g)
    lam = d + 1
    # every landing must be where the gap is convex (relaunch): sin > 1/Gamma
    phs = [th]; [phs.append(phs[-1] + t) for t in taus]
    convex = all(mp.sin(p) > 1 / g for p in phs[1:])
    print(f"Gamma {gs}: relaunch orbit launch - theta_a = {mp.nstr(th - ta, 6)}, multiplier {mp.nstr(lam, 8)}, all landings relaunch: {convex}")
