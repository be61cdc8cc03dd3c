# "Conventional" method of thesis chapter 6.1: two-layer self-recurrent RNN
# with bias +1, SRLS, EW-CFF 0.98, the same explicit hidden teaching signal,
# linear observation and periodic covariance resetting every 35 updates, N = P.
network: conventional
n_hidden: null
activation_a: 1.0
activation_b: 3.0
clip_eps: 1.0e-6
linearisation: linear_observation
estimator: srls
forgetting: constant
cff: 0.98
reset_period: 35
p0: 100.0
teaching_damping: 0.0
teaching_clip: 0.99
trace_max: null
trace_min: null
