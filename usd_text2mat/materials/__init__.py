"""Layer 2, materials: the packaged knowledge base, the material lexicon, finish adjectives, physical limits and
colour maths.
"""
