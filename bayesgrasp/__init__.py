"""bayesgrasp: the paper's method (metric, networks, policy) and the ``bayesgrasp`` command."""

__version__ = "0.1.0"
