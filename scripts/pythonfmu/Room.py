from pythonfmu import Fmi2Causality, Fmi2Slave, Real


class Room(Fmi2Slave):
    """One room, C dT/dt = (Ta - T)/R + Q, stepped exactly (constant inputs over a step)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.R = 0.01
        self.C = 1.0e6
        self.Ta = 0.0
        self.Q = 0.0
        self.T = 20.0
        self.register_variable(Real("Q", causality=Fmi2Causality.input))
        self.register_variable(Real("T", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        import math
        tau = self.R * self.C
        target = self.Ta + self.R * self.Q
        self.T = target + (self.T - target) * math.exp(-step_size / tau)
        return True
