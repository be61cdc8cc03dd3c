# "Proposed" method of thesis chapter 6.1: two-layer SERNN, MRLS, EW-VFF,
# explicit hidden teaching signal, linear observation, periodic covariance
# resetting every 35 updates, N = P. Every extension off.
# Values the thesis does not print (a, b, p0, the MRLS error reading) are
# this project's choices; see the sernn_ident README/report for their effect.
network: two_layer
n_hidden: null
activation_a: 1.0
activation_b: 3.0
clip_eps: 1.0e-6
linearisation: linear_observation
estimator: mrls
mrls_error: posterior      # eq. 5.19 (the derivation); eq. 5.26 prints the prior reading
mrls_scale: 1.0            # as printed
forgetting: variable
vff_rule: figures          # figs. 35-40
vff_signal: measured       # eq. 5.32
vff_c: 5.0
vff_gamma_min: 0.7
gamma0: 1.0
reset_period: 35
p0: 100.0
teaching_damping: 0.0      # Moore-Penrose pseudo-inverse (eq. 5.47-5.49)
teaching_clip: 0.99
trace_max: null
trace_min: null
