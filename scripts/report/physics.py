"""The few model quantities the report quotes: M(θ2)'s eigenvalue range, the discrete-time stability
ratio of the SMC boundary layer, and the settled tracking bound of tests/unit/closed_loop.

Parameters come from a run folder's resolved scenario.yaml (its `model:` block, the nominal model
the controller uses), so the numbers follow the run, not a copy of Table 1.
"""

import math

import numpy as np


def inertia_matrix(model, x3_rad):
    """M(x3), spec/model.md "Plant"."""
    m1, m2 = model["m1_kg"], model["m2_kg"]
    l1 = model["l1_m"]
    ds1, ds2 = model["ds1_m"], model["ds2_m"]
    i1, i2 = model["I1_kg_m2"], model["I2_kg_m2"]
    c = math.cos(x3_rad)
    m11 = m1 * ds1**2 + i1 + m2 * (l1**2 + ds2**2 + 2.0 * l1 * ds2 * c) + i2
    m12 = -(m2 * (ds2**2 + l1 * ds2 * c) + i2)
    m22 = m2 * ds2**2 + i2
    return np.array([[m11, m12], [m12, m22]])


def smallest_inertia_eigenvalue(model):
    """min over x3 in [-π, π] (0.01 rad grid, as the C++ test) of λmin(M(x3)) [kg·m²]."""
    grid = np.arange(-math.pi, math.pi, 0.01)
    return min(float(np.linalg.eigvalsh(inertia_matrix(model, x3))[0]) for x3 in grid)


def boundary_layer_ratio(scenario):
    """Ts·K/(μ·λmin(M)) per joint: the sampled boundary layer s' = −M⁻¹·K·s/μ is stable only if < 2."""
    ts = 1.0 / scenario["sample_rate_hz"]
    lam = smallest_inertia_eigenvalue(scenario["model"])
    mu = scenario["controller"]["mu"]
    return [ts * k / (mu * lam) for k in scenario["controller"]["k"]]


def settled_tracking_bound_rad(scenario):
    """(Ts·K·λmax(M⁻¹) + 2·ρ·Ts)/β, the bound of tests/unit/closed_loop/closed_loop_test.cpp: with the
    boundary layer unstable, s moves by Ts·K·λmax(M⁻¹) per sample, the STD's velocity error adds
    below 2·ρ·Ts, and on the surface |x̃| ≤ sup|s|/β."""
    ts = 1.0 / scenario["sample_rate_hz"]
    lam = smallest_inertia_eigenvalue(scenario["model"])
    k = max(scenario["controller"]["k"])
    rho = max(scenario["differentiator"]["rho"])
    beta = min(scenario["controller"]["beta"])
    return (ts * k / lam + 2.0 * rho * ts) / beta
