"""Layer 4, predictors: prompt -> :class:`~usd_text2mat.core.params.MaterialPrediction` (retrieval, the learned
model, the registry).
"""
