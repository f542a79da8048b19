"""Rigid-fiber hydrodynamics: RPY bead-shell model, [eta] and shape measures.

Pure Python (numpy, scipy); no LAMMPS. Modules, one job each:

- ``shapes``: centrelines (straight, arc, helix, kinked, from points)
- ``beads``: bead shells on tube and spheroid surfaces
- ``rpy``: RPY mobility with the Wajnryb et al. (2013) overlap correction
- ``resistance``: grand resistance matrix and extrapolation to zero bead size
- ``orbits``: force/torque-free motion in shear, Jeffery parameter, period, [eta]
- ``measures``: curl index, kink index, translational friction invariant I3
- ``reference``: closed-form references (Kim & Karrila, TGT cylinders, Jeffery)
- ``axisym``: boundary-integral friction of bodies of revolution (cylinder reference)
- ``scene``, ``sweep``, ``cli``: the ``pyfiberlmp shape SCENE --out DIR`` command

See docs/rigid.md.
"""
