"""Beal's follower-thrust problem (Beal, AIAA J. 3(3), 1965): flutter reference.

Free-free uniform beam, x in [0, 1] (x = 0 aft end where the thrust acts, x = 1 nose),
EI = m = l = 1, time dependence exp(i w t), Omega^2 = w^2 m l^4 / EI,
tau = T l^2 / EI.  Axial force (tension positive) from accelerating the mass ahead:

    P(x) = -tau (1 - x).

Weak form (Galerkin, the form used by the code under test), with s = -1:

    K_ij = int phi_i'' phi_j'' dx + int P phi_i' phi_j' dx + s * tau * phi_i(0) phi_j'(0)
    M_ij = int phi_i phi_j dx,          K q = Omega^2 M q.

The last term is (minus) the virtual work T w'(0) dw(0) of the lateral component of the
thrust, which stays tangent to the beam at x = 0.  s = -1 is the follower load as
specified; s = +1 is the sign-flipped boundary term (checked, see below); s = 0 is the
DEAD (constant-direction) load, K symmetric.

Strong form and natural BCs implied by the weak form (integrate by parts):

    w'''' - (P w')' = w'''' + tau (1 - x) w'' - tau w' = Omega^2 w
    x = 1 (nose):  w'' = 0,  w''' - P(1) w' = w''' = 0
    x = 0 (aft) :  w'' = 0,  w''' - P(0) w' + s tau w' = w''' + (1 + s) tau w' = 0
      follower (s = -1):  w''' = 0           -> w'' = w''' = 0 at both ends (Beal's BCs)
      dead     (s =  0):  w''' + tau w' = 0
      flipped  (s = +1):  w''' + 2 tau w' = 0

Rigid modes.  w = 1 is exact (Omega^2 = 0) in all cases.  For the follower load L[x] =
-tau, and x satisfies the BCs, so as in the piston problem zero is a defective double
eigenvalue (Jordan chain 1 <- x); span{1, x} is an exact invariant subspace of both
discretisations and is removed by orthogonal deflation.  For s = 0, +1 only span{1} is
deflated (x violates the aft BC, pitch is then a genuine, non-zero mode).

Methods.  (a) Hermite-cubic FE, consistent mass, element integrals by 6-point Gauss
(exact), boundary term = one entry K[w_0, theta_0] += s*tau; eigenvalues of the
Cholesky-symmetrised L^-1 K L^-T.  (b) Chebyshev collocation of the strong form on N+1
Gauss-Lobatto points, the two end rows at each end replaced by the four natural BCs above
and the four end unknowns eliminated (= generalised problem with the infinite eigenvalues
discarded).

Flutter indicator: largest |Im Omega^2| / |Omega^2| over the NTEST = 5 deflated
eigenvalues of lowest real part; flutter if > 1e-8; scan (step 5) then bisection.

Printed: (1) follower load: tau_crit, Omega^2 at coalescence and the coalescing modes for
several meshes / N; (2) the same search with the flipped boundary-term sign; (3) dead
load: Rayleigh quotient of the rigid pitch x - 1/2, the lowest eigenvalues at tau = 50
and 109.69 (with pitch content of each eigenvector), and the tau at which the first
bending mode diverges (Omega^2 -> 0); (4) run time.
"""
import os
import time

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")      # one core: modest CPU use, deterministic round-off

import numpy as np  # noqa: E402

NTEST = 5
RATIO_TOL = 1e-8
BEAL = 109.69

_gx, _gw = np.polynomial.legendre.leggauss(6)
_gx = 0.5 * (_gx + 1.0)
_gw = 0.5 * _gw


def complement(V):
    Q, _ = np.linalg.qr(V, mode="complete")
    return Q[:, V.shape[1]:]


# ----------------------------------------------------------------------------------
# (a) Hermite-cubic finite elements
# ----------------------------------------------------------------------------------
def hermite(xi, h):
    N = np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, h * (-xi**2 + xi**3)])
    d1 = np.array([-6 * xi + 6 * xi**2, h * (1 - 4 * xi + 3 * xi**2),
                   6 * xi - 6 * xi**2, h * (-2 * xi + 3 * xi**2)]) / h
    d2 = np.array([-6 + 12 * xi, h * (-4 + 6 * xi), 6 - 12 * xi, h * (-2 + 6 * xi)]) / h**2
    return N, d1, d2


class FE:
    label = "ne"

    def __init__(self, ne):
        h = 1.0 / ne
        n = 2 * (ne + 1)
        S = np.zeros((n, n)); G = np.zeros((n, n)); M = np.zeros((n, n))
        N, d1, d2 = hermite(_gx, h)
        Se = (d2 * _gw) @ d2.T * h
        Me = (N * _gw) @ N.T * h
        for e in range(ne):
            s = slice(2 * e, 2 * e + 4)
            om = 1.0 - (e + _gx) * h                      # (1 - x) at the Gauss points
            S[s, s] += Se
            M[s, s] += Me
            G[s, s] += (d1 * (_gw * om)) @ d1.T * h       # int (1-x) phi_i' phi_j'
        Ebc = np.zeros((n, n)); Ebc[0, 1] = 1.0           # phi_i(0) phi_j'(0): (w_0, theta_0)
        self.M = M
        self.Kparts = (S, G, Ebc)
        L = np.linalg.cholesky(M)
        self.Li = np.linalg.inv(L)
        self.LT = L.T
        xn = np.linspace(0.0, 1.0, ne + 1)
        self.one = np.zeros(n); self.one[0::2] = 1.0
        self.pitch = np.zeros(n); self.pitch[0::2] = xn - 0.5; self.pitch[1::2] = 1.0
        self.W = {-1: complement(L.T @ np.column_stack([self.one, self.pitch])),
                  0: complement(L.T @ self.one[:, None]),
                  +1: complement(L.T @ self.one[:, None])}

    def K(self, tau, s):
        S, G, Ebc = self.Kparts
        return S - tau * G + s * tau * Ebc

    def B(self, tau, s):
        return self.Li @ self.K(tau, s) @ self.Li.T

    def to_physical(self, V):        # eigenvectors of B are y = L^T q
        return self.Li.T @ V


# ----------------------------------------------------------------------------------
# (b) Chebyshev collocation with boundary-row replacement + elimination
# ----------------------------------------------------------------------------------
def cheb(N):
    t = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.ones(N + 1); c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(N + 1)
    dT = t[:, None] - t[None, :]
    D = np.outer(c, 1.0 / c) / (dT + np.eye(N + 1))
    D -= np.diag(D.sum(axis=1))
    return D, t


class Cheb:
    label = "N"

    def __init__(self, N):
        D, t = cheb(N)
        self.x = x = 0.5 * (t + 1.0)        # x_0 = 1 (nose) ... x_N = 0 (aft)
        D1 = 2.0 * D
        self.D1, self.D2 = D1, D1 @ D1
        self.D3 = self.D2 @ D1
        self.D4 = self.D3 @ D1
        self.N = N
        self.b = [0, 1, N - 1, N]
        self.i = list(range(2, N - 1))
        xi = x[self.i]
        one = np.ones_like(xi)
        self.W = {-1: complement(np.column_stack([one, xi - 0.5])),
                  0: complement(one[:, None]), +1: complement(one[:, None])}

    def B(self, tau, s):
        N, b, i = self.N, self.b, self.i
        Lop = self.D4 + tau * (1.0 - self.x)[:, None] * self.D2 - tau * self.D1
        C = np.vstack([self.D2[0], self.D3[0], self.D2[N],
                       self.D3[N] + (1.0 + s) * tau * self.D1[N]])
        E = np.linalg.solve(C[:, b], C[:, i])
        return Lop[np.ix_(i, i)] - Lop[np.ix_(i, b)] @ E


# ----------------------------------------------------------------------------------
# search
# ----------------------------------------------------------------------------------
def deflated_eigs(model, tau, s):
    W = model.W[s]
    ev = np.linalg.eigvals(W.T @ model.B(tau, s) @ W)
    return ev[np.lexsort((ev.imag, ev.real))]


def indicator(model, tau, s):
    ev = deflated_eigs(model, tau, s)[:NTEST]
    return np.max(np.abs(ev.imag) / np.abs(ev))


def critical(model, s=-1, step=5.0, tmax=1000.0):
    lo, hi = 0.0, step
    while indicator(model, hi, s) <= RATIO_TOL:
        lo, hi = hi, hi + step
        if hi > tmax:
            return None
    while hi - lo > 1e-11 * hi:
        mid = 0.5 * (lo + hi)
        if indicator(model, mid, s) > RATIO_TOL:
            hi = mid
        else:
            lo = mid
    ev_hi = deflated_eigs(model, hi, s)[:NTEST]
    pair = ev_hi[np.abs(ev_hi.imag) > RATIO_TOL * np.abs(ev_hi)]
    ev_lo = np.sort(deflated_eigs(model, lo, s)[:NTEST].real)
    k = int(np.argmin(np.abs(ev_lo[1:] - ev_lo[:-1])))
    return 0.5 * (lo + hi), float(np.mean(pair.real)), (k + 1, k + 2), ev_lo[:NTEST]


def dead_spectrum(fe, tau, nshow=5):
    """Lowest eigenvalues of the symmetric dead-load problem (FE) with pitch content."""
    K = fe.K(tau, 0)
    A = fe.Li @ K @ fe.Li.T
    ev, Y = np.linalg.eigh(0.5 * (A + A.T))
    Q = fe.to_physical(Y[:, :nshow])
    p = fe.pitch
    Mp = fe.M @ p
    c = np.abs(Q.T @ Mp) / np.sqrt(np.einsum("ij,ij->j", Q, fe.M @ Q) * (p @ Mp))
    return ev[:nshow], c


def main():
    t0 = time.perf_counter()
    print("Beal follower thrust: w'''' + tau((1-x) w')' = Om2 w, P = -tau(1-x)")
    print("(1) follower load, weak-form boundary term -tau*phi_i(0)*phi_j'(0)"
          "  [strong form: w''=w'''=0 at both ends]")
    hdr = f"{'method':<20}{'size':>8}{'tau_crit':>20}{'Om2 at coalescence':>21}{'modes':>8}{'time[s]':>9}"
    print(hdr)
    res = {}
    for name, cls, sizes in [("Hermite-cubic FE", FE, [10, 20, 40, 80]),
                             ("Chebyshev colloc.", Cheb, [16, 20, 24, 32, 40])]:
        for n in sizes:
            t1 = time.perf_counter()
            tau, om2, modes, _ = critical(cls(n), -1)
            res[(cls, n)] = (tau, om2)
            print(f"{name:<20}{cls.label + '=' + str(n):>8}{tau:>20.10f}{om2:>21.6f}"
                  f"{str(modes):>8}{time.perf_counter() - t1:>9.2f}")
    for a, b in ((20, 40), (40, 80)):
        (ta, oa), (tb, ob) = res[(FE, a)], res[(FE, b)]
        print(f"{'FE Richardson h^4':<20}{str(a) + '/' + str(b):>8}{tb + (tb - ta) / 15:>20.10f}"
              f"{ob + (ob - oa) / 15:>21.6f}")
    tc = res[(Cheb, 32)][0]
    print(f"Beal (1965): 109.69;  relative difference of Chebyshev N=32: {(tc - BEAL) / BEAL:+.2e}")
    ev0 = deflated_eigs(Cheb(32), 0.0, -1)[:2].real
    evc = deflated_eigs(Cheb(32), tc * (1 - 1e-6), -1)[:3].real
    print(f"elastic Om2 at tau=0: {ev0[0]:.4f}, {ev0[1]:.4f};  just below tau_crit: "
          f"{evc[0]:.3f}, {evc[1]:.3f}, {evc[2]:.3f}")

    print("\n(2) boundary-term sign flipped (+tau*phi_i(0)*phi_j'(0); strong BC w''' + 2 tau w' = 0 at x=0)")
    for name, model in [("FE ne=40", FE(40)), ("Chebyshev N=32", Cheb(32))]:
        ev50 = deflated_eigs(model, 50.0, +1)[:3]
        r = critical(model, +1, step=1.0)
        if r is None:
            print(f"  {name}: no complex pair below tau = 1000")
        else:
            tau, om2, modes, evlo = r
            print(f"  {name:<15}: lowest Om2 at tau=50: {np.round(ev50.real, 3)} (real, one"
                  f" strongly negative -> static divergence for any tau>0);")
            print(f"  {'':<15}  first complex pair at tau = {tau:.6f}, Re Om2 = {om2:.4f},"
                  f" from real eigenvalues {np.round(evlo[:3], 3)} (modes {modes} by Re)")

    print("\n(3) dead load (no boundary term, symmetric K; strong BC w''' + tau w' = 0 at x=0)")
    fe = FE(80)
    for tau in (50.0, BEAL):
        p = fe.pitch
        rq = p @ fe.K(tau, 0) @ p / (p @ fe.M @ p)
        print(f"  tau = {tau:7.2f}: Rayleigh quotient of w = x - 1/2: FE {rq:.6f}, analytic"
              f" int P dx / (1/12) = -6 tau = {-6 * tau:.6f}")
    print(f"  {'tau':>8}{'method':>16}  lowest Om2 (translation deflated for Chebyshev)")
    for tau in (50.0, BEAL):
        ev, c = dead_spectrum(fe, tau)
        print(f"  {tau:>8.2f}{'FE ne=80':>16}  " + "  ".join(f"{e:12.4f}" for e in ev))
        print(f"  {'':>8}{'pitch content':>16}  " + "  ".join(f"{x:12.3f}" for x in c))
        evc = np.sort(deflated_eigs(Cheb(40), tau, 0).real)[:4]
        print(f"  {'':>8}{'Cheb N=40':>16}  " + "  ".join(f"{e:12.4f}" for e in evc))
    # static divergences: the k-th non-rigid eigenvalue crosses zero (k=1, pitch, at tau=0+)
    print("  tau at which the k-th non-rigid eigenvalue reaches 0 (k=1 is pitch: at tau = 0+):")
    for name, model in [("FE ne=80", fe), ("Chebyshev N=40", Cheb(40))]:
        out = []
        for k in (1, 2):
            f = lambda tau: np.sort(deflated_eigs(model, tau, 0).real)[k]
            lo, hi = 0.1, 0.1
            while f(hi) > 0:
                lo, hi = hi, hi + 1.0
            while hi - lo > 1e-10 * hi:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if f(mid) > 0 else (lo, mid)
            out.append(f"k={k + 1}: {0.5 * (lo + hi):.6f}")
        print(f"    {name:<15}: " + ",  ".join(out) + "   (k=2: bending 1, k=3: bending 2)")
    print(f"\ntotal run time {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
