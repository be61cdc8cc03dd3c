"""Online learners of the field, with the networks' API, for ``sernn-bench learners``.

* :class:`EchoStateNetwork` (Jaeger 2001; RLS readout),
* :class:`KernelRls` (Engel, Mannor & Meir 2004, ALD sparsification, budget),
* :class:`EkfRnn` (Puskorius & Feldkamp 1994, node-decoupled EKF),
* :class:`GruTbptt` (torch, optional: ``sernn_ident.learners.gru``).

Linear ARX-RLS and persistence are :mod:`sernn_ident.linear_baselines`.
:class:`ScaledLearner` puts any learner behind the identifier's own
:class:`sernn_ident.scaling.SignalScaling`, so all see the same scaled data.
"""

from sernn_ident.learners.ekf_rnn import EkfRnn
from sernn_ident.learners.esn import EchoStateNetwork
from sernn_ident.learners.krls import KernelRls
from sernn_ident.learners.scaling import ScaledLearner

__all__ = ['EchoStateNetwork', 'EkfRnn', 'KernelRls', 'ScaledLearner']
