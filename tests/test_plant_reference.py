"""The Rust plant against an independent high-accuracy reference.

The reference below is written from the paper's eq. 13-15 and docs/method.rst
("Discrete-time semantics") alone, with no code
shared with the plant: scipy's DOP853 (an 8th-order embedded Runge-Kutta
with dense output) at ``rtol = 1e-12``, a terminal event at ``v = 0`` located
by scipy's root finder on the dense output, and the same stick/slip rule
(stick while ``|tau| <= Fc + Fs + w sin(2 pi q / L + phi)``, else slip in the
direction of ``tau``). Between events the sign of the velocity is constant, so
the right-hand side DOP853 sees is smooth.

Agreement required: the largest position difference over
the run below 1e-3 of an encoder count at 1,024,000 pulses/rev (6.1e-9 rad),
and the stuck flags equal at every control step. Checked for each integrator:
the default Taylor series at the preset tolerance and RK4 at the paper
preset's and at the cheapest exact sub-step count. The cases are the
reference scenarios below and the torque sequence of the paper's closed-loop
run driving the plant open loop.

The reference is also imported by ``benches/bench_plant.py`` for the
sub-step study.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import encoder_ctrl as ec
from encoder_ctrl.preset import PAPER

#: 1e-3 of an encoder count of the paper's 1,024,000-pulse encoder [rad].
COUNT = 2 * math.pi / PAPER["pulses_per_rev"]
POSITION_TOL = 1e-3 * COUNT
DT = PAPER["period"]

#: DOP853 tolerances: rtol 1e-12 on positions of order 0.1 rad and velocities
#: of order 1 rad/s gives errors near 1e-13 rad, four decades below the
#: tolerance checked; atol keeps the error control meaningful at v ~ 0.
REF_RTOL = 1e-12
REF_ATOL = 1e-15


class ReferenceJoint:
    """Rigid joint of eq. 13 integrated by DOP853 with a terminal v = 0 event."""

    def __init__(self, inertia, viscous, coulomb, static, stribeck, ripple=(0.0, 1.0, 0.0)):
        self.m = inertia
        self.b, self.fc, self.fs, self.ft = viscous, coulomb, static, stribeck
        self.w, self.period, self.phase = ripple
        self.q = 0.0
        self.v = 0.0

    def _ripple(self, q):
        return self.w * math.sin(2 * math.pi * q / self.period + self.phase)

    def _rhs(self, sign, tau):
        def f(_t, y):
            q, v = y
            dry = self.fc + self.fs * math.exp(-self.ft * v * v) + self._ripple(q)
            return [v, (tau - self.b * v - sign * dry) / self.m]

        return f

    def step(self, tau, dt):
        """Hold ``tau`` over ``dt``; returns True if the joint ends stuck."""
        t = 0.0
        while True:
            if self.v == 0.0:
                rest = self.fc + self.fs + self._ripple(self.q)
                if abs(tau) <= rest:
                    return True  # q and tau constant: stuck to the end of the step
                sign = math.copysign(1.0, tau)
            else:
                sign = math.copysign(1.0, self.v)

            def stop(_t, y):
                return y[1]

            stop.terminal = True
            # Only a crossing against the sliding direction ends the phase;
            # a slip leaving v = 0 in direction `sign` does not trigger.
            stop.direction = -sign
            sol = solve_ivp(
                self._rhs(sign, tau),
                (t, dt),
                [self.q, self.v],
                method="DOP853",
                rtol=REF_RTOL,
                atol=REF_ATOL,
                events=stop,
            )
            assert sol.success, sol.message
            if sol.status == 1:
                t = float(sol.t_events[0][0])
                self.q = float(sol.y_events[0][0][0])
                self.v = 0.0
                if t >= dt:
                    rest = self.fc + self.fs + self._ripple(self.q)
                    return abs(tau) <= rest
            else:
                self.q, self.v = (float(x) for x in sol.y[:, -1])
                return False


def paper_joint_args():
    p = ec.FrictionParams.paper()
    return PAPER["inertia"], p


NO_RIPPLE = (0.0, PAPER["ripple_period"], PAPER["ripple_phase"])
PAPER_RIPPLE = (PAPER["ripple_amplitude"], PAPER["ripple_period"], PAPER["ripple_phase"])
N_STEPS = 4000  # 4 s at 1 kHz


def ripple_kwargs(ripple):
    w, period, phase = ripple
    return {"ripple_amplitude": w, "ripple_period": period, "ripple_phase": phase}


class Sinusoid:
    """Case (a): ``tau = A sin(2 pi f t)``, zero-order hold at 1 kHz, 4 s.

    Breakaway is 7.91 N m (+-0.1 with the ripple): each half period has a
    stick phase (|tau| below breakaway once the joint has stopped) and a slip.
    """

    def __init__(self, amplitude, frequency_hz, ripple):
        self.amplitude, self.frequency_hz, self.ripple = amplitude, frequency_hz, ripple

    def torques(self):
        t = np.arange(N_STEPS) * DT
        return self.amplitude * np.sin(2 * np.pi * self.frequency_hz * t)

    def run(self, integrator, position=0.0):
        """Positions and stuck flags with the plant options ``integrator``."""
        m, p = paper_joint_args()
        plant = ec.Plant(m, p, position=position, **integrator, **ripple_kwargs(self.ripple))
        q, v = plant.simulate(self.torques(), DT)
        return q, v == 0.0

    def reference(self):
        m, p = paper_joint_args()
        ref = ReferenceJoint(m, p.viscous, p.coulomb, p.static, p.stribeck, self.ripple)
        q = np.empty(N_STEPS)
        stuck = np.empty(N_STEPS, dtype=bool)
        for k, tau in enumerate(self.torques()):
            stuck[k] = ref.step(tau, DT)
            q[k] = ref.q
        return q, stuck


class Spring:
    """Case (b), the classic stick-slip test: a spring of stiffness ``K``
    pulled at constant speed, ``tau = K (v_pull t - q)``, evaluated from the
    state at each control step and held over it (zero-order hold)."""

    def __init__(self, stiffness, pull_speed, ripple):
        self.stiffness, self.pull_speed, self.ripple = stiffness, pull_speed, ripple

    def run(self, integrator, position=0.0):
        m, p = paper_joint_args()
        plant = ec.Plant(m, p, position=position, **integrator, **ripple_kwargs(self.ripple))
        q = np.empty(N_STEPS)
        stuck = np.empty(N_STEPS, dtype=bool)
        for k in range(N_STEPS):
            pull = position + self.pull_speed * k * DT
            plant.step(self.stiffness * (pull - plant.position), DT)
            q[k] = plant.position
            stuck[k] = plant.velocity == 0.0
        return q, stuck

    def reference(self):
        m, p = paper_joint_args()
        ref = ReferenceJoint(m, p.viscous, p.coulomb, p.static, p.stribeck, self.ripple)
        q = np.empty(N_STEPS)
        stuck = np.empty(N_STEPS, dtype=bool)
        for k in range(N_STEPS):
            stuck[k] = ref.step(self.stiffness * (self.pull_speed * k * DT - ref.q), DT)
            q[k] = ref.q
        return q, stuck


class PaperTorques(Sinusoid):
    """Case (c): the torques of the paper's closed-loop run (the paper
    preset, 8 s, recorded with RK4 on 10 sub-steps), held open loop on the
    paper plant with its ripple: slow motion below 0.07 rad/s, 213 stick/slip
    transitions and as many stops."""

    ripple = PAPER_RIPPLE

    def __init__(self):
        self._torques = None

    def torques(self):
        if self._torques is None:
            config = ec.SimConfig.paper().replace(
                plant=ec.PlantConfig(integrator=ec.IntegratorConfig(kind="rk4", substeps=10))
            )
            self._torques = ec.Simulation(config).run(steps=8000).torque.copy()
        return self._torques

    def reference(self):
        m, p = paper_joint_args()
        ref = ReferenceJoint(m, p.viscous, p.coulomb, p.static, p.stribeck, self.ripple)
        torques = self.torques()
        q = np.empty(len(torques))
        stuck = np.empty(len(torques), dtype=bool)
        for k, tau in enumerate(torques):
            stuck[k] = ref.step(tau, DT)
            q[k] = ref.q
        return q, stuck


#: The compared runs. Each must be well conditioned: a 1e-12 rad change of
#: the initial position may grow by at most CONDITION_LIMIT, so that the
#: reference's own error (~1e-13 rad) cannot reach the 6e-9 rad tolerance.
#: Not every stick-slip run is: with the 0.1 N m ripple, a 10 N m sinusoid
#: breaks away next to a ripple hill and crawls past the Stribeck peak, where
#: friction falls with speed (growth rate up to |dF/dv|/M = 32/s), and a
#: 1e-12 rad perturbation grows to 1e-5 rad: no two integrators can agree to
#: 6e-9 rad there, so that run is compared without the ripple (a1) and the
#: ripple is exercised at slow-motion amplitude (a2) and in the springs.
CASES = {
    # (a1) fast slips (up to 1 rad/s), 15 stick/slip transitions.
    "sinusoid_10Nm": Sinusoid(10.0, 1.0, NO_RIPPLE),
    # (a2) slow stick-slip on the ripple hills (up to 0.03 rad/s), 16 transitions.
    "sinusoid_8.2Nm_ripple": Sinusoid(8.2, 1.0, PAPER_RIPPLE),
    # (b1) 400 N m/rad at 0.05 rad/s: slips up to 0.3 rad/s, 12 transitions.
    "spring_400_ripple": Spring(400.0, 0.05, PAPER_RIPPLE),
    # (b2) 2000 N m/rad at 0.02 rad/s: 59 transitions.
    "spring_2000_ripple": Spring(2000.0, 0.02, PAPER_RIPPLE),
    # (c) the paper run's torques, open loop.
    "paper_torques": PaperTorques(),
}
CONDITION_LIMIT = 1e4


def stick_transitions(stuck):
    """Number of stick-phase starts and ends."""
    return int(np.count_nonzero(np.diff(stuck.astype(np.int8))))


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    scenario = CASES[request.param]
    q_ref, stuck_ref = scenario.reference()
    return request.param, scenario, q_ref, stuck_ref


#: The cheapest RK4 sub-step count found by ``benches/bench_plant.py --study``
#: to stay within the tolerance on every rigid case (2 sub-steps give 2.5e-3
#: count on spring_400_ripple); checked here next to the preset's. The
#: flexible joint needs 5 (test_plant_flexible_reference.py).
CHEAPEST_EXACT_SUBSTEPS = 3

#: The integrators compared (plant options).
INTEGRATORS = {
    "taylor": {"integrator": ec.IntegratorConfig(kind="taylor", tolerance=PAPER["tolerance"])},
    "rk4_preset": {"integrator": ec.IntegratorConfig(kind="rk4", substeps=PAPER["substeps"])},
    "rk4_cheapest": {
        "integrator": ec.IntegratorConfig(kind="rk4", substeps=CHEAPEST_EXACT_SUBSTEPS)
    },
}


@pytest.mark.parametrize("integrator", sorted(INTEGRATORS))
def test_integrators_agree_with_reference(case, integrator):
    name, scenario, q_ref, stuck_ref = case
    q, stuck = scenario.run(INTEGRATORS[integrator])
    # The scenario must really alternate stick and slip (else the test is void).
    assert stick_transitions(stuck_ref) >= 6, name
    assert np.ptp(q_ref) > 1e-3, name
    # Stick phases begin and end at the same control steps.
    mismatch = np.flatnonzero(stuck != stuck_ref)
    assert mismatch.size == 0, f"{name}: stuck differs at steps {mismatch[:10]}"
    # Largest position difference below 1e-3 encoder count.
    err = np.max(np.abs(q - q_ref))
    assert err < POSITION_TOL, f"{name}: max |q - q_ref| = {err:.3e} rad"


def test_cases_are_well_conditioned(case):
    # Precondition of the comparison above (see CASES).
    name, scenario, _, _ = case
    q0, _ = scenario.run(INTEGRATORS["taylor"])
    q1, _ = scenario.run(INTEGRATORS["taylor"], position=1e-12)
    growth = np.max(np.abs(q1 - q0)) / 1e-12
    assert growth < CONDITION_LIMIT, f"{name}: perturbation grows {growth:.1e}x"


@pytest.mark.parametrize("integrator", ["taylor", "rk4_preset"])
def test_stuck_positions_are_exactly_constant(case, integrator):
    name, scenario, _, _ = case
    q, stuck = scenario.run(INTEGRATORS[integrator])
    # Inside a stick phase the position does not change by a single bit.
    both = stuck[1:] & stuck[:-1]
    assert np.count_nonzero(both) > 100, name
    assert np.all(q[1:][both] == q[:-1][both]), name
