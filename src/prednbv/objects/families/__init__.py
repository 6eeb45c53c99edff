"""The sub-families of the original classes, one module each (a ``PARAMS`` dataclass, ``sample_params(rng)``,
``build(params)``), chosen by the ``family`` field of their class's parameters (see :mod:`prednbv.objects._family`).
"""
