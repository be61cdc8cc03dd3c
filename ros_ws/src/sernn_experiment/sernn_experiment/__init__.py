"""MCAP recording, replay and the closed-loop experiment runner for sernn_ros."""
