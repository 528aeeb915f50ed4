"""Reference trajectories and the book's controllers.

Importing the package also registers the dynamic plants (``diff_drive_dynamic``,
``omni3_dynamic``) with the robot loader, since scenario loading imports the controllers first.
"""
from ..robots import dynamic_diff_drive, dynamic_omni3  # noqa: F401  (registration)
