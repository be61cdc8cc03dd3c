"""The true arm model, as a controller's oracle would see it (``computed_torque``).

The arm model of a ``puma_sim`` params file, with the payload of each sample
by the simulator's own event rule (:func:`puma_sim.simulator.payload_at_sample`),
so that an oracle built apart from the simulator (another process) follows it.
"""

import yaml

from .arm_model import make_arm
from .config import SimulatorConfig
from .simulator import payload_at_sample


class OracleModel:
    """``model`` of ``config``'s arm; :meth:`at_sample` sets the payload of sample k."""

    def __init__(self, config):
        self.config = config
        self.model = make_arm(description=config.arm())
        self.model.set_payload(payload_at_sample(config, 0))

    @classmethod
    def from_params_file(cls, path):
        """From a ``puma_sim`` params file (its one section: ``/**`` or the node name)."""
        with open(path) as stream:
            document = yaml.safe_load(stream)
        params = next(iter(document.values()))['ros__parameters']
        names = set(SimulatorConfig.__dataclass_fields__)
        return cls(SimulatorConfig.from_dict({k: v for k, v in params.items() if k in names}))

    def at_sample(self, k):
        """The model with the payload of sample k."""
        self.model.set_payload(payload_at_sample(self.config, k))
        return self.model
