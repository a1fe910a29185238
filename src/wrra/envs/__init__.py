"""The simulated house: layouts, the pymunk world, sensors, actuation and the env.

Kept lazy: ``import wrra`` registers the Gymnasium ids through
``wrra.envs.registration`` without importing pymunk. Import submodules directly, e.g.
``from wrra.envs.layout import HouseLayout``.
"""
