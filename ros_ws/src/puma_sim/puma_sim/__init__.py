"""Simulated PUMA arm (Pinocchio dynamics) taking joint torques, publishing noisy joint velocities."""
