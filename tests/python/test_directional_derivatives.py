"""fmi2GetDirectionalDerivative of WastegateEngine through fmpy: exact (dual numbers in
the FMU) against central differences of fmi2GetDerivatives and the outputs in Model
Exchange, and the same values in Co-Simulation. The Rust test
`directional_derivatives_match_central_differences` covers 50 operating points; here a
few seeded ones check the FMI path (value references, seeds, states that are outputs)."""

from ctypes import c_double

import numpy as np
from fmpy.fmi2 import FMU2Model, FMU2Slave

INPUTS = ["u_wg", "throttle", "speed"]
INPUT_NOMINAL = [10.0, 10.0, 1000.0]


def names(md):
    states = [d.variable.derivative.name for d in md.derivatives]
    ders = [d.variable.name for d in md.derivatives]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    nominal = [float(d.variable.derivative.nominal or 1.0) for d in md.derivatives]
    return states, ders, outputs, nominal + INPUT_NOMINAL


def me_at(md, unzipdir, vr, u, name):
    m = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName=name,
    )
    m.instantiate(loggingOn=False)
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.setReal([vr[k] for k in INPUTS], list(u))
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    return m


def test_directional_derivatives_match_central_differences(md, unzipdir, vr):
    """Relative error <= 1e-6 (relative to max(|exact|, 1e-4 x the row's largest entry
    scaled by the nominals)) where the exact derivative changes by less than 1e-3
    across the stencil x +- h (elsewhere a kink lies inside the stencil)."""
    states, ders, outputs, nominal = names(md)
    n, nk = len(states), len(states) + len(INPUTS)
    knowns = [vr[k] for k in states + INPUTS]
    unknowns = [vr[k] for k in ders + outputs]
    rng = np.random.default_rng(11)
    smooth = kinks = 0
    worst = 0.0
    for p in range(5):
        u0 = np.array([rng.uniform(0, 100), rng.uniform(20, 100), rng.uniform(1500, 6000)])
        m = me_at(md, unzipdir, vr, u0, f"dd{p}")
        buf = (c_double * n)()
        m.getContinuousStates(buf, n)
        x0 = np.array(buf) * (1 + rng.uniform(-0.03, 0.03, n))

        def put(x, u):
            for i in range(n):
                buf[i] = x[i]
            m.setContinuousStates(buf, n)
            m.setReal([vr[k] for k in INPUTS], list(u))

        def value(x, u):
            put(x, u)
            d = (c_double * n)()
            m.getDerivatives(d, n)
            return np.concatenate([np.array(d), m.getReal([vr[k] for k in outputs])])

        def exact(x, u, j):
            put(x, u)
            seed = [0.0] * nk
            seed[j] = 1.0
            return np.array(m.getDirectionalDerivative(unknowns, knowns, seed))

        def shifted(j, s):
            x, u = x0.copy(), u0.copy()
            if j < n:
                x[j] += s
            else:
                u[j - n] += s
            return x, u

        J = np.empty((len(unknowns), nk))
        FD = np.empty_like(J)
        ends = []
        for j in range(nk):
            h = 1e-4 * nominal[j]
            J[:, j] = exact(x0, u0, j)
            ends.append((exact(*shifted(j, -h), j), exact(*shifted(j, h), j)))
            c1 = (value(*shifted(j, h)) - value(*shifted(j, -h))) / (2 * h)
            c2 = (value(*shifted(j, h / 2)) - value(*shifted(j, -h / 2))) / h
            FD[:, j] = (4 * c2 - c1) / 3  # Richardson extrapolation
        row = np.max(abs(J) * np.array(nominal), axis=1)
        scale = np.maximum(abs(J), 1e-4 * row[:, None] / np.array(nominal)[None, :])
        err = np.where(scale > 0, abs(J - FD) / np.where(scale > 0, scale, 1.0), abs(FD))
        smooth_mask = np.column_stack(
            [
                np.maximum(abs(lo - J[:, j]), abs(hi - J[:, j])) <= 1e-3 * scale[:, j]
                for j, (lo, hi) in enumerate(ends)
            ]
        )
        assert np.all(np.isfinite(J))
        smooth += int(smooth_mask.sum())
        kinks += int((~smooth_mask).sum())
        worst = max(worst, float(err[smooth_mask].max()))
        m.terminate()
        m.freeInstance()
    assert worst <= 1e-6, worst
    assert kinks * 20 < smooth, (kinks, smooth)


def test_co_simulation_gives_the_model_exchange_derivatives(md, unzipdir, vr):
    """After a few steps of Co-Simulation, the same derivatives as Model Exchange at the
    same states and inputs (one code path), and d(state)/d(state) = identity."""
    states, ders, outputs, _ = names(md)
    n, nk = len(states), len(states) + len(INPUTS)
    knowns = [vr[k] for k in states + INPUTS]
    unknowns = [vr[k] for k in ders + outputs + states]
    s = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="cs-dd",
    )
    s.instantiate(loggingOn=False)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    u = [40.0, 100.0, 3500.0]
    s.setReal([vr[k] for k in INPUTS], u)
    s.exitInitializationMode()
    s.setReal([vr["u_wg"]], [60.0])
    for k in range(20):
        s.doStep(currentCommunicationPoint=0.01 * k, communicationStepSize=0.01)
    u[0] = 60.0
    x = s.getReal([vr[k] for k in states])
    m = me_at(md, unzipdir, vr, u, "me-dd")
    buf = (c_double * n)(*x)
    m.setContinuousStates(buf, n)
    for j in range(nk):
        seed = [0.0] * nk
        seed[j] = 1.0
        cs = np.array(s.getDirectionalDerivative(unknowns, knowns, seed))
        me = np.array(m.getDirectionalDerivative(unknowns, knowns, seed))
        assert np.array_equal(cs, me), j
        identity = np.zeros(n)
        if j < n:
            identity[j] = 1.0
        assert np.array_equal(cs[-n:], identity), j
        assert np.any(cs[:n] != 0.0), j
    for f in (s, m):
        f.terminate()
        f.freeInstance()
