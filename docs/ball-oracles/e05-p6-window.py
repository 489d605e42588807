# Independent location of the two ends of the e = 0.5 orbit P6 (5 flights)
# near Gamma = 3.12, which no grid point of `ball transitions` falls on: its
# saddle-node birth (a multiplier +1) and its period doubling (-1). The
# 5-flight impact map in 50-digit arithmetic; unknowns (theta0, w0, Gamma),
# conditions: fixed point of the map (2) and det(J -/+ I) = 0 (1), by Newton
# with a finite-difference Jacobian; J itself by central differences.
import mpmath as mp
mp.mp.dps = 50
E = mp.mpf('0.5')
TAU = 2 * mp.pi
CYCLES = 6
# the orbit at Gamma = 3.12 from shaken (launch phase, launch speed, flight periods)
orb = [(0.043059331946, 1.503904639373, 2.4854293091901090),
       (3.093101635124, 0.751729140002, 0.2968525557570014),
       (4.958281251855, 0.544165617307, 0.1511400637516800),
       (5.907922279745, 0.223597951522, 1.0766700483159646),
       (0.106469093646, 1.004285541014, 1.9899080229852448)]
taus = [mp.mpf(p) * TAU for _, _, p in orb]

def gap(th, w, g, t):  # ball minus plate, written from the two positions
    return mp.sin(th) + (mp.cos(th) + w) * t - t * t / (2 * g) - mp.sin(th + t)

def flight(th, w, g, t):
    for _ in range(80):
        D = mp.cos(th) + w - t / g - mp.cos(th + t)
        dt = gap(th, w, g, t) / D
        t -= dt
        if abs(dt) < mp.mpf(10) ** -45: break
    u = mp.cos(th + t) - (mp.cos(th) + w - t / g)
    return th + t, E * u, t

def pmap(th, w, g):
    for k in range(len(taus)):
        th, w, t = flight(th, w, g, taus[k])
        taus[k] = t
    return th - CYCLES * TAU, w

def jac(th, w, g, h=mp.mpf(10) ** -20):
    J = mp.matrix(2, 2)
    for j in range(2):
        d = [h if j == 0 else 0, h if j == 1 else 0]
        yp = pmap(th + d[0], w + d[1], g); ym = pmap(th - d[0], w - d[1], g)
        for i in range(2):
            J[i, j] = (yp[i] - ym[i]) / (2 * h)
    return J

def conditions(x, sign):
    th, w, g = x
    y = pmap(th, w, g)
    return mp.matrix([y[0] - th, y[1] - w, mp.det(jac(th, w, g) - sign * mp.eye(2))])

def solve(x, sign):
    x = mp.matrix(x)
    for _ in range(40):
        r = conditions(x, sign)
        A = mp.matrix(3, 3)
        for j in range(3):
            xp = x.copy(); xp[j] += mp.mpf(10) ** -15
            rp = conditions(xp, sign)
            for i in range(3):
                A[i, j] = (rp[i] - r[i]) / mp.mpf(10) ** -15
        d = mp.lu_solve(A, -r)
        x += d
        if mp.norm(d) < mp.mpf(10) ** -30: break
    return x

def first_contact_is_the_flight(th, w, g):
    # the gap stays positive inside every flight (no earlier contact)
    for t in taus:
        if min(gap(th, w, g, t * k / 400) for k in range(1, 400)) <= 0: return False
        th, w, _ = flight(th, w, g, t)
    return True

start = [mp.mpf(orb[0][0]), mp.mpf(orb[0][1]), mp.mpf('3.12')]
for name, sign, g0 in [("saddle-node (+1)", 1, '3.1165'), ("period doubling (-1)", -1, '3.1223')]:
    x = solve([start[0], start[1], mp.mpf(g0)], sign)
    ev = mp.eig(jac(x[0], x[1], x[2]))[0]
    print(f"{name}: Gamma = {mp.nstr(x[2], 20)}, multipliers {[mp.nstr(mp.re(v), 10) for v in ev]},"
          f" no earlier contact: {first_contact_is_the_flight(x[0], x[1], x[2])}")
