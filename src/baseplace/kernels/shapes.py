"""The codes of the primitive solids, shared by the compiled distances
(:mod:`baseplace.kernels.distance`) and the cell model: a module of its own, with nothing to
compile, so that the model and the command line's parser load without numba."""

BOX = 0
SPHERE = 1
CYLINDER = 2
