"""The task and its Jacobian: linear algebra of redundancy, Newton projection, joint coordinates, redundancy resolution.

* :mod:`~selfmotion.kinematics.linalg`: pseudoinverse, null space, oriented null vector;
* :mod:`~selfmotion.kinematics.linalg_kernels`: the same linear algebra compiled (numba) for the fast paths;
* :mod:`~selfmotion.kinematics.planar_kernels`: the planar 3-link arm's compiled step and kinetics;
* :mod:`~selfmotion.kinematics.newton`: ``q <- q + J+ e``, the projection onto a task target;
* :mod:`~selfmotion.kinematics.joint_coordinates`: units of the joint coordinates and the joint-limit check;
* :mod:`~selfmotion.kinematics.rotations`: roll, pitch, yaw;
* :mod:`~selfmotion.kinematics.schemes`: the paper's velocity- and acceleration-level schemes (1)-(11).

Nothing is imported here (each module is imported by its full path): the compiled kernels load on first use.
"""
