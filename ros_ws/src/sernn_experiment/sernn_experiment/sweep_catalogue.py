"""The sweep's catalogue, as data: references, conditions, controllers and ablations.

Each controller entry is the ``controller`` section of a scenario
(:mod:`sernn_experiment.scenario`: ``preset`` plus overrides of
:class:`loq_controller.controller.ControllerConfig`); the keys ``_identifier``
and ``_sim`` hold identifier overrides and simulator changes for that entry.
:mod:`sernn_experiment.sweep` runs every (condition, reference, controller,
seed) of it; adding a controller or a measure to the comparison is adding an
entry here.

* :data:`REFERENCES`: scenario files whose ``reference`` section is tracked
  (each under both conditions);
* :data:`CONDITIONS`: the simulator and identifier sections of 7.4.1 and 7.4.2;
* :data:`CONTROLLERS`: the comparison of the README (LOQ default, LOQ with the
  start-up PD tuned by hand, the thesis's pure law, PD, computed torque);
* :data:`ABLATIONS`: the pure law plus one measure, the default minus one
  measure, the thesis's identifier reading, joint encoders;
* :data:`CHATTER`: issue 17's comparison: the controllers with the
  simulator's actuator model on (:data:`ACTUATOR`, 20 Hz, rate limit from the
  joint limits) and the smooth-law options one at a time;
* :data:`TAPS`: the LOQ law on identifiers with tapped input delays, with and
  without the actuator model (its lag alone, its rate limit alone);
* :data:`SAFE`: the safe law that holds behind the actuator's rate limit.

The ablations and variants named ``default...`` / ``loq_default+...`` were
measured on the controller's default of their time, the hand-tuned start-up
that is now the ``puma3`` preset; they keep their names (the result files cite
them) and build on ``puma3``.  ``loq_default`` is today's default (nothing per
arm), ``loq_puma3`` the former one.  On an arm scenario the ``puma3`` and
``thesis`` entries take the arm's ``tuned_pd`` gains (:mod:`.sweep`).
"""

__all__ = ['ABLATIONS', 'ACTUATOR', 'ACTUATOR_LAG', 'ACTUATOR_RATE', 'ALL_CONTROLLERS', 'CHATTER',
           'CONDITIONS', 'CONTROLLERS', 'ENCODERS', 'PROBED', 'REFERENCES', 'SAFE', 'TAPS']

REFERENCES = ('thesis_7_4_1', 'thesis_7_4_2', 'ref_min_jerk', 'ref_smoothed_steps', 'ref_mixed')
CONDITIONS = {'7.4.1': 'thesis_7_4_1', '7.4.2': 'thesis_7_4_2'}
CONTROLLERS = {
    'loq_default': {'preset': 'default'},
    # the default's position observation (since the eleventh session ginv linearised at 0)
    # replaced: by ginv itself (eq. 7.1, the default until then; it refuses |q0| >=
    # activation_b, and the Kinova's joint 2 sits at pi), or by p = Y
    'loq_default+ginv': {'preset': 'default', 'position_observation': 'ginv'},
    'loq_default+linear': {'preset': 'default', 'position_observation': 'linear'},
    'loq_puma3': {'preset': 'puma3'},
    'loq_thesis': {'preset': 'thesis'},
    'pd': {'preset': 'puma3', 'mode': 'pd'},
    'computed_torque': {'preset': 'default', 'mode': 'computed_torque'},   # no gain of PUMA3
}
#: the simulator's encoder option, used by the '+encoders' entries
ENCODERS = {'publish_position': True, 'position_noise_variance': 1e-8}
#: one measure added to the thesis law / removed from the default
#: nothing per arm (issue 12): the probed start-up, the safe law and dither from it
PROBED = {'preset': 'puma3', 'startup_law': 'probed', 'dither_amplitude': 0.0,
          'dither_velocity': 0.005, 'pd_kp': 0.0, 'pd_kd': 0.0}

ABLATIONS = {
    'thesis+clip': {'preset': 'thesis', 'clip_torque': True},
    'thesis+startup': {'preset': 'thesis', 'clip_torque': True, 'startup': True},
    'thesis+supervisor': {'preset': 'thesis', 'clip_torque': True, 'supervisor': True},
    'thesis+startup+supervisor': {'preset': 'thesis', 'clip_torque': True, 'startup': True,
                                  'supervisor': True},
    'default-startup': {'preset': 'puma3', 'startup': False},
    'default-supervisor': {'preset': 'puma3', 'supervisor': False},
    'thesis+dither': {'preset': 'thesis', 'dither_amplitude': [2.0, 4.0, 0.2]},
    'default-dither': {'preset': 'puma3', 'dither_amplitude': 0.0},
    'default+rate_limit': {'preset': 'puma3', 'torque_rate_limit': 6000.0},
    'default+weight_filter': {'preset': 'puma3', 'weight_filter_time': 0.05},
    'pd_soft': {'preset': 'puma3', 'mode': 'pd', 'pd_kp': [800.0, 2000.0, 100.0],
                'pd_kd': [80.0, 150.0, 3.0]},
    'pd_stiff': {'preset': 'puma3', 'mode': 'pd', 'pd_kp': [6000.0, 12000.0, 600.0],
                 'pd_kd': [250.0, 500.0, 7.0]},
    'thesis_R1e-9': {'preset': 'thesis', 'R': 1e-9},
    'thesis_R1e-5': {'preset': 'thesis', 'R': 1e-5},
    'thesis+b_floor': {'preset': 'thesis', 'b_min_singular_ratio': 0.01},
    'default-b_floor': {'preset': 'puma3', 'b_min_singular_ratio': 0.0},
    'default-clip': {'preset': 'puma3', 'clip_torque': False},
    # the identifier as the thesis prints it (MRLS, gamma_min 0.7) under the default law
    'default+thesis_identifier': {'preset': 'puma3',
                                  '_identifier': {'estimator': 'mrls', 'vff_gamma_min': 0.7}},
    'thesis+thesis_identifier': {'preset': 'thesis',
                                 '_identifier': {'estimator': 'mrls', 'vff_gamma_min': 0.7}},
    # joint encoders (beyond the thesis): the sim publishes position (std 0.1 mrad)
    # and the controller uses it instead of integrating the velocity
    'loq_default+encoders': {'preset': 'puma3', 'position_source': 'measured',
                             '_sim': ENCODERS},
    'pd+encoders': {'preset': 'puma3', 'mode': 'pd', 'position_source': 'measured',
                    '_sim': ENCODERS},
    # issue 12 (opt-in, loq_controller.derived_gains): the dither from the identified
    # model, and also the fallback PD; the start-up keeps the condition's fixed PD
    'loq_identified_dither': {'preset': 'puma3', 'dither_amplitude': 0.0,
                              'dither_velocity': 0.005},
    'loq_identified': {'preset': 'puma3', 'safe_law': 'identified', 'dither_amplitude': 0.0,
                       'dither_velocity': 0.005},
    # nothing per arm: the probed start-up, the safe law and the dither from it (issue 12)
    'loq_probed': PROBED,
    # the same, the controller using the measured position (encoders)
    'loq_probed+encoders': {'preset': 'puma3', 'startup_law': 'probed', 'dither_amplitude': 0.0,
                            'dither_velocity': 0.005, 'pd_kp': 0.0, 'pd_kd': 0.0,
                            'position_source': 'measured', '_sim': ENCODERS},
    # the same with the probe's first estimator (each probe against the next velocity change,
    # stopped once significant, ramp 2x per sample): docs/results/arms.md's first round
    # issue 17: the probed start-up with the weights low-passed over 50 ms / and the
    # horizon law (horizon_law.py)
    'loq_probed+weight_filter': {'preset': 'puma3', 'startup_law': 'probed',
                                 'dither_amplitude': 0.0, 'dither_velocity': 0.005,
                                 'pd_kp': 0.0, 'pd_kd': 0.0, 'weight_filter_time': 0.05},
    'loq_probed+horizon': {'preset': 'puma3', 'startup_law': 'probed', 'dither_amplitude': 0.0,
                           'dither_velocity': 0.005, 'pd_kp': 0.0, 'pd_kd': 0.0,
                           'weight_filter_time': 0.05, 'horizon': 10, 'increment_weight': 0.1},
    # the same with the identifier's covariance reset every 200 updates instead of the
    # thesis's 35 (docs/method.md 8, "Resetting the covariance less often"; arms.md)
    'loq_probed+reset200': dict(PROBED, _identifier={'reset_period': 200}),
    'loq_default+reset200': {'preset': 'puma3', '_identifier': {'reset_period': 200}},
    # the identifier scaling its signals (sernn_ident.scaling, scaling: auto) on the arms
    'loq_probed+scaled': dict(PROBED, _identifier={'scaling': 'auto'}),
    'loq_probed+scaled+reset200': dict(PROBED, _identifier={'scaling': 'auto',
                                                            'reset_period': 200}),
    # the same, the command's departure from the safe law bounded through the probe's
    # inertia (probe_velocity_step 1 rad/s per sample; arms.md: the hand-over whip)
    'loq_probed+scaled+step': dict(PROBED, probe_velocity_step=1.0,
                                   _identifier={'scaling': 'auto'}),
    # the same as a controller preset (loq_controller PRESETS['any_arm'])
    'loq_any_arm': {'preset': 'any_arm', '_identifier': {'scaling': 'auto'}},
    'loq_any_arm+encoders': {'preset': 'any_arm', 'position_source': 'measured',
                             '_sim': ENCODERS, '_identifier': {'scaling': 'auto'}},
    # rho 30 with the integrated position (the velocity alone); since the twelfth session
    # rho 30 is the default, so this and the next entry equal loq_default and
    # loq_any_arm+encoders (kept: the result files cite them)
    'loq_default+rho30': {'rho': 30.0},
    # the same with more weight on the (now measured) position: rho 30 instead of 20
    'loq_any_arm+encoders+rho30': {'preset': 'any_arm', 'position_source': 'measured',
                                   'rho': 30.0, '_sim': ENCODERS,
                                   '_identifier': {'scaling': 'auto'}},
    'loq_probed_one_step': {'preset': 'puma3', 'startup_law': 'probed', 'dither_amplitude': 0.0,
                            'dither_velocity': 0.005, 'pd_kp': 0.0, 'pd_kd': 0.0,
                            'probe_estimator': 'one_step', 'probe_precision': 1.0,
                            'probe_ramp_rate': 2.0},
}
#: the simulator's actuator model of issue 17: 20 Hz torque bandwidth, rate limit from the
#: joint limits (effort_limit / 0.05 s)
ACTUATOR = {'actuator_model': True, 'actuator_bandwidth': [20.0], 'actuator_rate_limit': [0.0],
            'actuator_slew_time': 0.05}
#: the same actuator, only its lag (no rate limit) / only its rate limit (no lag)
ACTUATOR_LAG = dict(ACTUATOR, actuator_slew_time=0.0)
ACTUATOR_RATE = dict(ACTUATOR, actuator_bandwidth=[0.0])
#: PD / safe-law gains softer on joint 3 (kp 300 -> 100, kd 3 -> 1.5): the default ones (kd 3
#: on 0.046 kg m^2) diverge behind a 20 Hz actuator
PD_SOFT_J3 = {'pd_kp': [3000.0, 6000.0, 100.0], 'pd_kd': [100.0, 200.0, 1.5]}
#: issue 17: smooth-law options and the actuator model
CHATTER = {
    'loq_previous': {'preset': 'puma3', 'velocity_observer_gain': 1.0},
    'default+approach0.7': {'preset': 'puma3', 'velocity_approach': 0.7},
    # the PUMA-tuned variant: joints 1-2 at 0.7 of the one-step correction, joint 3 dead-beat
    'loq_smooth': {'preset': 'puma3', 'velocity_approach': [0.7, 0.7, 1.0]},
    'default+increment1': {'preset': 'puma3', 'increment_weight': 1.0},
    'default+rate_limit1000': {'preset': 'puma3', 'torque_rate_limit': 1000.0},
    'loq_default+actuator': {'preset': 'puma3', '_sim': ACTUATOR},
    'loq_default+actuator+pd_soft3': dict(PD_SOFT_J3, preset='puma3', _sim=ACTUATOR),
    'loq_previous+actuator+pd_soft3': dict(PD_SOFT_J3, preset='puma3',
                                           velocity_observer_gain=1.0, _sim=ACTUATOR),
    # the LOQ cost over 10 samples with a torque-change weight (horizon_law.py), on weights
    # low-passed over 50 ms; and each part alone
    'loq_horizon': {'preset': 'puma3', 'horizon': 10, 'increment_weight': 0.1,
                    'weight_filter_time': 0.05},
    'loq_horizon-weight_filter': {'preset': 'puma3', 'horizon': 10, 'increment_weight': 0.1},
    'loq_horizon+actuator+pd_soft3': dict(PD_SOFT_J3, preset='puma3', horizon=10,
                                          increment_weight=0.1, weight_filter_time=0.05,
                                          _sim=ACTUATOR),
    'pd+actuator': {'preset': 'puma3', 'mode': 'pd', '_sim': ACTUATOR},
    'pd_soft3+actuator': dict(PD_SOFT_J3, preset='puma3', mode='pd', _sim=ACTUATOR),
    'computed_torque+actuator': {'preset': 'puma3', 'mode': 'computed_torque',
                                 '_sim': ACTUATOR},
    # today's default (nothing per arm; loq_default) behind the actuator, without and with
    # the identifier scaling its signals (the realtime scenario's identifier)
    'loq_any_arm_default+actuator': {'preset': 'default', '_sim': ACTUATOR},
    'loq_default+scaled': {'preset': 'default', '_identifier': {'scaling': 'auto'}},
    'loq_any_arm_default+scaled+actuator': {'preset': 'default', '_sim': ACTUATOR,
                                            '_identifier': {'scaling': 'auto'}},
}
#: issue 17: the LOQ law on an identifier with tapped input delays (order_u 2, 3), its input
#: the /joint_states effort (``applied``) or the command (``cmd``), behind the actuator models
_SOFT = dict(PD_SOFT_J3, preset='puma3')
SUPERVISOR_TIGHT = {'supervisor_position_error': 0.05, 'supervisor_error_threshold': 0.3,
                    'supervisor_hold_time': 1.0}
TAPS = {
    'loq_default+taps2': {'preset': 'puma3', '_identifier': {'order_u': 2}},
    'loq_default+taps3': {'preset': 'puma3', '_identifier': {'order_u': 3}},
    'loq_default+cmd+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR, _input_signal='commanded'),
    'loq_default+taps2+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR,
                                                _identifier={'order_u': 2}),
    'loq_default+taps2+cmd+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR,
                                                    _identifier={'order_u': 2},
                                                    _input_signal='commanded'),
    'loq_default+taps3+cmd+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR,
                                                    _identifier={'order_u': 3},
                                                    _input_signal='commanded'),
    'loq_default+actuator_lag+pd_soft3': dict(_SOFT, _sim=ACTUATOR_LAG),
    'loq_default+taps2+cmd+actuator_lag+pd_soft3': dict(_SOFT, _sim=ACTUATOR_LAG,
                                                        _identifier={'order_u': 2},
                                                        _input_signal='commanded'),
    'loq_default+actuator_rate+pd_soft3': dict(_SOFT, _sim=ACTUATOR_RATE),
    'pd_soft3+actuator_lag': dict(_SOFT, mode='pd', _sim=ACTUATOR_LAG),
    # a supervisor that falls back early (|Y - q_d| > 0.05 rad, running RMS of E_o > 0.3
    # rad/s) and holds the safe law 1 s: it catches joint 3 behind the rate limit
    'loq_default+supervisor_tight': dict(SUPERVISOR_TIGHT, preset='puma3'),
    'loq_default+supervisor_tight+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR,
                                                           **SUPERVISOR_TIGHT),
    'pd_soft3+actuator_rate': dict(_SOFT, mode='pd', _sim=ACTUATOR_RATE),
}
#: issue 17: a safe law that holds behind the actuator's rate limit: the proportional term
#: bounded (``safe_position_torque``, a fraction of the limits) and a rejoin path from the
#: arm's state when the safe law takes over (``safe_rejoin_bandwidth``,
#: :mod:`loq_controller.rejoin`); measured in docs/results/chatter.md
SAFE_BOUNDED = {'safe_position_torque': 0.7}
SAFE_REJOIN = {'safe_rejoin_bandwidth': 0.5}
SAFE_HOLDS = dict(SAFE_BOUNDED, **SAFE_REJOIN)
SAFE = {
    'loq_default+safe_holds': dict(SAFE_HOLDS, preset='puma3'),
    'loq_default+safe_holds+supervisor_tight': dict(SAFE_HOLDS, preset='puma3',
                                                    **SUPERVISOR_TIGHT),
    'loq_default+safe_bounded+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR, **SAFE_BOUNDED),
    'loq_default+safe_rejoin+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR, **SAFE_REJOIN),
    'loq_default+safe_holds+actuator+pd_soft3': dict(_SOFT, _sim=ACTUATOR, **SAFE_HOLDS),
    'loq_default+safe_holds+supervisor_tight+actuator+pd_soft3': dict(
        _SOFT, _sim=ACTUATOR, **SAFE_HOLDS, **SUPERVISOR_TIGHT),
    'loq_default+safe_holds+actuator': dict(SAFE_HOLDS, preset='puma3', _sim=ACTUATOR),
    # the same measures on today's default (nothing per arm: the derived safe law)
    'loq_any_arm_default+safe_holds+supervisor_tight+actuator': dict(
        SAFE_HOLDS, preset='default', _sim=ACTUATOR, **SUPERVISOR_TIGHT),
    # today's default with a slower derived safe law (kappa_d 0.2, kappa_p 0.05 instead of
    # 0.45, 0.3: a position time constant of 20 samples, slower than the actuator's full
    # torque swing of 0.1 s, so that its saturated relay does not grow)
    'loq_any_arm_default+slow_safe+actuator': {'preset': 'default', 'safe_velocity_gain': [0.2],
                                               'safe_position_gain': [0.05], '_sim': ACTUATOR},
}
#: every controller a sweep can run, by name
ALL_CONTROLLERS = dict(CONTROLLERS, **ABLATIONS, **CHATTER, **TAPS, **SAFE)
