"""Layer 3, text: sentence embeddings (MiniLM / CLIP), the Chroma knowledge base, the scene-paragraph parser and
its tagger.
"""
