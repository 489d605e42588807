# Independent check of the event near Gamma = 3.06410 where the e = 0.5 orbit
# through rest P10 goes from "7 flights" to "8 flights" in the name that
# `shaken` gives it, and of the soft landings at which an e = 0.5 orbit
# through rest really gains or loses a contact.
#
# The impact map in 50-digit arithmetic, written from the ball's and the
# plate's positions (plate sin(theta), gravity 1/Gamma, lengths in units of
# the amplitude, time in units of 1/omega): a ball leaving the plate at phase
# th with speed w relative to it has the gap
#   G(t) = sin(th) + (cos(th) + w) t - t^2/(2 Gamma) - sin(th + t),
# meets it where G = 0 with relative speed u = -G'(t), and leaves again with
# relative speed e u. From rest it leaves at th_a = asin(1/Gamma) with w = 0.
#
# 1. P10. Seven flights from rest; the seventh lands at the phase
#    th_b = pi - th_a (mod 2 pi) where the gap turns concave, the start of the
#    arc in which the ball chatters to rest. Unknown Gamma, one condition:
#    th_a + tau_1 + ... + tau_7 = 18 pi + th_b. The flights are followed from
#    guesses of their durations (read off `shaken ball orbit` at 3.0641, as
#    guesses only) by Newton on G; each flight's gap is checked positive at
#    2000 points inside it (no earlier contact), and its minima on the convex
#    arcs (where G'' = sin(th + t) - 1/Gamma > 0) are listed: none near zero,
#    so no flight touches the plate tangentially, and the seventh lands at
#    u = 0.43, not softly. The bounce launched at th_b is counted with the
#    chattering below this Gamma and before it above: a change of name only.
# 2. The first flight from rest lands softly at th_b (G = G' = 0 there, and
#    G'' = 0 by the choice of th_b) where 2 sqrt(Gamma^2 - 1) =
#    (2k + 1) pi - 2 asin(1/Gamma): with w = 0 and landing at th_b, G' = 0 is
#    2 cos(th_a) = tau/Gamma and then G = tau (cos th_a - tau/(2 Gamma)) = 0
#    too. Below it the ball meets the plate just before th_b (one contact
#    more), above it flies past. Independent of e; solved for k = 1, 2, 3.
import mpmath as mp
mp.mp.dps = 50
E = mp.mpf('0.5')
TAU = 2 * mp.pi

def gap(th, w, g, t):
    return mp.sin(th) + (mp.cos(th) + w) * t - t * t / (2 * g) - mp.sin(th + t)

def slope(th, w, g, t):
    return mp.cos(th) + w - t / g - mp.cos(th + t)

def land(th, w, g, t):
    for _ in range(100):
        dt = gap(th, w, g, t) / slope(th, w, g, t)
        t -= dt
        if abs(dt) < mp.mpf(10) ** -45:
            break
    return t, -slope(th, w, g, t)

GUESS = [6.036745854, 12.387235490, 15.086308761, 3.100353929,
         8.351251734, 6.021908615, 8.041554916]

def flights(g):
    th, w, out = mp.asin(1 / g), mp.mpf(0), []
    for guess in GUESS:
        t, u = land(th, w, g, mp.mpf(guess))
        out.append((th, w, t, u))
        th, w = th + t, E * u
    return out

def miss(g):
    th_a = mp.asin(1 / g)
    f = flights(g)
    return f[-1][0] + f[-1][2] - (9 * TAU + mp.pi - th_a)

def convex_minima(th, w, g, t_end, n=2000):
    # sampled minima of G where G'' > 0, refined by Newton on G'
    out = []
    ts = [t_end * k / n for k in range(1, n)]
    for a, b, c in zip(ts, ts[1:], ts[2:]):
        if gap(th, w, g, b) < gap(th, w, g, a) and gap(th, w, g, b) < gap(th, w, g, c):
            m = mp.findroot(lambda t: slope(th, w, g, t), b)
            if mp.sin(th + m) - 1 / g > 0:
                out.append(gap(th, w, g, m))
    return out

g = mp.findroot(miss, (mp.mpf('3.06409'), mp.mpf('3.06411')), solver='secant')
print(f"P10: the seventh landing reaches th_b at Gamma = {mp.nstr(g, 20)}")
for k, (th, w, t, u) in enumerate(flights(g), 1):
    inside = min(gap(th, w, g, t * j / 2000) for j in range(1, 2000))
    mins = ", ".join(mp.nstr(x, 6) for x in convex_minima(th, w, g, t))
    print(f"  flight {k}: tau/2pi = {mp.nstr(t / TAU, 12)}, impact speed {mp.nstr(u, 6)},"
          f" gap inside > 0: {inside > 0}, convex minima of G: [{mins}]")

for k in (1, 2, 3):
    soft = mp.findroot(lambda x: 2 * mp.sqrt(x * x - 1) - (2 * k + 1) * mp.pi + 2 * mp.asin(1 / x),
                       mp.mpf((2 * k + 1) * mp.pi / 2))
    print(f"soft landing of the first flight from rest, k = {k}: Gamma = {mp.nstr(soft, 20)}")
