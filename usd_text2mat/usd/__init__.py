"""Layer 5, usd: looks authored on a ``Usd.Stage`` and bound to prims - matching, instancing, layers,
MDL/MaterialX, validation, plausibility.
"""
