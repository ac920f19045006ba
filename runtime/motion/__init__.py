"""The motion library the primitives plan with; no PyBullet in here.

- ik.py: arm inverse kinematics with placo (`ArmIK.solve` -> `IKResult`);
- trajectory.py: jerk-limited time-optimal joint trajectories with ruckig (`plan` -> `Trajectory`);
- placement.py: where the base must stand to reach a target, with casadi/IPOPT
  (`base_pose_for` -> `PlacementResult`).
All three read the robot through `runtime.robots.RobotSpec`, so the simulation
and the planners describe the same robot.
"""
