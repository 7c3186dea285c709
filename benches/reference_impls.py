"""Two independent implementations of the observer's default step, written
straight from docs/theory.md §5 in the z form (not the d̂ form ndo-core uses):

    w = G(θ, θ̇) − T − Y θ̇,   s = (w1 − w0) / h,   L = Y J(θ_mid)⁻¹
    z_k = w1 − L⁻¹ s + exp(−L h) (z_{k−1} − w0 + L⁻¹ s),   d̂_k = z_k + Y θ̇_k

One in NumPy (exp(−L h) by eigendecomposition), one in plain Python floats
(the same through complex arithmetic). They are the benchmarks' baselines
and a cross-check of the core: their estimates must match ndo's.

For n joints, PinocchioChen writes the same exact step with Pinocchio's
dynamics and scipy.linalg.expm (the d̂ form, Y = c·I), and PinocchioMomentum
the discrete momentum observer, a cost reference.
"""

from __future__ import annotations

import cmath
import math

import numpy as np


class NumpyObserver:
    """foh step with numpy arrays."""

    def __init__(self, j1, j2, j3, x, g1, g2, c, h):
        self.p = (j1, j2, j3, x, g1, g2)
        self.y = c * np.array([[1.0, 0.0], [1.0, 1.0]])
        self.h = h
        self.z = None
        self.last = None

    def _inertia(self, th):
        j1, j2, j3, x, _, _ = self.p
        c2 = np.cos(th[1])
        return np.array([[j1 + 2 * x * c2, j2 + x * c2], [j2 + x * c2, j3]])

    def _bias(self, th, w):
        _, _, _, x, g1, g2 = self.p
        hs = x * np.sin(th[1])
        g12 = g2 * np.cos(th[0] + th[1])
        return np.array(
            [
                -hs * (2 * w[0] * w[1] + w[1] ** 2) + g1 * np.cos(th[0]) + g12,
                hs * w[0] ** 2 + g12,
            ]
        )

    def step(self, theta, dtheta, u):
        th, w, u = np.asarray(theta, float), np.asarray(dtheta, float), np.asarray(u, float)
        g = self._bias(th, w)
        if self.last is None:
            self.z = -self.y @ w  # d̂_0 = 0
            self.last = (th, w, g)
            return self.z + self.y @ w
        th0, w0_, g0 = self.last
        w0 = g0 - u - self.y @ w0_
        w1 = g - u - self.y @ w
        slope = (w1 - w0) / self.h
        j = self._inertia(0.5 * (th0 + th))
        lam, vec = np.linalg.eig(self.y @ np.linalg.inv(j))
        phi = (vec @ np.diag(np.exp(-lam * self.h)) @ np.linalg.inv(vec)).real
        l_inv_s = j @ np.linalg.solve(self.y, slope)
        self.z = w1 - l_inv_s + phi @ (self.z - w0 + l_inv_s)
        self.last = (th, w, g)
        return self.z + self.y @ w


class PythonObserver:
    """foh step with plain floats (2×2 algebra written out)."""

    def __init__(self, j1, j2, j3, x, g1, g2, c, h):
        self.p = (j1, j2, j3, x, g1, g2)
        self.c = c
        self.h = h
        self.z = None
        self.last = None

    def _bias(self, th1, th2, w1, w2):
        _, _, _, x, g1, g2 = self.p
        hs = x * math.sin(th2)
        g12 = g2 * math.cos(th1 + th2)
        return (-hs * (2 * w1 * w2 + w2 * w2) + g1 * math.cos(th1) + g12, hs * w1 * w1 + g12)

    def step(self, theta, dtheta, u):
        j1, j2, j3, x, _, _ = self.p
        c, h = self.c, self.h
        th1, th2 = theta
        w1, w2 = dtheta
        u1, u2 = u
        g = self._bias(th1, th2, w1, w2)
        p = (c * w1, c * (w1 + w2))  # Y θ̇
        if self.last is None:
            self.z = (-p[0], -p[1])
            self.last = (th1, th2, p, g)
            return (0.0, 0.0)
        _, a2, p0, g0 = self.last
        wa = (g0[0] - u1 - p0[0], g0[1] - u2 - p0[1])
        wb = (g[0] - u1 - p[0], g[1] - u2 - p[1])
        s = ((wb[0] - wa[0]) / h, (wb[1] - wa[1]) / h)
        c2 = math.cos(0.5 * (a2 + th2))
        m11, m12, m22 = j1 + 2 * x * c2, j2 + x * c2, j3
        det = m11 * m22 - m12 * m12
        i11, i12, i22 = m22 / det, -m12 / det, m11 / det
        # L = Y J⁻¹ with Y = c [[1, 0], [1, 1]]
        l11, l12 = c * i11, c * i12
        l21, l22 = c * (i11 + i12), c * (i12 + i22)
        # L⁻¹ s = J Y⁻¹ s, Y⁻¹ = (1/c) [[1, 0], [−1, 1]]
        ys = (s[0] / c, (s[1] - s[0]) / c)
        ls = (m11 * ys[0] + m12 * ys[1], m12 * ys[0] + m22 * ys[1])
        # exp(−L h) through the eigenvalues (complex when they are)
        tr, dt_ = l11 + l22, l11 * l22 - l12 * l21
        root = cmath.sqrt(tr * tr / 4 - dt_)
        la, lb = tr / 2 + root, tr / 2 - root
        ea, eb = cmath.exp(-la * h), cmath.exp(-lb * h)
        # Sylvester: exp(−Lh) = (ea (L − lb I) − eb (L − la I)) / (la − lb)
        if abs(la - lb) > 1e-12 * abs(la):
            k = 1 / (la - lb)
            f11 = (ea * (l11 - lb) - eb * (l11 - la)) * k
            f12 = (ea - eb) * l12 * k
            f21 = (ea - eb) * l21 * k
            f22 = (ea * (l22 - lb) - eb * (l22 - la)) * k
        else:  # repeated eigenvalue: exp(−la h) (I − h (L − la I))
            f11, f12 = ea * (1 - h * (l11 - la)), -ea * h * l12
            f21, f22 = -ea * h * l21, ea * (1 - h * (l22 - la))
        v = (self.z[0] - wa[0] + ls[0], self.z[1] - wa[1] + ls[1])
        z = (
            wb[0] - ls[0] + (f11 * v[0] + f12 * v[1]).real,
            wb[1] - ls[1] + (f21 * v[0] + f22 * v[1]).real,
        )
        self.z = z
        self.last = (th1, th2, p, g)
        return (z[0] + p[0], z[1] + p[1])


# --- n joints, with Pinocchio -----------------------------------------------------------


def full_crba(pin, model, data):
    """crba(q) as a full symmetric matrix (Pinocchio fills only the upper
    triangle in some versions)."""
    q = pin.neutral(model) + 0.3
    m = pin.crba(model, data, q)
    if np.array_equal(m, m.T):
        return lambda q: pin.crba(model, data, q).copy()
    return lambda q: (lambda m: np.triu(m) + np.triu(m, 1).T)(pin.crba(model, data, q))


class PinocchioChen:
    """Chen's observer, the exact first-order-hold step, written with Pinocchio
    and scipy.linalg.expm as ndo-core computes it (crates/ndo-core/src/observer/
    chen.rs, in the d̂ form): with G = C q̇ + g, Y = c·I,

        b = d̂_{k−1} − (G_{k−1} − u),  a = M_mid (Y⁻¹ ΔG − Δq̇) / h,
        Φ = expm(−Y M_mid⁻¹ h),       M_mid = M((q_{k−1} + q_k)/2),
        d̂_k = (G_k − u) + b + (Φ − I)(b + a).

    The first step only records the sample and returns d̂_0 = 0, as ndo's."""

    def __init__(self, model, c: float, h: float):
        import pinocchio as pin
        from scipy.linalg import expm

        self.pin, self.expm = pin, expm
        self.model, self.data = model, model.createData()
        self.inertia = full_crba(pin, model, self.data)
        self.c, self.h = c, h
        self.eye = np.eye(model.nv)
        self.estimate = np.zeros(model.nv)
        self.last = None

    def step(self, q, dq, u):
        pin = self.pin
        q, dq, u = np.asarray(q, float), np.asarray(dq, float), np.asarray(u, float)
        g1 = pin.nonLinearEffects(self.model, self.data, q, dq).copy()
        if self.last is None:
            self.last = (q, dq, g1)
            return self.estimate.copy()
        q0, dq0, g0 = self.last
        m = self.inertia(0.5 * (q0 + q))
        b = self.estimate - (g0 - u)
        a = m @ ((g1 - g0) / self.c - (dq - dq0)) / self.h
        phi = self.expm(np.linalg.inv(m) * (-self.c * self.h))
        v = b + a
        self.estimate = (g1 - u) + b + (phi @ v - v)
        self.last = (q, dq, g1)
        return self.estimate.copy()


class PinocchioMomentum:
    """The usual alternative on a real arm: the discrete generalized-momentum
    observer (De Luca et al.), r_k = K (p_k − p_0 − h Σ_j (u_j + C_jᵀ q̇_j − g_j
    + r_{j−1})), p = M q̇, in NumPy with Pinocchio's M, C and g. It estimates
    the same d; a cost reference, not checked against ndo."""

    def __init__(self, model, k: float, h: float):
        import pinocchio as pin

        self.pin = pin
        self.model, self.data = model, model.createData()
        self.inertia = full_crba(pin, model, self.data)
        self.k, self.h = k, h
        self.r = np.zeros(model.nv)
        self.p0 = None
        self.integral = np.zeros(model.nv)

    def step(self, q, dq, u):
        pin, model, data = self.pin, self.model, self.data
        q, dq, u = np.asarray(q, float), np.asarray(dq, float), np.asarray(u, float)
        p = self.inertia(q) @ dq
        if self.p0 is None:
            self.p0 = p
            return self.r.copy()
        ct_dq = pin.computeCoriolisMatrix(model, data, q, dq).T @ dq
        g = pin.computeGeneralizedGravity(model, data, q)
        self.integral += self.h * (u + ct_dq - g + self.r)
        self.r = self.k * (p - self.p0 - self.integral)
        return self.r.copy()


class PinocchioMomentumExact:
    """ndo's momentum observer (docs/theory.md §11) in NumPy with Pinocchio's M, C
    and g: P = M q̇ and β = g − Cᵀ q̇ at each sample, then
    D_k = P_k − P_{k−1} − h u_{k−1} + (h/2)(β_k + β_{k−1}) and
    d̂_k = e^(−ch) d̂_{k−1} + (1 − e^(−ch)) D_k / h. The same computation as
    ndo's, checked against it (tests/test_reference_impls.py)."""

    def __init__(self, model, c: float, h: float):
        import pinocchio as pin

        self.pin = pin
        self.model, self.data = model, model.createData()
        self.inertia = full_crba(pin, model, self.data)
        self.c, self.h = c, h
        self.d = np.zeros(model.nv)
        self.last = None

    def terms(self, q, dq):
        pin, model, data = self.pin, self.model, self.data
        p = self.inertia(q) @ dq
        ct_dq = pin.computeCoriolisMatrix(model, data, q, dq).T @ dq
        return p, pin.computeGeneralizedGravity(model, data, q) - ct_dq

    def step(self, q, dq, u, h=None):
        h = self.h if h is None else h
        q, dq, u = np.asarray(q, float), np.asarray(dq, float), np.asarray(u, float)
        p, beta = self.terms(q, dq)
        if self.last is not None:
            p0, beta0 = self.last
            brought_in = p - p0 - h * u + 0.5 * h * (beta + beta0)
            self.d = math.exp(-self.c * h) * self.d - math.expm1(-self.c * h) * brought_in / h
        self.last = (p, beta)
        return self.d.copy()


class PinocchioKalman:
    """ndo's disturbance Kalman filter (docs/theory.md §13) written directly on the
    whole 2N- or 3N-state system with Pinocchio's M, C and g and SciPy: Van Loan's
    discretization by scipy.linalg.expm of the block matrix, the steady-state gain
    from scipy.linalg.solve_discrete_are, and the covariance carried through any
    period other than the nominal one. None of ndo's decoupling into channels or its
    closed forms is used, so it checks them."""

    def __init__(
        self,
        model,
        velocity_noise,
        disturbance_rate,
        h,
        integrated,
        reference,
        per_configuration=False,
    ):
        import pinocchio as pin
        import scipy.linalg as sl

        self.pin, self.sl = pin, sl
        self.model, self.data = model, model.createData()
        self.inertia = full_crba(pin, model, self.data)
        n = model.nv
        self.n, self.m = n, 3 if integrated else 2
        self.h = h
        self.w = np.diag(np.broadcast_to(np.asarray(disturbance_rate, float), n) ** 2)
        big_m = self.inertia(np.asarray(reference, float))
        sv = np.broadcast_to(np.asarray(velocity_noise, float), n)
        self.velocity_variance = np.diag(sv**2)
        self.r = big_m @ self.velocity_variance @ big_m
        # With per_configuration, the measurement noise is M(q_k) R M(q_k) at every
        # sample and the covariance is always carried: the time-varying filter, of
        # either model (the 2N- or 3N-state system is the same code).
        self.per_configuration = per_configuration
        self.hm = np.hstack([np.eye(n), np.zeros((n, n * (self.m - 1)))])
        phi, q = self.discretize(h)
        x = sl.solve_discrete_are(phi.T, self.hm.T, q, self.r)
        gain = x @ self.hm.T @ np.linalg.inv(self.hm @ x @ self.hm.T + self.r)
        self.steady_posterior = x - gain @ self.hm @ x
        self.covariance = None
        self.x = np.zeros(n * self.m)
        self.last = None

    def discretize(self, h):
        """Φ and Q for a period h: Van Loan (1978) on [[−F, G W Gᵀ], [0, Fᵀ]] h."""
        n, m = self.n, self.m
        f = np.zeros((n * m, n * m))
        for j in range(m - 1):
            f[j * n : (j + 1) * n, (j + 1) * n : (j + 2) * n] = np.eye(n)
        g = np.zeros((n * m, n))
        g[(m - 1) * n :, :] = np.eye(n)
        block = np.zeros((2 * n * m, 2 * n * m))
        block[: n * m, : n * m] = -f
        block[: n * m, n * m :] = g @ self.w @ g.T
        block[n * m :, n * m :] = f.T
        e = self.sl.expm(block * h)
        phi = e[n * m :, n * m :].T
        return phi, phi @ e[: n * m, n * m :]

    def drift(self, q, dq):
        pin, model, data = self.pin, self.model, self.data
        ct_dq = pin.computeCoriolisMatrix(model, data, q, dq).T @ dq
        return pin.computeGeneralizedGravity(model, data, q) - ct_dq

    def step(self, q, dq, u, h=None):
        h = self.h if h is None else h
        q, dq, u = np.asarray(q, float), np.asarray(dq, float), np.asarray(u, float)
        n = self.n
        big_m = self.inertia(q)
        p, beta = big_m @ dq, self.drift(q, dq)
        if self.per_configuration:
            self.r = big_m @ self.velocity_variance @ big_m
        if self.last is None:
            self.x[:n] = p
        else:
            phi, qn = self.discretize(h)
            prior_x = phi @ self.x
            prior_x[:n] += h * u - 0.5 * h * (beta + self.last)
            start = self.steady_posterior if self.covariance is None else self.covariance
            prior = phi @ start @ phi.T + qn
            gain = prior @ self.hm.T @ np.linalg.inv(self.hm @ prior @ self.hm.T + self.r)
            if h == self.h and self.covariance is None and not self.per_configuration:
                self.covariance = None
            else:
                self.covariance = prior - gain @ self.hm @ prior
            self.x = prior_x + gain @ (p - prior_x[:n])
        self.last = beta
        return self.x[n : 2 * n].copy()


class PinocchioPositionKalman:
    """ndo's Kalman filter measuring θ and θ̇ (docs/theory.md §14), written on the
    whole 3N- or 4N-state system with Pinocchio's M and n = C q̇ + g and SciPy:
    state blocks (q, v, a, ȧ) with a the disturbance acceleration, Van Loan by
    scipy.linalg.expm, the steady gain from scipy.linalg.solve_discrete_are, and the
    acceleration c = M⁻¹ (u + d̂ − n) of the held input and estimate, linear over the
    period, integrated by the exponential of the system augmented with c's value and
    slope (a itself then restarts from M(q_k)⁻¹ d̂). The model's noise
    on a is diag(M(q_ref)⁻¹ diag(σ_w²) M(q_ref)⁻¹); ndo's split into joints and its
    closed forms are not used, so it checks them."""

    def __init__(
        self,
        model,
        velocity_noise,
        position_noise,
        disturbance_rate,
        h,
        integrated,
        reference,
    ):
        import pinocchio as pin
        import scipy.linalg as sl

        self.pin, self.sl = pin, sl
        self.model, self.data = model, model.createData()
        self.inertia = full_crba(pin, model, self.data)
        n = model.nv
        self.n, self.m = n, 4 if integrated else 3
        self.h = h
        inv_ref = np.linalg.inv(self.inertia(np.asarray(reference, float)))
        w = np.diag(np.broadcast_to(np.asarray(disturbance_rate, float), n) ** 2)
        self.w = np.diag(np.diag(inv_ref @ w @ inv_ref))
        sq = np.broadcast_to(np.asarray(position_noise, float), n)
        sv = np.broadcast_to(np.asarray(velocity_noise, float), n)
        self.r = np.diag(np.concatenate([sq**2, sv**2]))
        big = n * self.m
        self.f = np.zeros((big, big))
        for j in range(self.m - 1):
            self.f[j * n : (j + 1) * n, (j + 1) * n : (j + 2) * n] = np.eye(n)
        self.hm = np.zeros((2 * n, big))
        self.hm[:, : 2 * n] = np.eye(2 * n)
        phi, q = self.discretize(h)
        x = sl.solve_discrete_are(phi.T, self.hm.T, q, self.r)
        gain = x @ self.hm.T @ np.linalg.inv(self.hm @ x @ self.hm.T + self.r)
        self.steady_posterior = x - gain @ self.hm @ x
        self.covariance = None
        self.x = np.zeros(big)
        self.last = None

    def discretize(self, h):
        """Φ and Q for a period h: Van Loan (1978) on [[−F, G W Gᵀ], [0, Fᵀ]] h."""
        n, big = self.n, self.n * self.m
        g = np.zeros((big, n))
        g[(self.m - 1) * n :, :] = np.eye(n)
        block = np.zeros((2 * big, 2 * big))
        block[:big, :big] = -self.f
        block[:big, big:] = g @ self.w @ g.T
        block[big:, big:] = self.f.T
        e = self.sl.expm(block * h)
        phi = e[big:, big:].T
        return phi, phi @ e[:big, big:]

    def known(self, h, b0, b1):
        """The state's response over h to b(s) = b0 + (b1 − b0) s / h entering v̇."""
        n, big = self.n, self.n * self.m
        aug = np.zeros((big + 2 * n, big + 2 * n))
        aug[:big, :big] = self.f
        aug[n : 2 * n, big : big + n] = np.eye(n)
        aug[big : big + n, big + n :] = np.eye(n)
        z0 = np.concatenate([np.zeros(big), b0, (b1 - b0) / h])
        return (self.sl.expm(aug * h) @ z0)[:big]

    def acceleration(self, q, dq, u):
        m = self.inertia(q)
        bias = self.pin.nonLinearEffects(self.model, self.data, q, dq)
        return m, np.linalg.solve(m, u - bias)

    def step(self, q, dq, u, h=None):
        h = self.h if h is None else h
        q, dq, u = np.asarray(q, float), np.asarray(dq, float), np.asarray(u, float)
        n = self.n
        big_m = self.inertia(q)
        if self.last is None:
            self.x[:n], self.x[n : 2 * n] = q, dq
        else:
            d_hat = self.last_inertia @ self.x[2 * n : 3 * n]
            _, c0 = self.acceleration(*self.last, u + d_hat)
            _, c1 = self.acceleration(q, dq, u + d_hat)
            phi, qn = self.discretize(h)
            held = self.x.copy()
            held[2 * n : 3 * n] = 0.0
            prior_x = phi @ held + self.known(h, c0, c1)
            prior_x[2 * n : 3 * n] = np.linalg.solve(big_m, d_hat)
            if self.m == 4:
                prior_x[2 * n : 3 * n] += h * self.x[3 * n :]
            start = self.steady_posterior if self.covariance is None else self.covariance
            prior = phi @ start @ phi.T + qn
            gain = prior @ self.hm.T @ np.linalg.inv(self.hm @ prior @ self.hm.T + self.r)
            if h != self.h or self.covariance is not None:
                self.covariance = prior - gain @ self.hm @ prior
                if (
                    np.abs(self.covariance - self.steady_posterior).max()
                    <= 1e-9 * np.abs(self.steady_posterior).max()
                ):
                    self.covariance = None
            self.x = prior_x + gain @ (np.concatenate([q, dq]) - prior_x[: 2 * n])
        self.last, self.last_inertia = (q, dq), big_m
        return big_m @ self.x[2 * n : 3 * n]
