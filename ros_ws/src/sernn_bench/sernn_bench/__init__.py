"""Benchmarks of the identification cores: ``sernn-bench``.

``reproduce`` (chapter 6 and the PUMA identification of 5.4.6), ``suite``
(any units: the default against persistence and ARX-RLS), ``learners`` (the
field's online learners on the same data), ``timing`` (beside padasip and a bare
RLS), ``loop`` (the loop over DDS beside a bare rclpy ring), ``sensitivity`` and
``variants``. Apart from :mod:`sernn_ident` because the PUMA data come from the
simulator (:mod:`puma_sim`) and the loops from :mod:`sernn_experiment`: the
identifier package depends on neither.
"""
