# Recommended default (chosen by measurement, `sernn-bench reproduce`; selection
# on random weight seeds 100-119 of plants 1-5, reported on seeds 0-99):
#   - two-layer SERNN architecture (supervision + error feedback, inter-layer
#     links, explicit hidden teaching signal): this is what carries the gain;
#   - SRLS, not MRLS: the MRLS term lowered the success rate under every reading
#     measured (posterior/prior error, scales 1 .. 0.01, Q restarted with P);
#   - constant forgetting 0.98: the EW-VFF of figs. 35-40 gives |x| >= 1, hence
#     gamma <= 5/6 at every sample (memory of ~6 samples for 6-12 weights), and
#     the covariance winds up (trace 1e5..1e7);
#   - periodic covariance resetting every 35 updates (as the thesis), which
#     measurably helps (ablation: reset 0 loses plants 2 and 4 runs);
#   - a damped (Tikhonov, delta = 0.03) hidden teaching-signal solve instead of
#     the plain pseudo-inverse: B is ill-conditioned early, the undamped solve
#     clips and wrecks plant 4 (success 0.30 -> 1.00 on the selection seeds);
#   - signal scaling auto (sernn_ident.scaling: median and 2-98 % half range of
#     the first 200 samples mapped onto +-0.35, then frozen): the same error at
#     any units and offsets (`sernn-bench suite`). Selection seeds 100-119,
#     plants 1-5: target 0.35 / warm-up 200: 20 20 20 19 20; 0.5 / 200: all 20
#     but on the suite a later excursion to 6x the warm-up range (Wiener-
#     Hammerstein seed 1) saturates the output (NRMSE 0.88, worse than
#     persistence; 0.35: 0.05); 1.0 / 100: plant 4 17, plant 5 15; 0.5 / 100:
#     plant 4 17; warm-up 50: plant 5 0/20. The headroom b / target = 8.6 is
#     what a frozen map needs. sernn-identify caps the warm-up at 20 % of rows.
#     Seeds 0-99 (`sernn-bench reproduce`): plants 1-5 success 1.00 1.00 1.00
#     0.93 1.00 (target 0.5: the same; scaling none: plant 4 0.98).
network: two_layer
n_hidden: null
activation_a: 1.0
activation_b: 3.0
clip_eps: 1.0e-6
linearisation: linear_observation
estimator: srls
mrls_error: posterior
mrls_scale: 1.0
mrls_q_reset: none
forgetting: constant
cff: 0.98
vff_rule: figures
vff_signal: measured
vff_c: 5.0
vff_gamma_min: 0.7
gamma0: 1.0
reset_period: 35
p0: 100.0
teaching_damping: 0.03
teaching_clip: 0.99
trace_max: null
trace_min: null
scaling: auto
output_range: null
input_range: null
scaling_target: 0.35
scaling_warmup: 200
order_y: 1
order_u: 1
