# Independent location of a grazing inside an orbit through rest of the
# e = 0.5 ball near Gamma = 8.3129: the orbit P6 (a flight from rest, a
# bounce, then a complete chattering back to rest every six cycles), whose
# second flight's gap has a minimum on a convex arc that touches the plate.
# Below the tangency that flight meets the plate there, slowly, and bounces
# on; above it flies past.
#
# The impact map in 50-digit arithmetic, written from the ball's and the
# plate's positions (plate sin(theta), gravity 1/Gamma, lengths in units of
# the amplitude, time in units of 1/omega): a ball leaving the plate at phase
# th with speed w relative to it has the gap
#   G(t) = sin(th) + (cos(th) + w) t - t^2/(2 Gamma) - sin(th + t),
# meets it where G = 0 with relative speed u = -G'(t), and leaves again with
# relative speed e u. From rest it leaves at th_a = asin(1/Gamma), w = 0.
#
# Unknowns (Gamma, tau1, m): the first flight lands, G1(tau1) = 0; the second,
# launched at th_a + tau1 with w = e u1, has G2(m) = G2'(m) = 0, with
# G2''(m) = sin(th + m) - 1/Gamma > 0 (a minimum on a convex arc). Newton
# with a finite-difference Jacobian, from guesses read off `shaken ball orbit`
# near 8.3129 (as guesses only). Checked: the gap of each flight is positive
# at 4000 points inside it (no earlier contact), and the tangency's curvature.
import mpmath as mp
mp.mp.dps = 50
E = mp.mpf('0.5')

def gap(th, w, g, t):
    return mp.sin(th) + (mp.cos(th) + w) * t - t * t / (2 * g) - mp.sin(th + t)

def slope(th, w, g, t):
    return mp.cos(th) + w - t / g - mp.cos(th + t)

def second_launch(g, tau1):
    th_a = mp.asin(1 / g)
    return th_a + tau1, E * -slope(th_a, 0, g, tau1)

def conditions(x):
    g, tau1, m = x
    th, w = second_launch(g, tau1)
    return mp.matrix([gap(mp.asin(1 / g), 0, g, tau1), gap(th, w, g, m), slope(th, w, g, m)])

x = mp.matrix([mp.mpf('8.3128950810'), mp.mpf('17.510445927'), mp.mpf('16.5')])
for _ in range(60):
    r = conditions(x)
    h = mp.mpf(10) ** -20
    A = mp.matrix(3, 3)
    for j in range(3):
        xp = x.copy()
        xp[j] += h
        rp = conditions(xp)
        for i in range(3):
            A[i, j] = (rp[i] - r[i]) / h
    d = mp.lu_solve(A, -r)
    x += d
    if mp.norm(d) < mp.mpf(10) ** -40:
        break
g, tau1, m = x
th, w = second_launch(g, tau1)
th_a = mp.asin(1 / g)
first_clear = min(gap(th_a, 0, g, tau1 * k / 4000) for k in range(1, 4000)) > 0
second_clear = min(gap(th, w, g, m * k / 4000) for k in range(1, 4000)) > 0
print(f"grazing of the second flight: Gamma = {mp.nstr(g, 20)}")
print(f"  residual {mp.nstr(mp.norm(conditions(x)), 3)}, tau1/2pi = {mp.nstr(tau1 / (2 * mp.pi), 12)},"
      f" tangency after {mp.nstr(m / (2 * mp.pi), 12)} periods at phase {mp.nstr(mp.fmod(th + m, 2 * mp.pi), 12)}")
print(f"  curvature there {mp.nstr(mp.sin(th + m) - 1 / g, 6)}, no earlier contact: {first_clear and second_clear}")
