"""Layer 7, training: datasets, training and evaluation of the learned model and the image tower, and the
knowledge builders.
"""
