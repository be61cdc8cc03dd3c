"""Self-tuning linearly observed quadratic (LOQ) controller from SERNN weights.

Son (1998), chapter 7.
"""
