"""beachsim: pebble size and shape on shingle beaches (Domokos & Gibbons box equations).

Subpackages and modules
-----------------------
box, friction, unified : compiled kernels (the single source of every equation)
integrate, flows, analysis : deterministic flows and their geometry
"""
__version__ = "0.1.0"
