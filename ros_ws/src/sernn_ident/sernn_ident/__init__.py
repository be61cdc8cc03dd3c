"""Online black-box identification with a SERNN trained by MRLS (Son 1998, ch. 4-6).

Numerical core (plain numpy, no ROS imports):

* :mod:`~sernn_ident.activation` - ``g``, ``g'``, counted safe ``ginv``;
* :mod:`~sernn_ident.forgetting` - EW-VFF (figs. 35-40, eq. 5.31, eq. 7.6);
* :mod:`~sernn_ident.estimator` - per-neuron SRLS/MRLS of a layer, vectorised,
  periodic covariance resetting;
* :mod:`~sernn_ident.teaching_signal` - explicit hidden teaching signal (5.5.2);
* :mod:`~sernn_ident.network` - single-layer and two-layer SERNN, conventional
  RNN, one online step API;
* :mod:`~sernn_ident.config` - :class:`IdentifierConfig`, YAML presets;
* :mod:`~sernn_ident.weights` - initial weight sets I-IV;
* :mod:`~sernn_ident.plants`, :mod:`~sernn_ident.swing_leg`,
  :mod:`~sernn_ident.benchmarks` - the five plants of chapter 6;
* :mod:`~sernn_ident.online` - online runner, table-6 scoring, NRMSE;
* :mod:`~sernn_ident.scaling`, :mod:`~sernn_ident.model_order` - signals in the
  user's units, tapped delays and ``--order auto``;
* :mod:`~sernn_ident.linear_baselines`, :mod:`~sernn_ident.learners` - what a
  user would pick instead (persistence, ARX-RLS) and the field's online learners;
* :mod:`~sernn_ident.suite_systems` - the any-units identification suite;
* :mod:`~sernn_ident.identify_cli` - ``sernn-identify``.

The benchmarks (``sernn-bench``) are the package ``sernn_bench``.
"""
