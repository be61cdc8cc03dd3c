"""Simulated PUMA arm (Pinocchio dynamics): joint torques in, noisy joint velocities out.

Modules: ``arm_parameters`` (thesis constants), ``closed_form`` (Appendix A
closed form, the oracle), ``arm_model`` (Pinocchio 3-joint model and the
``ArmModel`` wrapper), ``puma600`` (six-joint PUMA 600), ``integrators``,
``config`` (parameter table and validation), ``simulator`` (``ArmSimulator``,
no ROS), ``node`` (the ROS 2 adapter), ``bench``.
"""
