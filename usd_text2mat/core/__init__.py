"""Layer 1, core: errors, the material record (params), prim names, caches, packaged resources. Imports nothing
of ours above it.
"""
