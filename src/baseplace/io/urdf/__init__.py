"""URDF import (:mod:`.read`) and export (:mod:`.write`).

Import (:func:`parse_urdf`, :func:`load_urdf`) reads the document with yourdfpy (what it does not
check is checked in :mod:`.elements`) and the serial chain from the root link to a tip link into a
:class:`~baseplace.model.robot.RobotModel`:

* ``revolute``, ``continuous`` and ``prismatic`` joints become chain joints; ``fixed`` joints merge
  their child link into the body they hang from (mass, centre of mass and inertia combined with the
  parallel-axis theorem) and fold their transform into the next joint's placement, or into the
  tool frame after the last joint. Links fixed to the root belong to the base and carry no load.
  ``floating`` and ``planar`` joints on the chain cannot be modelled and are an error. Links off
  the chain (a camera bracket, gripper fingers) are merged into the body they hang from, with any
  movable side joint held at position zero (floating and planar side branches are left out).
* A joint's axis may point anywhere: body frame ``i`` is the URDF link frame ``L_i`` turned by
  ``Ra_i`` with ``Ra_i e_z = axis_i``, so the joint moves about / along its local z. The placement
  is then ``X_i = Ra_{i-1}^T O_i Ra_i`` (``O_i`` the joint origin, fixed joints in between
  included) and inertials are turned by ``Ra_i^T``.
* Limits: ``lower``/``upper`` give the position range (``continuous`` joints are unlimited; a bound
  not given is 0, as the URDF specification says, with a :class:`RobotFileWarning` when the joint
  is left with no range; a revolute or prismatic joint without ``<limit>`` is read as unlimited,
  with a warning), ``velocity`` the rated speed and ``effort`` the rated torque (a missing or
  non-positive value means not rated, ``inf``). A link without ``<inertial>`` is massless; a chain
  with no mass at all is read with a warning (its energies are all 0 J).
* A joint on the chain with ``<mimic>`` is refused (off the chain, as every side joint, it is held
  at position zero).
* The tool frame is the tip link's frame; gravity is ``(0, 0, -9.81)`` in the root link's frame.
  ``<dynamics>`` and ``<calibration>`` are ignored.

Export (:func:`urdf_from_model`, :func:`save_urdf`) writes one link per body with its inertial, one
joint per chain joint with axis z (joint offsets folded into the origins, so the same joint values
give the same frames) and a fixed joint to a ``tool0`` link for the tool frame. Unlimited revolute
joints are written as ``continuous``; speeds and torques that are not rated are written as ``0``
(URDF parsers reject ``inf``; import reads a non-positive value back as not rated).

Any problem with a file raises :class:`RobotFileError`, whose message names the file and the
element.
"""

from .elements import RobotFileError, RobotFileWarning
from .read import axis_to_z, load_urdf, parse_urdf
from .write import matrix_to_rpy, save_urdf, urdf_from_model

__all__ = [
    "RobotFileError",
    "RobotFileWarning",
    "axis_to_z",
    "load_urdf",
    "matrix_to_rpy",
    "parse_urdf",
    "save_urdf",
    "urdf_from_model",
]
