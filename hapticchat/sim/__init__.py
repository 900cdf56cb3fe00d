"""Synthetic touch camera: the scene renderer and the touchset reader/writer."""
